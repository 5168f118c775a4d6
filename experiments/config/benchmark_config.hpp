#pragma once

// configs/benchmark.yaml: which scenes the closed-loop benchmark builds, which methods it runs
// on each, with which models and mitigations, and how it scores them.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/error_case.hpp"
#include "core/pipeline/triage_pipeline.hpp"
#include "core/registration/global_registration.hpp"
#include "sim/error_case.hpp"

namespace posetriage::experiments::config {

/// The methods compared on the very same scenes.
enum class Method {
  hypothesis,           ///< the initial hypothesis itself, no estimation: what the start is worth
  icp,                  ///< plain ICP from the hypothesis (the paper's "ICP success")
  posetriage,           ///< the full loop: detector, attributor, mitigation, K rounds
  global_registration,  ///< FPFH + RANSAC (PCL SampleConsensusPrerejective), refined by ICP
  oracle,               ///< the loop with ground-truth attribution: the mitigations' upper bound
  always_mitigate,      ///< every mitigation, the best by overlap score: what triage saves
};
std::string to_string(Method method);
std::optional<Method> method_from_string(const std::string& name);
/// "icp, posetriage, ..." for messages.
std::string method_names();

struct BenchmarkConfig {
  // scenes
  std::string scene_config =
      "configs/run.yaml";  ///< scene, sensor, robot, registration, dataset sections
  int per_case = 100;      ///< scenes per error case (--scenes overrides)
  std::vector<core::ErrorCase> cases{core::ErrorCase::none, core::ErrorCase::bad_init,
                                     core::ErrorCase::noise, core::ErrorCase::occlusion};
  /// Targets, taken in turn (scene j uses objects[j % size]); catalog names.
  std::vector<std::string> objects{"cracker_box",     "sugar_box",       "mustard_bottle",
                                   "tomato_soup_can", "potted_meat_can", "gelatin_box",
                                   "foam_brick"};
  std::uint64_t seed = 90000;  ///< scene j of case c has seed + 10000 * c + j
  /// The initial hypotheses' offsets per case for these scenes; unset: the scene config's
  /// cases.hypothesis (a simulating backend in this process only).
  std::optional<std::array<sim::HypothesisOffset, 4>> hypothesis;
  // methods, models, mitigations
  std::vector<Method> methods{Method::hypothesis,          Method::icp,    Method::posetriage,
                              Method::global_registration, Method::oracle, Method::always_mitigate};
  std::string detector = "models/detector.pt";  ///< relative to the working directory
  std::string attributor = "models/attributor.pt";
  double detector_threshold = -1.0;  ///< < 0: the model file's
  std::string mitigation_config = "configs/mitigation.yaml";
  core::pipeline::PipelineConfig
      pipeline;  ///< rounds and policies (icp, metrics, budget: from the other configs)
  core::registration::GlobalRegistrationConfig global_registration;  ///< the FPFH + RANSAC baseline
  // scoring
  double adds_threshold = 0.01;  ///< m: an estimate "within ADD-S" (reported beside grasp success)
  double auc_max = 0.10;  ///< m: the ADD-S accuracy curve's range for its AUC (PoseCNN's 10 cm)
  bool grasp = true;      ///< execute grasps (false: pose figures only, much faster)

  /// The seed of scene j of case c.
  std::uint64_t scene_seed(core::ErrorCase c, int j) const {
    return seed + 10000 * static_cast<std::uint64_t>(c) + static_cast<std::uint64_t>(j);
  }
};

/// Reads and validates a benchmark config (absent keys keep their defaults); throws
/// core::InputError naming the file and key.
BenchmarkConfig load_benchmark_config(const std::string& file);
BenchmarkConfig parse_benchmark_config(const std::string& yaml, const std::string& where);

}  // namespace posetriage::experiments::config
