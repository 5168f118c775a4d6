#include "experiments/benchmark/benchmark.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <numeric>
#include <sstream>

#include "core/error.hpp"
#include "core/metrics/pose_error.hpp"
#include "core/timing.hpp"
#include "experiments/benchmark/energy.hpp"
#include "experiments/config/scene_config.hpp"
#include "experiments/io/json_pose.hpp"
#include "experiments/io/progress.hpp"
#include "experiments/loop/methods.hpp"
#include "experiments/loop/object_models.hpp"
#include "experiments/loop/pick.hpp"
#include "experiments/loop/robot_setup.hpp"
#include "experiments/revision.hpp"
#include "robot/grasp.hpp"
#include "robot/remote/remote_robot.hpp"

namespace posetriage::experiments::benchmark {

namespace pl = core::pipeline;

namespace {

using Clock = std::chrono::steady_clock;

using core::ms_since;

// A scene the backend could not build for its seed (the target out of view, an occlusion that
// could not be placed, objects that did not settle), which the benchmark replaces by the next
// seed; anything else is an error.
bool unbuildable_scene(const std::exception& e) {
  for (const char* where : {"scene.camera", "cases.visible_min", "scene.settle"}) {
    if (const auto* input = dynamic_cast<const core::InputError*>(&e)) {
      if (input->where() == where) return true;
    } else if (dynamic_cast<const robot::RemoteCallError*>(&e) != nullptr &&
               std::string(e.what()).find(std::string(where) + ":") != std::string::npos) {
      return true;
    }
  }
  return false;
}

class Runner {
 public:
  Runner(const config::BenchmarkConfig& config, const BenchmarkOptions& options, BenchmarkRun& run)
      : config_(config),
        options_(options),
        run_(run),
        scene_config_(config::load_scene_config(config.scene_config)) {
    if (!options.endpoint.empty()) scene_config_.robot.remote.endpoint = options.endpoint;
    if (config.hypothesis) {
      if (options.backend != "sim") {
        throw core::InputError("scenes.hypothesis",
                               "a remote backend builds its scenes with the robot server's config: "
                               "set cases.hypothesis there instead");
      }
      scene_config_.render.sample.cases.hypothesis = *config.hypothesis;
    }
    catalog_ = std::make_unique<scenes::ObjectCatalog>(config::load_catalog(scene_config_.render));
    for (const std::string& name : config.objects)
      catalog_->find(name);  // an unknown name fails before anything runs
    methods_ = std::make_unique<loop::LoopMethods>(config, config.methods, scene_config_);
    run_.detector_model = methods_->detector_description();
    run_.attributor_model = methods_->attributor_description();
    robot_ = loop::make_robot(options.backend, scene_config_, *catalog_);
    models_ = std::make_unique<loop::ObjectModels>(*catalog_, scene_config_.registration);
    run_.energy_available = energy_.available();
    run_.energy = energy_.description();
  }

  void run_all() {
    const int per_case = options_.scenes > 0 ? options_.scenes : config_.per_case;
    io::Progress progress(per_case * static_cast<int>(config_.cases.size()), 0, options_.progress,
                          "scenes");
    std::vector<std::size_t> successes(config_.methods.size(), 0);
    for (const core::ErrorCase c : config_.cases) {
      int attempt = 0;
      for (int j = 0; j < per_case; ++attempt) {
        if (attempt >= 10 * per_case + 10) {
          throw core::InputError("scenes", "the backend could not build " +
                                               std::to_string(per_case) + " " + core::to_string(c) +
                                               " scenes in " + std::to_string(attempt) + " seeds");
        }
        const std::uint64_t seed = config_.scene_seed(c, attempt);
        const std::string& object =
            config_.objects[static_cast<std::size_t>(j) % config_.objects.size()];
        const robot::SceneRequest request{object, core::to_string(c), seed};
        robot::SceneInfo info;
        try {
          info = robot_->prepare(request);
        } catch (const std::exception& e) {
          if (!unbuildable_scene(e)) throw;
          run_.rejected.emplace_back(seed, core::to_string(c) + " " + object + ": " + e.what());
          continue;
        }
        run_.scenes.push_back(run_scene(c, j, request, info));
        // The running grasp success of each method.
        std::string note;
        for (std::size_t k = 0; k < config_.methods.size(); ++k) {
          successes[k] += run_.scenes.back().methods[k].success;
          note += (k ? " " : "") + to_string(config_.methods[k]) + " " +
                  std::to_string(100 * successes[k] / run_.scenes.size()) + "%";
        }
        progress.set_note(note);
        progress.tick(true);
        ++j;
      }
    }
    progress.finish();
  }

 private:
  SceneOutcome run_scene(core::ErrorCase c, int j, const robot::SceneRequest& request,
                         const robot::SceneInfo& info) {
    if (!info.has_truth) {
      throw core::InputError("--backend " + options_.backend,
                             "gives no ground truth: the benchmark cannot score the estimates");
    }
    loop::Pick pick(*robot_, request, info, models_->get(info.object), scene_config_);
    const loop::ObjectModel& m = pick.model();
    const pl::Observation& obs = pick.observation();
    SceneOutcome s;
    s.crop_points = pick.crop_points();
    const Eigen::Isometry3d T_cam_world = obs.T_world_scene.inverse();
    const Eigen::Isometry3d T_cam_truth = T_cam_world * info.T_world_object_truth;
    s.error_case = c;
    s.index = j;
    s.seed = request.seed;
    s.object = info.object;
    s.target_points = obs.scene.size();
    s.adds_hypothesis = core::metrics::adds_error(m.points, obs.T_scene_model_init, T_cam_truth);
    for (const config::Method method : config_.methods) {
      MethodOutcome out;
      out.method = method;
      const double joules = energy_.available() ? energy_.read() : 0.0;
      const Clock::time_point start = Clock::now();
      const pl::TriageResult r = pick.estimate(*methods_, method, c);
      out.ms = ms_since(start);
      out.stages = r.ms;
      // Every method but the hypothesis looks at the scene, through the target cloud made once.
      if (method != config::Method::hypothesis) {
        out.stages.crop = pick.crop_ms();
        out.ms += pick.crop_ms();
      }
      if (energy_.available()) out.energy_j = energy_.read() - joules;
      out.grasped = r.decision == pl::Decision::grasp;
      out.reason = r.reason;
      out.T_world_object = obs.T_world_scene * r.T_scene_model;
      out.adds = core::metrics::adds_error(m.points, r.T_scene_model, T_cam_truth);
      out.rounds = r.rounds;
      out.evaluations = r.evaluations;
      out.views = r.views;
      out.first_accepted = r.first_accepted;
      out.attributed = r.attributed;
      if (!out.grasped) out.outcome = "gave up";
      if (method == config::Method::posetriage) s.trace = trace_json(r);
      s.methods.push_back(std::move(out));
    }
    if (config_.grasp) grasp_all(pick, s);
    return s;
  }

  // Grasps every method's estimate; methods with the same estimate share one grasp.
  void grasp_all(loop::Pick& pick, SceneOutcome& s) {
    std::vector<std::pair<Eigen::Isometry3d, robot::GraspResult>> done;
    for (MethodOutcome& out : s.methods) {
      if (!out.grasped) continue;
      const auto same = std::find_if(done.begin(), done.end(), [&](const auto& d) {
        return d.first.matrix() == out.T_world_object.matrix();
      });
      robot::GraspResult g;
      if (same != done.end()) {
        g = same->second;
      } else {
        g = pick.grasp(out.T_world_object);
        done.emplace_back(out.T_world_object, g);
      }
      out.success = g.outcome == robot::GraspOutcome::success;
      out.outcome = robot::to_string(g.outcome);
    }
  }

  const config::BenchmarkConfig& config_;
  const BenchmarkOptions& options_;
  BenchmarkRun& run_;
  config::SceneConfig scene_config_;
  std::unique_ptr<scenes::ObjectCatalog> catalog_;
  std::unique_ptr<loop::LoopMethods> methods_;
  std::unique_ptr<robot::Robot> robot_;
  std::unique_ptr<loop::ObjectModels> models_;
  EnergyMeter energy_;
};

}  // namespace

nlohmann::json trace_json(const pl::TriageResult& result) {
  nlohmann::json stages = nlohmann::json::array();
  for (const pl::StageRecord& r : result.trace) {
    nlohmann::json j = {{"stage", std::string(pl::to_string(r.stage))},
                        {"round", r.round},
                        {"decision", r.decision},
                        {"detail", r.detail},
                        {"ms", r.ms}};
    if (r.stage == pl::Stage::detect) {
      j["p_success"] = r.p_success;
      if (!std::isnan(r.seen_through)) j["seen_through"] = r.seen_through;
      if (!std::isnan(r.occluded)) j["occluded"] = r.occluded;
    }
    if (r.stage == pl::Stage::attribute) {
      for (int c = 0; c < 4; ++c)
        j["probabilities"][core::to_string(static_cast<core::ErrorCase>(c))] = r.probabilities[c];
    }
    if (r.stage == pl::Stage::estimate || r.stage == pl::Stage::mitigate ||
        r.stage == pl::Stage::decide)
      j["T_scene_object"] = io::matrix_json(r.T_scene_model);
    if (r.stage == pl::Stage::estimate) {
      j["metrics"] = {{"fitness_1", r.metrics.fitness_1},
                      {"fitness_2", r.metrics.fitness_2},
                      {"rmse_inlier", r.metrics.rmse_inlier},
                      {"d_model_scene", r.metrics.d_model_scene},
                      {"d_scene_model", r.metrics.d_scene_model}};
    }
    if (r.stage == pl::Stage::estimate || r.stage == pl::Stage::mitigate)
      j["score"] = std::isfinite(r.score) ? nlohmann::json(r.score) : nlohmann::json();
    if (r.stage == pl::Stage::mitigate) {
      j["evaluations"] = r.evaluations;
      j["views"] = r.views;
      j["steps"] = nlohmann::json::array();
      for (const auto& step : r.steps)
        j["steps"].push_back({{"what", step.what}, {"score", step.score}, {"ms", step.ms}});
    }
    stages.push_back(j);
  }
  return {{"decision", std::string(pl::to_string(result.decision))},
          {"reason", result.reason},
          {"rounds", result.rounds},
          {"accepted", result.accepted},
          {"p_success", result.p_success},
          {"T_scene_object", io::matrix_json(result.T_scene_model)},
          {"ms",
           {{"estimate", result.ms.estimate},
            {"metrics", result.ms.metrics},
            {"detect", result.ms.detect},
            {"attribute", result.ms.attribute},
            {"mitigate", result.ms.mitigate},
            {"total", result.ms.total}}},
          {"stages", stages}};
}

double adds_auc(const std::vector<double>& errors, double max) {
  if (errors.empty() || !(max > 0.0)) return 0.0;
  // The accuracy curve a(t) = share of errors < t is a step function; its mean over [0, max] is
  // the mean of (max - e) / max over the errors below max.
  double sum = 0.0;
  for (const double e : errors) {
    if (std::isfinite(e) && e < max) sum += (max - std::max(e, 0.0)) / max;
  }
  return sum / static_cast<double>(errors.size());
}

BenchmarkRun run_benchmark(const config::BenchmarkConfig& config, const BenchmarkOptions& options) {
  if (options.backend != "sim" && options.backend != "remote") {
    throw core::InputError("--backend", "must be sim or remote, got '" + options.backend + "'");
  }
  if (options.scenes < 0) throw core::InputError("--scenes", "must be >= 1");
  core::learning::set_threads(
      1);  // the latency figures are single-core ones (the goal's "one CPU core")
  BenchmarkRun run;
  run.config = config;
  run.backend = options.backend;
  const Clock::time_point start = Clock::now();
  Runner runner(config, options, run);
  runner.run_all();
  run.seconds = ms_since(start) / 1000.0;
  return run;
}

}  // namespace posetriage::experiments::benchmark
