// BO-ICP on the bad-initialisation samples of a generated dataset: how often the estimate ends
// within ADD-S < 1 cm before (the stored plain-ICP estimate) and after the mitigation, the ICP
// runs it used and its wall time (single thread).
//
//   nice build/posetriage_bo_icp_bench DATASET_DIR [N] [CONFIG.yaml]
// N (default 100) bad_init samples in sample order; CONFIG holds a `bo_icp:` section (default:
// the built-in defaults, which configs/mitigation.yaml documents).

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/error_case.hpp"
#include "core/metrics/alignment.hpp"
#include "core/metrics/pose_error.hpp"
#include "core/mitigation/bo_icp.hpp"
#include "experiments/config/bo_icp_config.hpp"
#include "experiments/dataset/h5_file.hpp"
#include "experiments/dataset/sample_table.hpp"

namespace {

using namespace posetriage;
namespace fs = std::filesystem;

// Pose i of a [n, 4, 4] row-major column.
Eigen::Isometry3d pose_at(const std::vector<double>& column, std::size_t i) {
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c)
      m(r, c) = column[16 * i + 4 * static_cast<std::size_t>(r) + static_cast<std::size_t>(c)];
  }
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.matrix() = m;
  return T;
}

double percentile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const std::size_t k = static_cast<std::size_t>(q * static_cast<double>(values.size() - 1) + 0.5);
  return values[std::min(k, values.size() - 1)];
}

double mean(const std::vector<double>& values) {
  double sum = 0.0;
  for (double v : values) sum += v;
  return values.empty() ? 0.0 : sum / static_cast<double>(values.size());
}

// One object's model cloud and its index, built once.
struct Model {
  std::string name;
  std::vector<Eigen::Vector3d> points;
  std::unique_ptr<core::registration::ModelIndex> index;
};

int run(const std::string& dir, int wanted, const std::string& config_file) {
  const core::mitigation::BoIcpConfig config =
      config_file.empty() ? core::mitigation::BoIcpConfig{}
                          : experiments::config::load_bo_icp_config(config_file);
  std::cout << "# dataset " << dir << ", N = " << wanted << ", config "
            << (config_file.empty() ? "built-in defaults" : config_file) << "\n"
            << experiments::config::to_yaml(config);
  core::mitigation::BoIcp bo(config);

  std::vector<fs::path> shards;
  for (const auto& e : fs::directory_iterator(fs::path(dir) / "samples")) {
    if (e.path().extension() == ".h5") shards.push_back(e.path());
  }
  std::sort(shards.begin(), shards.end());
  if (shards.empty()) throw core::InputError(dir, "holds no samples/*.h5 files");

  std::vector<double> ms, runs;
  int done = 0, before_ok = 0, after_ok = 0, worse = 0, from_truth_ok = 0;
  std::map<std::string, std::pair<int, int>> per_object;  // name -> (samples, successes after)
  for (const fs::path& path : shards) {
    if (done >= wanted) break;
    const experiments::dataset::H5File file = experiments::dataset::H5File::open(path.string());
    const experiments::dataset::SampleTable table = experiments::dataset::SampleTable::read(file);
    // The model clouds of this shard, by obj_id.
    std::map<int, Model> models;
    for (const std::string& m : file.members("/models")) {
      const std::string record = "/models/" + m;
      Model model;
      model.name = file.string_attribute(record, "name");
      const std::vector<float> xyz = file.read<float>(record);
      for (std::size_t k = 0; k + 2 < xyz.size(); k += 3)
        model.points.emplace_back(xyz[k], xyz[k + 1], xyz[k + 2]);
      model.index = std::make_unique<core::registration::ModelIndex>(model.points);
      models[static_cast<int>(file.int_attribute(record, "obj_id"))] = std::move(model);
    }
    for (std::size_t i = 0; i < table.size() && done < wanted; ++i) {
      if (table.error_case[i] != static_cast<std::int8_t>(core::ErrorCase::bad_init)) continue;
      const Model& model = models.at(table.object_id[i]);
      core::mitigation::Input input;
      input.model = model.index.get();
      const float* p = table.scene_points.data() + i * static_cast<std::size_t>(table.points) * 3;
      for (int k = 0; k < table.points; ++k)
        input.scene.points.emplace_back(p[3 * k], p[3 * k + 1], p[3 * k + 2]);
      input.T_scene_model_init = pose_at(table.T_cam_object_init, i);
      input.T_scene_model = pose_at(table.T_cam_object_icp, i);
      input.attribution = core::ErrorCase::bad_init;
      const Eigen::Isometry3d T_truth = pose_at(table.T_cam_object, i);

      const core::mitigation::Result r = bo.run(input, {});
      const double before = core::metrics::adds_error(model.points, input.T_scene_model, T_truth);
      const double after = core::metrics::adds_error(model.points, r.T_scene_model, T_truth);
      // What the objective says of the truth, and where ICP from the truth ends: a failure with
      // a truth score below the result's is the objective's, not the search's.
      const double truth_score = core::mitigation::overlap_score(
          core::metrics::alignment_metrics(model.index->tree(), input.scene.points, T_truth,
                                           input.metrics),
          model.points, input.scene.points, T_truth);
      const double from_truth = core::metrics::adds_error(
          model.points,
          core::registration::icp(*model.index, input.scene, T_truth, input.icp).T_scene_model,
          T_truth);
      double search_ms = 0.0;
      // The first step whose ICP result is within 1 cm: how soon the search finds the basin.
      std::size_t first_good = r.trace.size();
      for (std::size_t k = 0; k < r.trace.size(); ++k) {
        search_ms += r.trace[k].ms;
        if (first_good == r.trace.size() &&
            core::metrics::adds_error(model.points, r.trace[k].T_scene_model, T_truth) < 0.01) {
          first_good = k;
        }
      }
      before_ok += before < 0.01;
      after_ok += after < 0.01;
      worse += before < 0.01 && after >= 0.01;
      ms.push_back(r.ms);
      runs.push_back(r.evaluations);
      auto& object = per_object[model.name];
      ++object.first;
      object.second += after < 0.01;
      ++done;
      from_truth_ok += from_truth < 0.01;
      std::printf(
          "sample %6llu %-22s adds %.4f -> %.4f m (icp from truth %.4f)  score %.3f (truth %.3f)  "
          "runs %3d (first < 1 cm at %3zu)  "
          "%6.1f ms (icp+score %.1f)  %s\n",
          static_cast<unsigned long long>(table.sample_index[i]), model.name.c_str(), before, after,
          from_truth, r.score, truth_score, r.evaluations, first_good, r.ms, search_ms,
          r.message.c_str());
    }
  }

  std::printf(
      "\n| N | ADD-S < 1 cm, plain ICP | after BO-ICP | made worse | ICP runs (mean) | ms median | "
      "ms p95 |\n");
  std::printf("| --- | --- | --- | --- | --- | --- | --- |\n");
  std::printf("| %d | %.1f %% | %.1f %% | %d | %.1f | %.1f | %.1f |\n", done,
              100.0 * before_ok / std::max(1, done), 100.0 * after_ok / std::max(1, done), worse,
              mean(runs), percentile(ms, 0.5), percentile(ms, 0.95));
  std::printf(
      "\nICP started at the truth ends below 1 cm on %d / %d (the ceiling of any start search)\n",
      from_truth_ok, done);
  std::printf("\nper object (after BO-ICP):\n");
  for (const auto& [name, counts] : per_object) {
    std::printf("  %-22s %3d / %3d\n", name.c_str(), counts.second, counts.first);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || argc > 4) {
    std::cerr << "usage: " << argv[0] << " DATASET_DIR [N] [CONFIG.yaml]\n";
    return 2;
  }
  try {
    return run(argv[1], argc > 2 ? std::stoi(argv[2]) : 100, argc > 3 ? argv[3] : "");
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
}
