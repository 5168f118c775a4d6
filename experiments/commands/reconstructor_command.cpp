// posetriage train reconstructor and posetriage eval reconstructor.

#include "experiments/commands/reconstructor_command.hpp"
#include "experiments/io/statistics.hpp"

#include "experiments/io/output_dir.hpp"
#include "experiments/io/progress.hpp"

#include <unistd.h>
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "core/error_case.hpp"
#include "core/learning/reconstructor.hpp"
#include "core/metrics/pose_error.hpp"
#include "core/registration/icp.hpp"
#include "core/registration/model_index.hpp"
#include "experiments/config/train_config.hpp"
#include "experiments/revision.hpp"
#include "experiments/training/learning_data.hpp"
#include "experiments/training/reconstruction_data.hpp"
#include "experiments/training/report.hpp"
#include "experiments/training/split.hpp"

namespace posetriage::experiments::commands {

namespace {

namespace learning = core::learning;

std::vector<int> case_labels(const std::vector<std::string>& cases) {
  std::vector<int> out;
  for (const std::string& name : cases)
    out.push_back(static_cast<int>(*core::error_case_from_string(name)));
  return out;
}

training::Split split(const training::ReconstructionData& d, const config::TrainConfig& c) {
  std::vector<std::int64_t> rows(d.size());
  for (std::size_t i = 0; i < rows.size(); ++i) rows[i] = static_cast<std::int64_t>(i);
  return training::split_samples(d.object, d.dataset, d.sample_index, rows, c.validation, c.test,
                                 c.unseen_objects, c.split_seed);
}

std::vector<Eigen::Vector3d> points_of(const float* p, std::size_t n) {
  std::vector<Eigen::Vector3d> out(n);
  for (std::size_t i = 0; i < n; ++i)
    out[i] = Eigen::Vector3d(p[3 * i], p[3 * i + 1], p[3 * i + 2]);
  return out;
}

std::vector<float> floats_of(const std::vector<Eigen::Vector3d>& points) {
  std::vector<float> out;
  out.reserve(3 * points.size());
  for (const Eigen::Vector3d& p : points)
    out.insert(out.end(), {float(p.x()), float(p.y()), float(p.z())});
  return out;
}

// The figures of one evaluation set: Chamfer to the clean cloud and ICP's ADD-S success, each
// before and after the reconstruction (and ICP on the clean cloud, the bound), and the time.
struct SetFigures {
  std::size_t n = 0;
  double chamfer_before = 0.0, chamfer_after = 0.0;          // mean, m
  std::size_t icp_before = 0, icp_after = 0, icp_clean = 0;  // ADD-S below the threshold
  std::size_t hypothesis = 0;  // the initial hypothesis itself below the threshold (no ICP at all)
  std::vector<double> ms;
  nlohmann::json json(double threshold) const {
    const double count = n ? static_cast<double>(n) : 1.0;
    return {{"n", n},
            {"chamfer_before_mm", 1e3 * chamfer_before / count},
            {"chamfer_after_mm", 1e3 * chamfer_after / count},
            {"adds_threshold", threshold},
            {"icp_success_before", icp_before / count},
            {"icp_success_after", icp_after / count},
            {"icp_success_clean", icp_clean / count},
            {"hypothesis_success", hypothesis / count},
            {"ms_median", io::quantile(ms, 0.5)},
            {"ms_p95", io::quantile(ms, 0.95)}};
  }
};

SetFigures evaluate(const learning::Reconstructor& net, const training::ReconstructionData& d,
                    const std::vector<std::int64_t>& set, double threshold) {
  const int N = net.points(), M = net.model_points();
  const std::size_t stored = static_cast<std::size_t>(d.stored_points);
  std::vector<std::unique_ptr<core::registration::ModelIndex>> indices(d.model_clouds.size());
  SetFigures f;
  for (const std::int64_t k : set) {
    const std::size_t i = static_cast<std::size_t>(k);
    const int m = d.model_of[i];
    const std::vector<Eigen::Vector3d> model =
        points_of(d.model_clouds[static_cast<std::size_t>(m)].data(),
                  d.model_clouds[static_cast<std::size_t>(m)].size() / 3);
    if (!indices[static_cast<std::size_t>(m)])
      indices[static_cast<std::size_t>(m)] =
          std::make_unique<core::registration::ModelIndex>(model);
    const core::registration::ModelIndex& index = *indices[static_cast<std::size_t>(m)];
    const std::vector<Eigen::Vector3d> scene =
        points_of(d.full_scene.data() + i * stored * 3, stored);
    const std::vector<Eigen::Vector3d> clean =
        points_of(d.full_clean.data() + i * stored * 3, stored);
    const Eigen::Isometry3d T_init = training::pose_at(d.T_cam_object_init, i),
                            T_truth = training::pose_at(d.T_cam_object, i);
    // Reconstruct: the network sees the first N points (farthest-point order) and moves all.
    const auto start = std::chrono::steady_clock::now();
    const std::vector<Eigen::Vector3d> placed = core::geometry::transformed(
        std::vector<Eigen::Vector3d>(model.begin(), model.begin() + M), T_init);
    const std::vector<Eigen::Vector3d> rec = net.reconstruct(
        scene, std::vector<Eigen::Vector3d>(scene.begin(), scene.begin() + N), placed);
    f.ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
            .count());
    const std::vector<float> clean_f = floats_of(clean);
    f.chamfer_before += learning::chamfer_distance(floats_of(scene), clean_f);
    f.chamfer_after += learning::chamfer_distance(floats_of(rec), clean_f);
    // ICP from the hypothesis on each cloud.
    const auto success = [&](const std::vector<Eigen::Vector3d>& cloud) {
      core::geometry::PointCloud c;
      c.points = cloud;
      return core::metrics::adds_error(model,
                                       core::registration::icp(index, c, T_init).T_scene_model,
                                       T_truth) < threshold;
    };
    f.icp_before += success(scene);
    f.icp_after += success(rec);
    f.icp_clean += success(clean);
    f.hypothesis += core::metrics::adds_error(model, T_init, T_truth) < threshold;
    ++f.n;
  }
  return f;
}

}  // namespace

int train_reconstructor_model(const std::vector<std::string>& dirs, const std::string& config_file,
                              const std::string& out) {
  const config::TrainConfig config = config::load_train_config(config_file, "reconstructor");
  if (out.empty()) throw core::InputError("--out", "name the model file to write");
  const training::ReconstructionData data = training::load_reconstruction_data(
      dirs, case_labels(config.cases), config.points, config.model_points);
  const training::Split sets = split(data, config);
  const learning::CloudPairs train_set = data.pairs.subset(sets.train);
  const learning::CloudPairs validation = data.pairs.subset(sets.validation);

  learning::TrainSettings s;
  s.epochs = config.epochs;
  s.batch_size = config.batch_size;
  s.learning_rate = config.learning_rate;
  s.weight_decay = config.weight_decay;
  s.seed = config.seed;
  s.threads = config.threads;
  auto batches = std::make_shared<io::EpochBatches>(isatty(STDERR_FILENO) != 0);
  s.on_batch = [batches](int done, int total, double loss) {
    batches->batch(
        done, total,
        "chamfer " + core::format_number(1e3 * loss * learning::kReconstructionScale) + " mm");
  };
  s.on_epoch = [batches](const learning::EpochReport& e) {
    batches->clear();
    char line[160];
    if (e.epoch == 0) {
      std::snprintf(line, sizeof(line),
                    "epoch   0/%d  val %.3f mm (the untrained network: its input)\n", e.epochs,
                    1e3 * e.val_loss * learning::kReconstructionScale);
      std::cerr << line << std::flush;
      return;
    }
    std::snprintf(
        line, sizeof(line), "\repoch %3d/%d  chamfer train %.3f mm  val %.3f mm  %.1f s%s\n",
        e.epoch, e.epochs, 1e3 * e.loss * learning::kReconstructionScale,
        1e3 * e.val_loss * learning::kReconstructionScale, e.seconds, e.best ? "  best" : "");
    std::cerr << line << std::flush;
  };
  learning::Reconstructor network(config.architecture, config.points, config.model_points,
                                  config.seed);
  if (!config.init.empty()) {
    // Fine-tuning: the weights of a reconstructor of the same architecture and input sizes.
    learning::ModelMeta init_meta;
    learning::Reconstructor init = learning::Reconstructor::load(config.init, &init_meta);
    if (init.points() != config.points || init.model_points() != config.model_points ||
        init.parameters() != network.parameters()) {
      throw core::InputError(
          config.init, "training.init: the model takes " + std::to_string(init.points()) +
                           " scene and " + std::to_string(init.model_points()) + " model points (" +
                           std::to_string(init.parameters()) + " parameters), the config " +
                           std::to_string(config.points) + " and " +
                           std::to_string(config.model_points) + " (" +
                           std::to_string(network.parameters()) + ")");
    }
    network = std::move(init);
    std::cerr << "fine-tuning from " << config.init << "\n";
  }
  std::cerr << "train reconstructor (" << network.parameters()
            << " parameters): " << train_set.size() << " training, " << validation.size()
            << " validation, " << sets.test.size() << " test samples of seen objects, "
            << sets.unseen.size() << " of unseen objects\n";
  const auto start = std::chrono::steady_clock::now();
  const learning::TrainResult result =
      learning::train_reconstructor(network, train_set, validation, s);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  learning::ModelMeta meta;
  meta.kind = "reconstructor";
  meta.architecture = config.architecture;
  meta.input_shape = {config.points, 3, config.model_points};
  meta.normalisation = learning::kReconstructionNormalisation;
  meta.training_config = config.yaml;
  meta.data_hash = data.data_hash;
  meta.created_by = kGitRevision;
  nlohmann::json history = nlohmann::json::array();
  for (const auto& e : result.epochs) {
    history.push_back(
        {{"epoch", e.epoch}, {"loss", e.loss}, {"val_loss", e.val_loss}, {"seconds", e.seconds}});
  }
  meta.training_report = nlohmann::json{{"history", history},
                                        {"best_epoch", result.best_epoch},
                                        {"best_val_chamfer_mm", 1e3 * result.best_val_loss *
                                                                    learning::kReconstructionScale},
                                        {"train_seconds", seconds},
                                        {"data", training::folder_names(dirs)},
                                        {"sets",
                                         {{"train", sets.train.size()},
                                          {"validation", sets.validation.size()},
                                          {"test", sets.test.size()},
                                          {"unseen", sets.unseen.size()}}}}
                             .dump();
  network.save(out, meta);
  std::cout << "trained reconstructor in " << seconds << " s, best epoch " << result.best_epoch
            << " (validation Chamfer "
            << 1e3 * result.best_val_loss * learning::kReconstructionScale << " mm)\nwrote " << out
            << "\n";
  return 0;
}

int eval_reconstructor_model(const std::vector<std::string>& dirs, const std::string& model,
                             io::OutputDir* out, double adds_threshold) {
  learning::ModelMeta meta;
  const learning::Reconstructor network = learning::Reconstructor::load(model, &meta);
  const config::TrainConfig config = config::parse_train_config(
      meta.training_config, model + " (training config)", "reconstructor");
  const training::ReconstructionData data = training::load_reconstruction_data(
      dirs, case_labels(config.cases), network.points(), network.model_points());
  // On the training data the held-out sets are the training split's; on other data every sample
  // counts.
  std::vector<std::pair<std::string, std::vector<std::int64_t>>> evaluated;
  if (data.data_hash == meta.data_hash) {
    const training::Split sets = split(data, config);
    evaluated.push_back({"test_seen_objects", sets.test});
    if (!sets.unseen.empty()) evaluated.push_back({"unseen_objects", sets.unseen});
  } else {
    std::vector<std::int64_t> all(data.size());
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<std::int64_t>(i);
    evaluated.push_back({"all", all});
  }
  namespace fs = std::filesystem;
  learning::set_threads(1);  // times are single-thread figures
  nlohmann::json sets = nlohmann::json::object();
  std::string markdown =
      "# reconstructor report\n\nmodel " + fs::path(model).filename().string() + " (" +
      std::to_string(network.parameters()) + " parameters, trained by revision " + meta.created_by +
      " on data " + meta.data_hash + "), evaluated on " + training::folder_names(dirs).dump() +
      " (data " + data.data_hash + "), cases " + nlohmann::json(config.cases).dump() + "\n\n" +
      "| set | n | Chamfer to clean before / after | ICP ADD-S < " +
      std::to_string(adds_threshold * 100).substr(0, 4) +
      " cm before / after / on the clean cloud | the hypothesis alone | ms per reconstruction "
      "median / p95 (one thread) |\n" +
      "| --- | --- | --- | --- | --- | --- |\n";
  for (const auto& [name, set] : evaluated) {
    if (set.empty()) continue;
    const nlohmann::json j = evaluate(network, data, set, adds_threshold).json(adds_threshold);
    sets[name] = j;
    char row[320];
    std::snprintf(row, sizeof(row),
                  "| %s | %zu | %.2f / %.2f mm | %.1f / %.1f / %.1f %% | %.1f %% | %.1f / %.1f |\n",
                  name.c_str(), j["n"].get<std::size_t>(), j["chamfer_before_mm"].get<double>(),
                  j["chamfer_after_mm"].get<double>(), 100 * j["icp_success_before"].get<double>(),
                  100 * j["icp_success_after"].get<double>(),
                  100 * j["icp_success_clean"].get<double>(),
                  100 * j["hypothesis_success"].get<double>(), j["ms_median"].get<double>(),
                  j["ms_p95"].get<double>());
    markdown += row;
    std::cout << name << ": " << row;
  }
  if (sets.empty()) throw core::InputError("--data", "no sample to evaluate");
  nlohmann::json metrics = sets[evaluated.front().first];
  metrics["set"] = evaluated.front().first;
  metrics["sets"] = sets;
  metrics["latency_ms"] = metrics["ms_median"];
  metrics["model"] = {
      {"kind", meta.kind}, {"data_hash", meta.data_hash}, {"parameters", network.parameters()}};
  if (out) {
    std::ofstream(out->dir() / "metrics.json") << metrics.dump(2) << "\n";
    std::ofstream(out->dir() / "report.md") << markdown;
    out->commit();
    std::cout << "wrote " << out->target().string() << "/\n";
  }
  return 0;
}

}  // namespace posetriage::experiments::commands
