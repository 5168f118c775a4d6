// posetriage mitigate: one error case's mitigation on recorded samples (oracle attribution),
// before/after figures: ADD-S success, evaluations, views, time, why each run stopped.

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "core/error_case.hpp"
#include "core/learning/reconstructor.hpp"
#include "core/metrics/pose_error.hpp"
#include "core/mitigation/reconstruction.hpp"
#include "core/registration/icp.hpp"
#include "core/registration/model_index.hpp"
#include "experiments/commands/commands.hpp"
#include "experiments/commands/mitigations.hpp"
#include "experiments/config/mitigation_config.hpp"
#include "experiments/learning/reconstruction_data.hpp"
#include "experiments/learning/report.hpp"
#include "experiments/revision.hpp"

namespace posetriage::experiments {

namespace {

namespace mit = core::mitigation;

struct MitigateOptions {
  std::string config;
  std::vector<std::string> data;
  std::string error_case;
  std::size_t limit = 0;
  std::string out;
  double adds_threshold = 0.01;
};

Eigen::Isometry3d pose_at(const std::vector<double>& column, std::size_t i) {
  Eigen::Isometry3d T;
  T.matrix() = Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(column.data() + 16 * i);
  return T;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

int mitigate(const MitigateOptions& o) {
  const std::optional<core::ErrorCase> error_case = core::error_case_from_string(o.error_case);
  if (!error_case || *error_case == core::ErrorCase::none) {
    throw core::InputError("--case", "must be noise, bad_init or occlusion, got '" + o.error_case + "'");
  }
  if (*error_case == core::ErrorCase::occlusion) {
    throw core::InputError("--case", "occlusion moves the camera, which recorded samples cannot: run it on live scenes");
  }
  const MitigationConfig config = load_mitigation_config(o.config);
  const std::unique_ptr<mit::Mitigation> mitigation = make_mitigation(*error_case, config);
  const ReconstructionData data = load_reconstruction_data(o.data, {static_cast<int>(*error_case)}, 32, 16);
  const std::size_t n = o.limit > 0 ? std::min(o.limit, data.size()) : data.size();

  std::vector<std::unique_ptr<core::ModelIndex>> indices(data.model_clouds.size());
  std::size_t before_ok = 0, after_ok = 0;
  std::vector<double> ms, evaluations;
  std::map<std::string, std::size_t> stops;
  std::string csv = "dataset,sample_index,object,adds_before,adds_after,score_before,score_after,evaluations,views,ms,stop\n";
  for (std::size_t i = 0; i < n; ++i) {
    // The sample: its model, scene cloud, hypothesis and truth.
    const int m = data.model_of[i];
    const std::vector<float>& cloud = data.model_clouds[static_cast<std::size_t>(m)];
    std::vector<Eigen::Vector3d> model(cloud.size() / 3);
    for (std::size_t p = 0; p < model.size(); ++p) model[p] = Eigen::Vector3d(cloud[3 * p], cloud[3 * p + 1], cloud[3 * p + 2]);
    if (!indices[static_cast<std::size_t>(m)]) {
      indices[static_cast<std::size_t>(m)] = std::make_unique<core::ModelIndex>(model, config.registration.index);
    }
    mit::Input input;
    input.model = indices[static_cast<std::size_t>(m)].get();
    const std::size_t stored = static_cast<std::size_t>(data.stored_points);
    for (std::size_t p = 0; p < stored; ++p) {
      const float* q = data.full_scene.data() + (i * stored + p) * 3;
      input.scene.points.emplace_back(q[0], q[1], q[2]);
    }
    input.T_scene_model_init = pose_at(data.T_cam_object_init, i);
    input.attribution = *error_case;
    input.probabilities[static_cast<std::size_t>(*error_case)] = 1.0;
    input.icp = config.registration.icp;
    input.metrics = config.registration.metrics;
    const Eigen::Isometry3d T_truth = pose_at(data.T_cam_object, i);
    // Plain ICP from the hypothesis (the estimate that failed), then the mitigation.
    input.T_scene_model = core::icp(*input.model, input.scene, input.T_scene_model_init, input.icp).T_scene_model;
    const core::AlignmentMetrics a = core::alignment_metrics(input.model->tree(), input.scene.points, input.T_scene_model, input.metrics);
    const double score_before = mit::overlap_score(a, model, input.scene.points, input.T_scene_model);
    const double adds_before = core::adds_error(model, input.T_scene_model, T_truth);
    const mit::Result r = mitigation->run(input, config.budget);
    const double adds_after = core::adds_error(model, r.T_scene_model, T_truth);
    before_ok += adds_before < o.adds_threshold;
    after_ok += adds_after < o.adds_threshold;
    ms.push_back(r.ms);
    evaluations.push_back(r.evaluations);
    ++stops[std::string(mit::to_string(r.stop))];
    char row[512];
    std::snprintf(row, sizeof(row), "%d,%llu,%s,%.6f,%.6f,%.6f,%.6f,%d,%d,%.3f,%s\n", data.dataset[i],
                  static_cast<unsigned long long>(data.sample_index[i]), data.object[i].c_str(), adds_before, adds_after,
                  score_before, r.score, r.evaluations, r.views, r.ms, std::string(mit::to_string(r.stop)).c_str());
    csv += row;
    std::cerr << "\r" << mitigation->name() << ": " << i + 1 << "/" << n << " samples, ADD-S success " << before_ok << " -> "
              << after_ok << "      " << std::flush;
  }
  std::cerr << "\n";
  double mean_evaluations = 0.0;
  for (const double e : evaluations) mean_evaluations += e / static_cast<double>(n);
  nlohmann::json metrics = {{"case", o.error_case},
                            {"mitigation", std::string(mitigation->name())},
                            {"n", n},
                            {"adds_threshold", o.adds_threshold},
                            {"success_before", static_cast<double>(before_ok) / static_cast<double>(n)},
                            {"success_after", static_cast<double>(after_ok) / static_cast<double>(n)},
                            {"evaluations_mean", mean_evaluations},
                            {"ms_median", quantile(ms, 0.5)},
                            {"ms_p95", quantile(ms, 0.95)},
                            {"stops", stops},
                            {"data", folder_names(o.data)},
                            {"data_hash", data.data_hash},
                            {"revision", kGitRevision}};
  char table[512];
  std::snprintf(table, sizeof(table),
                "| case | mitigation | scenes | ADD-S < %.0f cm before | after | evaluations (mean) | ms median / p95 |\n"
                "| --- | --- | --- | --- | --- | --- | --- |\n| %s | %s | %zu | %.1f %% | %.1f %% | %.1f | %.1f / %.1f |\n",
                100 * o.adds_threshold, o.error_case.c_str(), std::string(mitigation->name()).c_str(), n,
                100.0 * static_cast<double>(before_ok) / static_cast<double>(n),
                100.0 * static_cast<double>(after_ok) / static_cast<double>(n), mean_evaluations, quantile(ms, 0.5),
                quantile(ms, 0.95));
  std::cout << table << "stopped: " << nlohmann::json(stops).dump() << "\n";
  if (!o.out.empty()) {
    namespace fs = std::filesystem;
    const fs::path out = fs::path(o.out).lexically_normal(), partial = out.string() + ".partial";
    fs::remove_all(partial);
    fs::create_directories(partial);
    std::ofstream(partial / "metrics.json") << metrics.dump(2) << "\n";
    std::ofstream(partial / "report.md") << "# " << mitigation->name() << " on the " << o.error_case << " case\n\n"
                                         << "data " << folder_names(o.data).dump() << " (" << data.data_hash << "), revision "
                                         << kGitRevision << ", oracle attribution\n\n" << table << "\nstopped: "
                                         << nlohmann::json(stops).dump() << "\n";
    std::ofstream(partial / "samples.csv") << csv;
    fs::remove_all(out);
    fs::rename(partial, out);
    std::cout << "wrote " << out.string() << "/\n";
  }
  return 0;
}

}  // namespace

void add_mitigate_command(CLI::App& app, std::function<int()>& run) {
  auto o = std::make_shared<MitigateOptions>();
  app.add_option("--config", o->config, "configs/mitigation.yaml")->required();
  app.add_option("--data", o->data, "dataset folders (posetriage generate) whose samples of the case are mitigated")->required();
  app.add_option("--case", o->error_case, "noise (reconstruction) or bad_init (BO-ICP)")->required();
  app.add_option("--limit", o->limit, "at most this many samples (0: all)");
  app.add_option("--out", o->out, "report folder: metrics.json, report.md, samples.csv");
  app.callback([&run, o] { run = [o] { return mitigate(*o); }; });
}

}  // namespace posetriage::experiments
