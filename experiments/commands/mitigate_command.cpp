// posetriage mitigate: one error case's mitigation (oracle attribution) on recorded samples
// (--data) or on live scenes through a robot backend (--scenes), before/after figures: ADD-S
// success, evaluations, views, time, why each run stopped.

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>

#include "core/error.hpp"
#include "core/error_case.hpp"
#include "core/geometry/sampling.hpp"
#include "core/learning/reconstructor.hpp"
#include "core/metrics/pose_error.hpp"
#include "core/mitigation/next_best_view.hpp"
#include "core/mitigation/reconstruction.hpp"
#include "core/registration/icp.hpp"
#include "core/registration/model_index.hpp"
#include "experiments/commands/commands.hpp"
#include "experiments/config/mitigation_config.hpp"
#include "experiments/io/output_dir.hpp"
#include "experiments/io/progress.hpp"
#include "experiments/io/statistics.hpp"
#include "experiments/loop/mitigations.hpp"
#include "experiments/loop/object_models.hpp"
#include "experiments/loop/pick.hpp"
#include "experiments/loop/robot_setup.hpp"
#include "experiments/revision.hpp"
#include "experiments/training/learning_data.hpp"
#include "experiments/training/reconstruction_data.hpp"
#include "experiments/training/report.hpp"
#include "robot/view_source.hpp"

namespace posetriage::experiments::commands {

namespace {

namespace mit = core::mitigation;

struct MitigateOptions {
  std::string config;
  std::vector<std::string> data;
  std::string error_case;
  std::size_t limit = 0;
  std::string out;
  bool force = false;
  double adds_threshold = 0.01;
  std::vector<double>
      hypothesis_offset;  // recorded samples: {m, deg} added to every stored hypothesis
  // Live scenes.
  int scenes = 0;
  std::string scene_config;
  std::string backend = "sim";
  std::string endpoint;
  std::string object;
  std::uint64_t seed = 1;
};

// What one mitigated scene or sample gives the report.
struct Outcome {
  std::string id, object;
  double adds_before = 0.0, adds_after = 0.0, score_before = 0.0;
  double adds_hypothesis = 0.0;  // of the initial hypothesis itself (no ICP)
  mit::Result result;
};

// The scenes of a live run: prepared by the backend, captured by its scene camera, cropped,
// estimated by plain ICP from the hypothesis, then mitigated (occlusion: the wrist camera moves).
std::vector<Outcome> live_outcomes(const MitigateOptions& o, core::ErrorCase error_case,
                                   const config::MitigationConfig& config) {
  if (o.scene_config.empty())
    throw core::InputError("--scene-config",
                           "live scenes need the scene and robot config (configs/run.yaml)");
  config::SceneConfig scene_config = config::load_scene_config(o.scene_config);
  const scenes::ObjectCatalog catalog = config::load_catalog(scene_config.render);
  if (!o.object.empty())
    catalog.find(o.object);  // an unknown name fails here, before anything starts
  if (!o.endpoint.empty()) scene_config.robot.remote.endpoint = o.endpoint;
  const std::unique_ptr<robot::Robot> robot = loop::make_robot(o.backend, scene_config, catalog);
  std::unique_ptr<robot::RobotViewSource> view_source;
  if (loop::takes_views(error_case, config))
    view_source = loop::wrist_views(*robot, config, scene_config.render.sample.sensor, 1);
  const std::unique_ptr<mit::Mitigation> mitigation =
      loop::make_mitigation(error_case, config, {view_source.get()});
  loop::ObjectModels models(catalog, scene_config.registration);
  io::Progress progress(o.scenes, 0, true, std::string(mitigation->name()) + " scenes");
  std::vector<Outcome> outcomes;
  for (std::uint64_t seed = o.seed; seed < o.seed + static_cast<std::uint64_t>(o.scenes); ++seed) {
    const robot::SceneInfo info = robot->prepare({o.object, core::to_string(error_case), seed});
    if (!info.has_truth)
      throw core::InputError("--backend " + o.backend,
                             "gives no ground truth to score the estimates with");
    const loop::ObjectModel& model = models.get(info.object);
    const loop::Capture capture = loop::capture_task(*robot, info);
    mit::Input input = loop::mitigation_input(capture, info, *model.index);
    const Eigen::Isometry3d T_cam_world = capture.T_world_cam.inverse();
    input.attribution = error_case;
    input.probabilities[static_cast<std::size_t>(error_case)] = 1.0;
    input.icp = scene_config.registration.icp;
    input.metrics = scene_config.registration.metrics;
    input.T_scene_model =
        core::registration::icp(*input.model, input.scene, input.T_scene_model_init, input.icp)
            .T_scene_model;
    const Eigen::Isometry3d T_cam_truth = T_cam_world * info.T_world_object_truth;
    Outcome out;
    out.id = "seed " + std::to_string(seed);
    out.object = model.spec->name;
    const core::metrics::AlignmentMetrics a = core::metrics::alignment_metrics(
        input.model->tree(), input.scene.points, input.T_scene_model, input.metrics);
    out.score_before = mit::overlap_score(a, model.points, input.scene.points, input.T_scene_model);
    out.adds_before = core::metrics::adds_error(model.points, input.T_scene_model, T_cam_truth);
    out.adds_hypothesis =
        core::metrics::adds_error(model.points, input.T_scene_model_init, T_cam_truth);
    out.result = mitigation->run(input, config.budget);
    out.adds_after = core::metrics::adds_error(model.points, out.result.T_scene_model, T_cam_truth);
    outcomes.push_back(std::move(out));
    progress.tick();
  }
  progress.finish();
  return outcomes;
}

// The registrations of recorded samples: those of --scene-config if given, else those the first
// dataset was generated with (its config.yaml), so the mitigation's ICP is the data's.
config::RegisterConfig recorded_registration(const MitigateOptions& o) {
  if (!o.scene_config.empty()) return config::load_scene_config(o.scene_config).registration;
  if (o.data.empty()) throw core::InputError("--data", "name at least one dataset folder");
  const std::filesystem::path generated = std::filesystem::path(o.data.front()) / "config.yaml";
  if (!std::filesystem::is_regular_file(generated)) {
    throw core::InputError(generated.string(),
                           "missing: not a dataset folder, or give the registrations with "
                           "--scene-config");
  }
  return config::load_scene_config(generated.string()).registration;
}

// The samples of recorded datasets: plain ICP from the stored hypothesis, then the mitigation.
std::vector<Outcome> recorded_outcomes(const MitigateOptions& o, core::ErrorCase error_case,
                                       const config::MitigationConfig& config,
                                       std::string& data_hash) {
  if (error_case == core::ErrorCase::occlusion) {
    throw core::InputError("--case",
                           "occlusion moves the camera, which recorded samples cannot: run it on "
                           "live scenes (--scenes)");
  }
  const config::RegisterConfig registration = recorded_registration(o);
  const std::unique_ptr<mit::Mitigation> mitigation = loop::make_mitigation(error_case, config);
  const training::ReconstructionData data =
      training::load_reconstruction_data(o.data, {static_cast<int>(error_case)}, 32, 16);
  data_hash = data.data_hash;
  const std::size_t n = o.limit > 0 ? std::min(o.limit, data.size()) : data.size();
  std::vector<std::unique_ptr<core::registration::ModelIndex>> indices(data.model_clouds.size());
  io::Progress progress(static_cast<int>(n), 0, true, std::string(mitigation->name()) + " samples");
  std::vector<Outcome> outcomes;
  for (std::size_t i = 0; i < n; ++i) {
    // The sample: its model, scene cloud, hypothesis and truth.
    const int m = data.model_of[i];
    const std::vector<float>& cloud = data.model_clouds[static_cast<std::size_t>(m)];
    std::vector<Eigen::Vector3d> model(cloud.size() / 3);
    for (std::size_t p = 0; p < model.size(); ++p)
      model[p] = Eigen::Vector3d(cloud[3 * p], cloud[3 * p + 1], cloud[3 * p + 2]);
    if (!indices[static_cast<std::size_t>(m)]) {
      indices[static_cast<std::size_t>(m)] =
          std::make_unique<core::registration::ModelIndex>(model, registration.index);
    }
    mit::Input input;
    input.model = indices[static_cast<std::size_t>(m)].get();
    const std::size_t stored = static_cast<std::size_t>(data.stored_points);
    for (std::size_t p = 0; p < stored; ++p) {
      const float* q = data.full_scene.data() + (i * stored + p) * 3;
      input.scene.points.emplace_back(q[0], q[1], q[2]);
    }
    input.T_scene_model_init = training::pose_at(data.T_cam_object_init, i);
    if (!o.hypothesis_offset.empty()) {
      // A harder start: the hypothesis moved by the given distance along and turned by the given
      // angle about directions drawn from the sample's index (the same for every run).
      std::mt19937_64 rng(data.sample_index[i] * 7919 +
                          static_cast<std::uint64_t>(data.dataset[i]));
      std::normal_distribution<double> g(0.0, 1.0);
      const Eigen::Vector3d t =
          Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized() * o.hypothesis_offset[0];
      const Eigen::Vector3d axis = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
      Eigen::Isometry3d offset = Eigen::Isometry3d::Identity();
      offset.linear() =
          Eigen::AngleAxisd(o.hypothesis_offset[1] * M_PI / 180.0, axis).toRotationMatrix();
      const Eigen::Vector3d c = input.T_scene_model_init * Eigen::Vector3d::Zero();
      // Turn about the object's origin, then shift: T' = Trans(t) * Trans(c) * R * Trans(-c) * T.
      input.T_scene_model_init = Eigen::Translation3d(t + c) * offset * Eigen::Translation3d(-c) *
                                 input.T_scene_model_init;
    }
    input.attribution = error_case;
    input.probabilities[static_cast<std::size_t>(error_case)] = 1.0;
    input.icp = registration.icp;
    input.metrics = registration.metrics;
    const Eigen::Isometry3d T_truth = training::pose_at(data.T_cam_object, i);
    // Plain ICP from the hypothesis (the estimate that failed), then the mitigation.
    input.T_scene_model =
        core::registration::icp(*input.model, input.scene, input.T_scene_model_init, input.icp)
            .T_scene_model;
    Outcome out;
    out.id = std::to_string(data.dataset[i]) + "/" + std::to_string(data.sample_index[i]);
    out.object = data.object[i];
    const core::metrics::AlignmentMetrics a = core::metrics::alignment_metrics(
        input.model->tree(), input.scene.points, input.T_scene_model, input.metrics);
    out.score_before = mit::overlap_score(a, model, input.scene.points, input.T_scene_model);
    out.adds_before = core::metrics::adds_error(model, input.T_scene_model, T_truth);
    out.adds_hypothesis = core::metrics::adds_error(model, input.T_scene_model_init, T_truth);
    out.result = mitigation->run(input, config.budget);
    out.adds_after = core::metrics::adds_error(model, out.result.T_scene_model, T_truth);
    outcomes.push_back(std::move(out));
    progress.tick();
  }
  progress.finish();
  return outcomes;
}

int mitigate(const MitigateOptions& o) {
  const std::optional<core::ErrorCase> error_case = core::error_case_from_string(o.error_case);
  if (!error_case || *error_case == core::ErrorCase::none) {
    throw core::InputError("--case",
                           "must be noise, bad_init or occlusion, got '" + o.error_case + "'");
  }
  if (o.data.empty() == (o.scenes <= 0)) {
    throw core::InputError(
        "mitigate", "give either --data DIR... (recorded samples) or --scenes N (live scenes)");
  }
  if (!o.hypothesis_offset.empty() &&
      (o.scenes > 0 || o.hypothesis_offset.size() != 2 || !(o.hypothesis_offset[0] >= 0) ||
       !(o.hypothesis_offset[1] >= 0))) {
    throw core::InputError("--hypothesis-offset",
                           "two values >= 0 (metres, degrees), for recorded samples only");
  }
  const config::MitigationConfig config = config::load_mitigation_config(o.config);
  // The report folder is checked before any work; it appears only when the report is whole.
  std::optional<io::OutputDir> out;
  if (!o.out.empty()) out.emplace(o.out, o.force);
  core::learning::set_threads(1);  // every figure is a single-thread one
  std::string data_hash;
  const std::vector<Outcome> outcomes = o.scenes > 0
                                            ? live_outcomes(o, *error_case, config)
                                            : recorded_outcomes(o, *error_case, config, data_hash);
  if (outcomes.empty()) throw core::InputError("--data", "no sample of the case to mitigate");
  const std::size_t n = outcomes.size();
  std::size_t before_ok = 0, after_ok = 0, hypothesis_ok = 0;
  std::vector<double> ms;
  double mean_evaluations = 0.0, mean_views = 0.0;
  std::map<std::string, std::size_t> stops;
  std::string csv =
      "id,object,adds_hypothesis,adds_before,adds_after,score_before,score_after,evaluations,views,"
      "ms,stop\n";
  for (const Outcome& out : outcomes) {
    const mit::Result& r = out.result;
    before_ok += out.adds_before < o.adds_threshold;
    after_ok += out.adds_after < o.adds_threshold;
    hypothesis_ok += out.adds_hypothesis < o.adds_threshold;
    ms.push_back(r.ms);
    mean_evaluations += r.evaluations / static_cast<double>(n);
    mean_views += r.views / static_cast<double>(n);
    ++stops[std::string(mit::to_string(r.stop))];
    char row[512];
    std::snprintf(row, sizeof(row), "%s,%s,%.6f,%.6f,%.6f,%.6f,%.6f,%d,%d,%.3f,%s\n",
                  out.id.c_str(), out.object.c_str(), out.adds_hypothesis, out.adds_before,
                  out.adds_after, out.score_before, r.score, r.evaluations, r.views, r.ms,
                  std::string(mit::to_string(r.stop)).c_str());
    csv += row;
  }
  const std::string mitigation_name =
      *error_case == core::ErrorCase::noise
          ? (config.noise == config::NoiseMitigation::robust_icp ? "robust_icp" : "reconstruction")
      : *error_case == core::ErrorCase::bad_init ? "bo_icp"
                                                 : "next_best_view";
  nlohmann::json metrics = {
      {"case", o.error_case},
      {"mitigation", mitigation_name},
      {"n", n},
      {"adds_threshold", o.adds_threshold},
      {"success_before", static_cast<double>(before_ok) / static_cast<double>(n)},
      {"success_after", static_cast<double>(after_ok) / static_cast<double>(n)},
      {"hypothesis_success", static_cast<double>(hypothesis_ok) / static_cast<double>(n)},
      {"evaluations_mean", mean_evaluations},
      {"views_mean", mean_views},
      {"ms_median", io::quantile(ms, 0.5)},
      {"ms_p95", io::quantile(ms, 0.95)},
      {"stops", stops},
      {"hypothesis_offset", o.hypothesis_offset},
      {"source",
       o.scenes > 0 ? "live scenes, backend " + o.backend + ", seeds from " + std::to_string(o.seed)
                    : "recorded samples"},
      {"data", training::folder_names(o.data)},
      {"data_hash", data_hash},
      {"revision", kGitRevision}};
  char table[768];
  std::snprintf(table, sizeof(table),
                "| case | mitigation | scenes | ADD-S < %.0f cm: plain ICP | after | the "
                "hypothesis alone | evaluations (mean) | views (mean) | ms median / p95 |\n"
                "| --- | --- | --- | --- | --- | --- | --- | --- | --- |\n| %s | %s | %zu | %.1f "
                "%% | %.1f %% | %.1f %% | %.1f | %.2f | %.1f / %.1f |\n",
                100 * o.adds_threshold, o.error_case.c_str(), mitigation_name.c_str(), n,
                100.0 * static_cast<double>(before_ok) / static_cast<double>(n),
                100.0 * static_cast<double>(after_ok) / static_cast<double>(n),
                100.0 * static_cast<double>(hypothesis_ok) / static_cast<double>(n),
                mean_evaluations, mean_views, io::quantile(ms, 0.5), io::quantile(ms, 0.95));
  std::cout << table << "stopped: " << nlohmann::json(stops).dump() << "\n";
  if (out) {
    const std::filesystem::path partial = out->dir();
    std::ofstream(partial / "metrics.json") << metrics.dump(2) << "\n";
    std::ofstream(partial / "report.md")
        << "# " << mitigation_name << " on the " << o.error_case << " case\n\n"
        << metrics["source"].get<std::string>() << ", data "
        << training::folder_names(o.data).dump() << ", revision " << kGitRevision
        << ", oracle attribution\n\n"
        << table << "\nstopped: " << nlohmann::json(stops).dump() << "\n";
    std::ofstream(partial / "samples.csv") << csv;
    out->commit();
    std::cout << "wrote " << out->target().string() << "/\n";
  }
  return 0;
}

}  // namespace

void add_mitigate_command(CLI::App& app, std::function<int()>& run) {
  auto o = std::make_shared<MitigateOptions>();
  app.add_option("--config", o->config, "configs/mitigation.yaml")->required();
  app.add_option("--data", o->data,
                 "recorded samples: dataset folders (posetriage generate) whose samples of the "
                 "case are mitigated");
  app.add_option("--scenes", o->scenes,
                 "live scenes: this many, prepared by the backend (seeds --seed, --seed + 1, ...)")
      ->check(whole_number(1));
  app.add_option("--scene-config", o->scene_config,
                 "the scene config: live scenes, with the robot (configs/run.yaml); recorded "
                 "samples, their registrations (default: the first dataset's config.yaml)");
  app.add_option("--backend", o->backend, "live scenes: sim or remote");
  app.add_option("--endpoint", o->endpoint,
                 "live scenes, remote: the robot server (default: robot.remote.endpoint)");
  app.add_option("--seed", o->seed, "live scenes: the first scene seed")->check(whole_number(0));
  app.add_option(
      "--object", o->object,
      "live scenes: catalog name of the target (default: the scene config's scene.target)");
  app.add_option(
         "--case", o->error_case,
         "noise (reconstruction), bad_init (BO-ICP) or occlusion (next-best-view, live only)")
      ->required();
  app.add_option("--limit", o->limit, "at most this many samples (default: all)")
      ->check(whole_number(1));
  app.add_option("--hypothesis-offset", o->hypothesis_offset,
                 "recorded samples: move every hypothesis by M metres and turn it by D degrees "
                 "(random directions per sample)")
      ->expected(2);
  app.add_option("--out", o->out, "report folder: metrics.json, report.md, samples.csv");
  app.add_flag("--force", o->force, "replace an existing, non-empty report folder");
  app.callback([&run, o] { run = [o] { return mitigate(*o); }; });
}

}  // namespace posetriage::experiments::commands
