#pragma once

// The closed-loop grasp benchmark: scenes per error case from a robot backend, every method on
// the very same scenes, each estimate grasped; success, ADD-S, the loop's own decisions and the
// time per stage, as the paper's Table III.

#include <Eigen/Geometry>
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/error_case.hpp"
#include "core/pipeline/triage_pipeline.hpp"
#include "experiments/config/benchmark_config.hpp"

namespace posetriage::experiments::benchmark {

/// One method on one scene.
struct MethodOutcome {
  config::Method method = config::Method::icp;
  bool grasped = false;  ///< a grasp was executed (not: gave up)
  bool success = false;  ///< it lifted and held the object
  std::string outcome;   ///< success, gave up, or the grasp's failure
  std::string reason;    ///< the method's own account of its decision
  double adds = std::numeric_limits<double>::quiet_NaN();  ///< m, of the estimate against the truth
  Eigen::Isometry3d T_world_object = Eigen::Isometry3d::Identity();  ///< the estimate grasped with
  double ms = 0.0;  ///< the whole estimate (capture and grasp excluded)
  core::pipeline::StageTimes stages;
  int rounds = 0, evaluations = 0, views = 0;
  bool first_accepted = false;              ///< the detector on the plain-ICP estimate
  std::vector<core::ErrorCase> attributed;  ///< the source mitigated per round
  double energy_j = std::numeric_limits<double>::quiet_NaN();
};

/// One scene with every method's outcome (in config.methods order).
struct SceneOutcome {
  core::ErrorCase error_case = core::ErrorCase::none;
  int index = 0;
  std::uint64_t seed = 0;
  std::string object;
  std::size_t crop_points = 0, target_points = 0;
  double adds_hypothesis = 0.0;  ///< m, of the initial hypothesis itself
  std::vector<MethodOutcome> methods;
  nlohmann::json trace;  ///< posetriage's trace (null if it did not run)
};

struct BenchmarkOptions {
  std::string backend = "sim";
  std::string endpoint;  ///< remote: overrides robot.remote.endpoint
  int scenes = 0;        ///< > 0: scenes per case instead of the config's
  bool progress = true;  ///< a progress bar on stderr
};

struct BenchmarkRun {
  config::BenchmarkConfig config;
  std::string backend;
  std::vector<SceneOutcome> scenes;
  std::vector<std::pair<std::uint64_t, std::string>>
      rejected;        ///< seeds the backend could not build, why
  std::string energy;  ///< what the energy figures are, or why there are none
  bool energy_available = false;
  double seconds = 0.0;
  std::string detector_model, attributor_model;  ///< what the model files say about themselves
};

/// Runs the benchmark. Throws core::InputError for bad configs, model files or options.
BenchmarkRun run_benchmark(const config::BenchmarkConfig& config, const BenchmarkOptions& options);

/// results.json: per method, per case and overall: grasp success, ADD-S success and AUC, ms per
/// stage (mean, p95), rounds; the detector's and attributor's confusion; seeds.
nlohmann::json benchmark_results(const BenchmarkRun& run);

/// The tables of report.md (Table III layout first).
std::string benchmark_markdown(const BenchmarkRun& run, const nlohmann::json& results);

/// Writes results.json, report.md, success.png, latency.png, scenes.csv, traces.jsonl and the
/// configs used (config/) into the folder `out` (an OutputDir's partial folder, which the caller
/// commits).
void write_benchmark_report(const BenchmarkRun& run, const std::string& out,
                            const std::vector<std::pair<std::string, std::string>>& configs);

/// The area under the ADD-S accuracy curve over [0, max] (1: every error 0), of `errors` in m.
double adds_auc(const std::vector<double>& errors, double max);

/// The trace of a triage run as JSON (printed by run, saved by the benchmark).
nlohmann::json trace_json(const core::pipeline::TriageResult& result);

}  // namespace posetriage::experiments::benchmark
