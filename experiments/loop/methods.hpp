#pragma once

// The estimation methods of the loop (plain ICP, the triage loop, its oracle and always-mitigate
// variants, global registration), set up once and run per observation: shared by `posetriage
// benchmark` (every method on every scene), `run` (one method, one pick) and `refine`.

#include <memory>
#include <string>

#include "core/pipeline/triage_pipeline.hpp"
#include "experiments/config/benchmark_config.hpp"
#include "experiments/config/mitigation_config.hpp"
#include "experiments/config/scene_config.hpp"
#include "robot/interfaces.hpp"
#include "scenes/object_spec.hpp"

namespace posetriage::core::pipeline {
class LearnedDetector;
class LearnedAttributor;
}  // namespace posetriage::core::pipeline

namespace posetriage::experiments::loop {

class GlobalRegistrations;

/// What a method may use besides the observation.
struct MethodScene {
  core::ErrorCase truth = core::ErrorCase::none;  ///< the scene's case: the oracle's attribution
  /// Next-best-view moves its wrist camera; nullptr (a recorded frame): occlusion has no
  /// mitigation, and the triage policy goes on without it.
  robot::Robot* robot = nullptr;
  std::uint64_t seed = 1;  ///< noise of the wrist captures, RANSAC draws of global registration
  const scenes::ObjectSpec* object = nullptr;  ///< global registration's model (required there)
  bool moved_robot = false;                    ///< out: the arm may have moved
};

class LoopMethods {
 public:
  /// Loads what `methods` need (models, mitigations); throws core::InputError naming a bad file.
  LoopMethods(const config::BenchmarkConfig& config, const std::vector<config::Method>& methods,
              const config::SceneConfig& scene_config);
  ~LoopMethods();

  /// Runs `method` on one observation of `scene`. Sets scene.moved_robot when the arm may have
  /// moved.
  core::pipeline::TriageResult run(config::Method method,
                                   const core::pipeline::Observation& observation,
                                   MethodScene& scene);

  std::string detector_description() const;
  std::string attributor_description() const;
  const core::pipeline::PipelineConfig& pipeline() const { return pipeline_; }

 private:
  config::BenchmarkConfig config_;
  config::SceneConfig scene_config_;
  config::MitigationConfig mitigation_config_;
  core::pipeline::PipelineConfig pipeline_;
  std::unique_ptr<core::pipeline::LearnedDetector> detector_;
  std::unique_ptr<core::pipeline::LearnedAttributor> attributor_;
  std::unique_ptr<core::mitigation::Mitigation> reconstruction_, bo_icp_;
  std::unique_ptr<GlobalRegistrations> global_;
};

}  // namespace posetriage::experiments::loop
