// posetriage train detector|attributor|reconstructor and posetriage eval ... (the reconstructor in
// reconstructor_command.cpp).

#include <unistd.h>
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>
#include <optional>
#include <random>
#include <set>

#include "core/error.hpp"
#include "core/learning/network.hpp"
#include "core/pipeline/learned_stages.hpp"
#include "experiments/commands/commands.hpp"
#include "experiments/commands/reconstructor_command.hpp"
#include "experiments/config/train_config.hpp"
#include "experiments/io/output_dir.hpp"
#include "experiments/io/progress.hpp"
#include "experiments/revision.hpp"
#include "experiments/training/curriculum.hpp"
#include "experiments/training/learning_data.hpp"
#include "experiments/training/report.hpp"
#include "experiments/training/split.hpp"

namespace posetriage::experiments::commands {

namespace {

namespace learning = core::learning;
constexpr const char* kCaseNames[] = {"none", "noise", "bad_init", "occlusion"};

// Which samples a task uses and their labels.
struct Labelled {
  std::vector<std::int64_t> rows;  // into LearningData
  std::vector<std::int64_t> y;     // per row
  std::vector<std::string> classes;
};

Labelled label(const training::LearningData& d, const config::TrainConfig& c) {
  Labelled l;
  if (c.kind == "detector") {
    l.classes = {"fail", "success"};
    for (std::size_t i = 0; i < d.size(); ++i) {
      if (c.label_source == "grasp") {
        const int g = d.grasp_outcome[i];
        if (g < 0 || g == 1) continue;  // no grasp run, or none fits: no label
        l.rows.push_back(static_cast<std::int64_t>(i));
        l.y.push_back(g == 0 ? 1 : 0);
      } else {
        l.rows.push_back(static_cast<std::int64_t>(i));
        l.y.push_back(d.adds[i] < c.adds_threshold ? 1 : 0);
      }
    }
    if (c.label_source == "grasp" && l.rows.empty()) {
      throw core::InputError(
          "--data",
          "no sample has a grasp label (generate with --grasp-labels, or use labels.source: adds)");
    }
  } else {
    l.classes = c.classes;
    for (std::size_t i = 0; i < d.size(); ++i) {
      const auto at = std::find(c.classes.begin(), c.classes.end(), kCaseNames[d.error_case[i]]);
      if (at == c.classes.end()) continue;
      l.rows.push_back(static_cast<std::int64_t>(i));
      l.y.push_back(at - c.classes.begin());
    }
  }
  if (l.rows.empty())
    throw core::InputError("--data", "no sample carries one of the task's labels");
  return l;
}

training::Split split(const training::LearningData& d, const Labelled& l,
                      const config::TrainConfig& c) {
  return training::split_samples(d.object, d.dataset, d.sample_index, l.rows, c.validation, c.test,
                                 c.unseen_objects, c.split_seed);
}

// The examples at positions `set` (into l.rows): standardised features or clouds.
// A detector takes the features of `features` (positions into the stored
// core::pipeline::kDetectorFeatures).
learning::Examples examples(const training::LearningData& d, const Labelled& l,
                            const std::vector<std::int64_t>& set, const std::string& kind,
                            const std::vector<float>& mean, const std::vector<float>& std_dev,
                            core::pipeline::DetectorInput features) {
  learning::Examples e;
  if (kind == "detector") {
    const std::vector<int>& take = core::pipeline::detector_feature_indices(features);
    e.shape = {static_cast<std::int64_t>(take.size())};
    for (const std::int64_t k : set) {
      const auto r = static_cast<std::size_t>(l.rows[static_cast<std::size_t>(k)]);
      for (std::size_t f = 0; f < take.size(); ++f) {
        e.x.push_back(
            (d.features[r * core::pipeline::kDetectorFeatures + static_cast<std::size_t>(take[f])] -
             mean[f]) /
            std_dev[f]);
      }
      e.y.push_back(l.y[static_cast<std::size_t>(k)]);
    }
  } else {
    e.shape = {d.points, d.channels};
    const std::size_t w = static_cast<std::size_t>(d.points) * static_cast<std::size_t>(d.channels);
    for (const std::int64_t k : set) {
      const auto r = static_cast<std::size_t>(l.rows[static_cast<std::size_t>(k)]);
      e.x.insert(e.x.end(), d.clouds.begin() + static_cast<std::ptrdiff_t>(r * w),
                 d.clouds.begin() + static_cast<std::ptrdiff_t>((r + 1) * w));
      e.y.push_back(l.y[static_cast<std::size_t>(k)]);
    }
  }
  return e;
}

// Predictions of a set: the detector accepts at P(success) >= threshold.
std::vector<std::int64_t> predictions(const learning::Network& net, const learning::Examples& e,
                                      const learning::ModelMeta& meta,
                                      std::vector<float>* p_success = nullptr) {
  if (meta.kind != "detector") return learning::predict(net, e);
  const std::vector<float> p = net.probabilities(e.x.data(), e.size());
  std::vector<std::int64_t> out;
  for (std::int64_t i = 0; i < e.size(); ++i) {
    out.push_back(p[static_cast<std::size_t>(2 * i + 1)] >= meta.threshold ? 1 : 0);
    if (p_success) p_success->push_back(p[static_cast<std::size_t>(2 * i + 1)]);
  }
  return out;
}

// The threshold on P(success) with the least cost on `e` (false accepts and false rejects).
double choose_threshold(const learning::Network& net, const learning::Examples& e,
                        const config::TrainConfig& c) {
  const std::vector<float> p = net.probabilities(e.x.data(), e.size());
  std::vector<float> candidates{0.5f};
  for (std::int64_t i = 0; i < e.size(); ++i)
    candidates.push_back(p[static_cast<std::size_t>(2 * i + 1)]);
  std::sort(candidates.begin(), candidates.end());
  double best = 0.5, best_cost = std::numeric_limits<double>::infinity();
  for (const float t : candidates) {
    double cost = 0.0;
    for (std::int64_t i = 0; i < e.size(); ++i) {
      const bool accept = p[static_cast<std::size_t>(2 * i + 1)] >= t;
      const bool success = e.y[static_cast<std::size_t>(i)] == 1;
      if (accept && !success) cost += c.false_accept_cost;
      if (!accept && success) cost += c.false_reject_cost;
    }
    if (cost < best_cost) best_cost = cost, best = t;
  }
  return best;
}

// Augmentation of a normalised cloud of `channels` floats per point (x, y, z first): a turn about
// the table normal, a scale, jitter, dropout. The other channels (the model residual) stay as they
// are: turning and scaling the scene with the model placed in it leaves every point's distance to
// the model over the model's diameter unchanged; jitter (sigma 0.01 of the cloud's radius, about a
// millimetre on these objects) stands for noise the stored residual already measured, so it moves
// the points only; a dropped point becomes a whole copy of point 0, residual included.
void augment_cloud(float* x, int n, int channels, const float* up, const config::TrainConfig& c,
                   std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double angle = (2.0 * unit(rng) - 1.0) * c.rotate;
  const double scale = 1.0 + (2.0 * unit(rng) - 1.0) * c.scale;
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(angle, Eigen::Vector3d(up[0], up[1], up[2]).normalized())
          .toRotationMatrix();
  std::normal_distribution<double> noise(0.0, c.jitter > 0.0 ? c.jitter : 1.0);
  for (int i = 0; i < n; ++i) {
    float* q = x + channels * i;
    Eigen::Vector3d p(q[0], q[1], q[2]);
    p = scale * (R * p);
    for (int k = 0; k < 3; ++k) {
      if (c.jitter > 0.0) p[k] += std::clamp(noise(rng), -3.0 * c.jitter, 3.0 * c.jitter);
      q[k] = static_cast<float>(p[k]);
    }
  }
  // Dropout: up to c.dropout of the points become copies of point 0 (the cloud keeps its size).
  const double share = unit(rng) * c.dropout;
  for (int i = 1; i < n; ++i) {
    if (unit(rng) < share) std::copy(x, x + channels, x + channels * i);
  }
}

double latency_ms(const learning::Network& net, const learning::Examples& e) {
  // One sample, one thread: the median of 50 calls after 5 warm-up calls.
  learning::set_threads(1);
  std::vector<double> ms;
  for (int i = 0; i < 55; ++i) {
    const auto start = std::chrono::steady_clock::now();
    net.probabilities(e.x.data() + (i % e.size()) * e.width(), 1);
    if (i >= 5)
      ms.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
              .count());
  }
  std::sort(ms.begin(), ms.end());
  return ms[ms.size() / 2];
}

struct TrainOptions {
  std::string kind;
  std::vector<std::string> data;
  std::string config;
  std::string out;
};

std::string percent(double v) {
  char b[32];
  std::snprintf(b, sizeof(b), "%.2f %%", 100.0 * v);
  return b;
}

nlohmann::json metrics_json(const training::ClassificationMetrics& m) {
  nlohmann::json per_class = nlohmann::json::object();
  for (std::size_t c = 0; c < m.classes.size(); ++c) {
    per_class[m.classes[c]] = {
        {"precision", m.precision[c]}, {"recall", m.recall[c]}, {"support", m.support[c]}};
  }
  return {{"accuracy", m.accuracy},
          {"n", m.n},
          {"classes", m.classes},
          {"per_class", per_class},
          {"confusion", m.confusion}};
}

int train_model(const TrainOptions& o) {
  if (o.kind != "detector" && o.kind != "attributor" && o.kind != "reconstructor") {
    throw core::InputError(
        "train", "what to train: detector, attributor or reconstructor, got '" + o.kind + "'");
  }
  io::check_output_file(o.out);  // before the training, not after it
  if (o.kind == "reconstructor") return train_reconstructor_model(o.data, o.config, o.out);
  const config::TrainConfig config = config::load_train_config(o.config, o.kind);
  if (!config.curriculum.empty() && config.curriculum.front().weights.size() != o.data.size()) {
    throw core::InputError(o.config, "training.curriculum: one weight per --data folder (" +
                                         std::to_string(o.data.size()) + ")");
  }
  const training::LearningData data = training::load_learning_data(
      o.data, o.kind == "attributor" ? config.points : 0, config.input);
  const Labelled labelled = label(data, config);
  const training::Split sets = split(data, labelled, config);

  // Standardisation of the detector's features from the training set.
  const std::vector<int>& take = core::pipeline::detector_feature_indices(config.features);
  std::vector<float> mean(take.size(), 0.0f), std_dev(take.size(), 1.0f);
  if (o.kind == "detector") {
    for (std::size_t f = 0; f < take.size(); ++f) {
      double sum = 0.0, sq = 0.0;
      for (const std::int64_t k : sets.train) {
        const double v =
            data.features[static_cast<std::size_t>(labelled.rows[static_cast<std::size_t>(k)]) *
                              core::pipeline::kDetectorFeatures +
                          static_cast<std::size_t>(take[f])];
        sum += v;
        sq += v * v;
      }
      const double n = static_cast<double>(sets.train.size()), m = sum / n;
      mean[f] = static_cast<float>(m);
      std_dev[f] = static_cast<float>(std::max(1e-6, std::sqrt(std::max(0.0, sq / n - m * m))));
    }
  }
  const learning::Examples train_set =
      examples(data, labelled, sets.train, o.kind, mean, std_dev, config.features);
  const learning::Examples validation =
      examples(data, labelled, sets.validation, o.kind, mean, std_dev, config.features);

  learning::TrainSettings s;
  s.epochs = config.epochs;
  s.batch_size = config.batch_size;
  s.learning_rate = config.learning_rate;
  s.weight_decay = config.weight_decay;
  s.seed = config.seed;
  s.threads = config.threads;
  if (o.kind == "attributor") {
    s.augment = [&](float* x, std::int64_t row, std::mt19937_64& rng) {
      const auto r = static_cast<std::size_t>(
          labelled.rows[static_cast<std::size_t>(sets.train[static_cast<std::size_t>(row)])]);
      augment_cloud(x, data.points, data.channels, data.up.data() + 3 * r, config, rng);
    };
  }
  std::vector<std::vector<std::int64_t>> by_dataset(o.data.size());
  for (std::size_t i = 0; i < sets.train.size(); ++i) {
    by_dataset[static_cast<std::size_t>(data.dataset[static_cast<std::size_t>(
                   labelled.rows[static_cast<std::size_t>(sets.train[i])])])]
        .push_back(static_cast<std::int64_t>(i));
  }
  if (!config.curriculum.empty()) {
    s.epoch_rows = [&](int epoch, std::mt19937_64& rng) {
      return training::curriculum_rows(epoch, rng, config.curriculum, config.epoch_size, by_dataset,
                                       sets.train.size());
    };
  }
  // A live batch counter on terminals only; logs get one line per epoch.
  auto batches = std::make_shared<io::EpochBatches>(isatty(STDERR_FILENO) != 0);
  s.on_batch = [batches](int done, int total, double loss) {
    batches->batch(done, total, "loss " + core::format_number(loss));
  };
  s.on_epoch = [batches](const learning::EpochReport& e) {
    batches->clear();
    char line[160];
    std::snprintf(line, sizeof(line),
                  "\repoch %3d/%d  loss %.4f  train %6.2f %%  val %6.2f %%  %.1f s%s\n", e.epoch,
                  e.epochs, e.loss, 100.0 * e.train_accuracy, 100.0 * e.val_accuracy, e.seconds,
                  e.best ? "  best" : "");
    std::cerr << line << std::flush;
  };

  learning::Network network(config.architecture, train_set.shape,
                            static_cast<int>(labelled.classes.size()), config.seed);
  std::cerr << "train " << o.kind << " (" << config.architecture.name << ", "
            << network.parameters() << " parameters): " << train_set.size() << " training, "
            << validation.size() << " validation, " << sets.test.size()
            << " test samples of seen objects, " << sets.unseen.size() << " of unseen objects\n";
  const auto start = std::chrono::steady_clock::now();
  const learning::TrainResult result = learning::train(network, train_set, validation, s);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  learning::ModelMeta meta;
  meta.kind = o.kind;
  meta.architecture = config.architecture;
  meta.classes = labelled.classes;
  meta.input_shape = train_set.shape;
  if (o.kind == "detector") {
    meta.feature_mean = mean;
    meta.feature_std = std_dev;
    meta.input = std::string(core::pipeline::to_string(config.features));
    meta.normalisation = "features " + [&] {
      std::string names;
      for (const int f : take)
        names += std::string(names.empty() ? "" : ", ") +
                 core::pipeline::kDetectorFeatureNames[static_cast<std::size_t>(f)];
      return names;
    }() + "; standardised with feature_mean and feature_std of the training set";
    meta.label_source = config.label_source;
    meta.threshold = choose_threshold(network, validation, config);
  } else {
    meta.input = std::string(core::pipeline::to_string(config.input));
    meta.normalisation = core::pipeline::kCloudNormalisation;
    if (config.input == core::pipeline::AttributorInput::cloud_residual)
      meta.normalisation += std::string("; ") + core::pipeline::kResidualNormalisation;
  }
  meta.training_config = config.yaml;
  meta.data_hash = data.data_hash;
  meta.created_by = kGitRevision;
  nlohmann::json history = nlohmann::json::array();
  for (const auto& e : result.epochs) {
    history.push_back({{"epoch", e.epoch},
                       {"loss", e.loss},
                       {"train_accuracy", e.train_accuracy},
                       {"val_accuracy", e.val_accuracy},
                       {"seconds", e.seconds}});
  }
  meta.training_report = nlohmann::json{{"history", history},
                                        {"best_epoch", result.best_epoch},
                                        {"best_val_accuracy", result.best_val_accuracy},
                                        {"train_seconds", seconds},
                                        {"data", training::folder_names(o.data)},
                                        {"sets",
                                         {{"train", sets.train.size()},
                                          {"validation", sets.validation.size()},
                                          {"test", sets.test.size()},
                                          {"unseen", sets.unseen.size()}}}}
                             .dump();
  network.save(o.out, meta);

  // Held-out figures at once (eval gives the whole report).
  std::cout << "trained " << o.kind << " " << config.architecture.name << " in " << seconds
            << " s, best epoch " << result.best_epoch << " (validation "
            << percent(result.best_val_accuracy) << ")";
  if (o.kind == "detector") std::cout << ", threshold P(success) >= " << meta.threshold;
  for (const auto& [name, set] :
       {std::pair<const char*, const std::vector<std::int64_t>*>{"test (seen objects)", &sets.test},
        {"unseen objects", &sets.unseen}}) {
    if (set->empty()) continue;
    const learning::Examples e =
        examples(data, labelled, *set, o.kind, mean, std_dev, config.features);
    std::cout << "; " << name << " "
              << percent(training::classification_metrics(e.y, predictions(network, e, meta),
                                                          labelled.classes)
                             .accuracy);
  }
  std::cout << "\nwrote " << o.out << "\n";
  return 0;
}

struct EvalOptions {
  std::string kind;
  std::vector<std::string> data;
  std::string model;
  std::string out;
  bool force = false;
};

int eval_model(const EvalOptions& o) {
  if (o.kind != "detector" && o.kind != "attributor" && o.kind != "reconstructor") {
    throw core::InputError(
        "eval", "what to evaluate: detector, attributor or reconstructor, got '" + o.kind + "'");
  }
  // The report folder is checked before any work; it appears only when the report is whole.
  std::optional<io::OutputDir> out;
  if (!o.out.empty()) out.emplace(o.out, o.force);
  if (o.kind == "reconstructor")
    return eval_reconstructor_model(o.data, o.model, out ? &*out : nullptr, 0.01);
  // One thread throughout: LibTorch's default (every core) spins its workers against whatever else
  // runs on a shared machine, and the latency figures are single-thread ones anyway.
  learning::set_threads(1);
  learning::ModelMeta meta;
  const learning::Network network = learning::Network::load(o.model, o.kind, &meta);
  // A detector built for other features would be fed (and normalised) out of bounds.
  const core::pipeline::DetectorInput features =
      o.kind == "detector" ? core::pipeline::detector_input_of(meta, o.model)
                           : core::pipeline::DetectorInput::metrics;
  // The input kind as reports name it (a detector's features, an attributor's cloud input).
  const std::string input_kind =
      o.kind == "detector" ? std::string(core::pipeline::to_string(features)) : meta.input;
  const config::TrainConfig config =
      config::parse_train_config(meta.training_config, o.model + " (training config)", o.kind);
  // An attributor is fed the input kind its file records (unknown kinds are refused here).
  const core::pipeline::AttributorInput input =
      o.kind == "attributor" ? core::pipeline::attributor_input_of(meta, o.model)
                             : core::pipeline::AttributorInput::cloud;
  const int points = o.kind == "attributor" ? static_cast<int>(meta.input_shape.at(0)) : 0;
  const training::LearningData data = training::load_learning_data(o.data, points, input);
  const Labelled labelled = label(data, config);
  if (labelled.classes != meta.classes)
    throw core::InputError(o.model, "its classes do not match its training config");
  // On the training data the held-out sets are the training split's; on other data every sample
  // counts.
  std::vector<std::pair<std::string, std::vector<std::int64_t>>> evaluated;
  if (data.data_hash == meta.data_hash) {
    const training::Split sets = split(data, labelled, config);
    evaluated.push_back({"test_seen_objects", sets.test});
    if (!sets.unseen.empty()) evaluated.push_back({"unseen_objects", sets.unseen});
  } else {
    std::vector<std::int64_t> all(labelled.rows.size());
    std::iota(all.begin(), all.end(), 0);
    evaluated.push_back({"all", all});
  }
  const bool to_disk = !o.out.empty();
  namespace fs = std::filesystem;
  const fs::path partial = to_disk ? out->dir() : fs::path();
  nlohmann::json sets = nlohmann::json::object();
  std::string markdown =
      "# " + o.kind + " report\n\nmodel " + fs::path(o.model).filename().string() + " (" +
      meta.architecture.name + ", input " + input_kind + ", trained by revision " +
      meta.created_by + " on data " + meta.data_hash + "), evaluated on " +
      training::folder_names(o.data).dump() + " (data " + data.data_hash + ")\n\n";
  double latency = 0.0;
  for (const auto& [name, set] : evaluated) {
    const learning::Examples e =
        examples(data, labelled, set, o.kind, meta.feature_mean, meta.feature_std, features);
    if (e.size() == 0) continue;
    if (e.shape != network.input_shape()) {
      throw core::InputError(o.model, "takes inputs of shape " +
                                          nlohmann::json(network.input_shape()).dump() +
                                          ", the data gives " + nlohmann::json(e.shape).dump());
    }
    const std::vector<std::int64_t> predicted = predictions(network, e, meta);
    const training::ClassificationMetrics m =
        training::classification_metrics(e.y, predicted, meta.classes);
    sets[name] = metrics_json(m);
    // Accuracy per target object (each object's own samples of the set), in name order.
    std::map<std::string, std::pair<int, int>> by_object;  // name -> (correct, n)
    for (std::size_t k = 0; k < set.size(); ++k) {
      const auto r = static_cast<std::size_t>(labelled.rows[static_cast<std::size_t>(set[k])]);
      auto& [correct, n] = by_object[data.object[r]];
      correct += predicted[k] == e.y[k];
      ++n;
    }
    nlohmann::json per_object = nlohmann::json::object();
    std::string object_table = "| object | samples | accuracy |\n| --- | --- | --- |\n";
    for (const auto& [object, counts] : by_object) {
      const double accuracy = static_cast<double>(counts.first) / counts.second;
      per_object[object] = {{"n", counts.second}, {"accuracy", accuracy}};
      object_table += "| " + object + " | " + std::to_string(counts.second) + " | " +
                      percent(accuracy) + " |\n";
    }
    sets[name]["per_object"] = per_object;
    markdown += "## " + name + "\n\n" + training::metrics_markdown(m) + "\nper object:\n\n" +
                object_table + "\n";
    std::cout << name << ": " << percent(m.accuracy) << " of " << m.n << "\n"
              << training::metrics_markdown(m);
    if (to_disk)
      training::write_confusion_png((partial / ("confusion_" + name + ".png")).string(), m);
    if (latency == 0.0) latency = latency_ms(network, e);
  }
  if (sets.empty()) throw core::InputError("--data", "no labelled sample to evaluate");
  const std::string primary = evaluated.front().first;
  nlohmann::json metrics = sets[primary];
  metrics["set"] = primary;
  metrics["sets"] = sets;
  metrics["latency_ms"] = latency;
  metrics["threshold"] = meta.threshold;
  metrics["model"] = {{"kind", meta.kind},
                      {"architecture", meta.architecture.name},
                      {"data_hash", meta.data_hash},
                      {"parameters", network.parameters()}};
  metrics["model"]["input"] = input_kind;
  markdown +=
      "latency per inference (one sample, one thread): " + std::to_string(latency) + " ms\n";
  std::cout << "latency " << latency << " ms per inference (one sample, one thread)\n";
  if (to_disk) {
    std::vector<learning::EpochReport> history;
    const nlohmann::json report = nlohmann::json::parse(meta.training_report, nullptr, false);
    if (report.is_object() && report.contains("history") && !report["history"].empty()) {
      for (const auto& h : report["history"]) {
        learning::EpochReport e;
        e.epoch = h.value("epoch", 0);
        e.loss = h.value("loss", 0.0);
        e.train_accuracy = h.value("train_accuracy", 0.0);
        e.val_accuracy = h.value("val_accuracy", 0.0);
        history.push_back(e);
      }
      training::write_curves_png((partial / "curves.png").string(), history);
      markdown +=
          "\ntraining curves: curves.png (loss left; accuracy right, training blue, validation "
          "orange)\n";
    }
    std::ofstream(partial / "metrics.json") << metrics.dump(2) << "\n";
    std::ofstream(partial / "report.md") << markdown;
    out->commit();
    std::cout << "wrote " << out->target().string() << "/\n";
  }
  return 0;
}

}  // namespace

void add_train_command(CLI::App& app, std::function<int()>& run) {
  auto o = std::make_shared<TrainOptions>();
  app.add_option("what", o->kind, "detector, attributor or reconstructor")->required();
  app.add_option("--data", o->data,
                 "dataset folders (posetriage generate); several for a curriculum")
      ->required();
  app.add_option("--config", o->config,
                 "configs/train_detector.yaml, train_attributor.yaml or train_reconstructor.yaml")
      ->required();
  app.add_option("--out", o->out, "the model file to write")->required();
  app.callback([&run, o] { run = [o] { return train_model(*o); }; });
}

void add_eval_command(CLI::App& app, std::function<int()>& run) {
  auto o = std::make_shared<EvalOptions>();
  app.add_option("what", o->kind, "detector, attributor or reconstructor")->required();
  app.add_option("--data", o->data, "dataset folders to evaluate on")->required();
  app.add_option("--model", o->model, "a model file written by posetriage train")->required();
  app.add_option("--out", o->out,
                 "report folder: metrics.json, report.md, confusion and curve PNGs");
  app.add_flag("--force", o->force, "replace an existing, non-empty report folder");
  app.callback([&run, o] { run = [o] { return eval_model(*o); }; });
}

}  // namespace posetriage::experiments::commands
