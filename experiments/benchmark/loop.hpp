#pragma once

// The estimation methods of the benchmark, set up once and run per scene: shared by
// `posetriage benchmark` (every method on every scene) and `posetriage run` (one method, one
// pick, its trace printed).

#include <memory>
#include <string>

#include "core/pipeline/triage_pipeline.hpp"
#include "experiments/config/benchmark_config.hpp"
#include "experiments/config/mitigation_config.hpp"
#include "experiments/dataset/dataset_config.hpp"
#include "robot/interfaces.hpp"
#include "scenes/object_spec.hpp"

namespace posetriage::core::pipeline {
class LearnedDetector;
class LearnedAttributor;
}  // namespace posetriage::core::pipeline

namespace posetriage::experiments {

class GlobalRegistrations;

/// One capture of the task: the scene camera's frame cut to the task's region and turned into
/// the target cloud as the training data was (target_cloud_config of the scene config).
core::pipeline::Observation observe(robot::Robot& robot, const robot::SceneInfo& info,
                                    const core::ModelIndex& model,
                                    const DatasetConfig& scene_config,
                                    std::size_t* crop_points = nullptr);

class LoopMethods {
 public:
  /// Loads what `methods` need (models, mitigations); throws core::InputError naming a bad file.
  LoopMethods(const BenchmarkConfig& config, const std::vector<Method>& methods,
              const DatasetConfig& scene_config);
  ~LoopMethods();

  /// Runs `method` on one observation. `truth` is the scene's case (the oracle's attribution);
  /// next-best-view moves `robot`'s wrist camera, its noise drawn from `seed`. `moved_robot` is
  /// set when the arm may have moved.
  core::pipeline::TriageResult run(Method method, core::ErrorCase truth, robot::Robot& robot,
                                   std::uint64_t seed,
                                   const core::pipeline::Observation& observation,
                                   const scenes::ObjectSpec& object, bool& moved_robot);

  std::string detector_description() const;
  std::string attributor_description() const;
  const core::pipeline::PipelineConfig& pipeline() const { return pipeline_; }

 private:
  BenchmarkConfig config_;
  DatasetConfig scene_config_;
  MitigationConfig mitigation_config_;
  core::pipeline::PipelineConfig pipeline_;
  std::unique_ptr<core::pipeline::LearnedDetector> detector_;
  std::unique_ptr<core::pipeline::LearnedAttributor> attributor_;
  std::unique_ptr<core::mitigation::Mitigation> reconstruction_, bo_icp_;
  std::unique_ptr<GlobalRegistrations> global_;
};

}  // namespace posetriage::experiments
