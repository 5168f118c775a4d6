// posetriage train / eval end to end on a tiny generated dataset: both models train, their loss
// falls, eval writes its report, and bad data, configs and model files give one clear message.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "core/learning/network.hpp"
#include "core/pipeline/learned_stages.hpp"
#include "experiments/dataset/h5_file.hpp"
#include "experiments/dataset/sample_table.hpp"
#include "experiments/training/learning_data.hpp"
#include "tests/support/test_support.hpp"

namespace posetriage::experiments {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

int run(const std::string& args, const TempDir& dir, std::string* out = nullptr,
        std::string* err = nullptr) {
  const std::string command = std::string(POSETRIAGE_BINARY) + " " + args + " > " +
                              dir.file("stdout") + " 2> " + dir.file("stderr");
  const int status = std::system(command.c_str());
  if (out) *out = read(dir.file("stdout"));
  if (err) *err = read(dir.file("stderr"));
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// One small grasp-labelled dataset for every test of this file.
class LearningCommand : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    std::ofstream(dir_->file("data.yaml"))
        << "dataset:\n  num_samples: 72\n  chunk_size: 12\n  points: 128\n"
           "  grasp_labels: true\n  objects: [cracker_box, sugar_box, gelatin_box]\n";
    std::string err;
    ASSERT_EQ(run("generate --config " + dir_->file("data.yaml") + " --out " + dir_->file("data") +
                      " --workers 2",
                  *dir_, nullptr, &err),
              0)
        << err;
  }
  static void TearDownTestSuite() { delete dir_; }
  static TempDir* dir_;

 public:
  static std::string data() { return dir_->file("data"); }
};
TempDir* LearningCommand::dir_ = nullptr;

// `train KIND` on the shared data with a config of `yaml` (written to DIR/NAME.yaml), its model
// to DIR/m.pt: the exit status, the error output in `err`.
int train_with_config(const std::string& kind, const std::string& name, const std::string& yaml,
                      const TempDir& dir, std::string* err) {
  std::ofstream(dir.file(name + ".yaml")) << yaml;
  return run("train " + kind + " --data " + LearningCommand::data() + " --config " +
                 dir.file(name + ".yaml") + " --out " + dir.file("m.pt"),
             dir, nullptr, err);
}

std::vector<double> epoch_losses(const std::string& log) {
  std::vector<double> losses;
  const std::regex line(R"(epoch +\d+/\d+ +loss ([0-9.]+))");
  for (auto it = std::sregex_iterator(log.begin(), log.end(), line); it != std::sregex_iterator();
       ++it) {
    losses.push_back(std::stod((*it)[1]));
  }
  return losses;
}

TEST_F(LearningCommand, TheDetectorTrainsAndEvalWritesItsReport) {
  TempDir dir;
  std::ofstream(dir.file("det.yaml"))
      << "model:\n  hidden: [16, 16]\nsplit:\n  unseen_objects: [gelatin_box]\n"
         "training:\n  epochs: 40\n  batch_size: 16\n  learning_rate: 0.01\n";
  std::string out, err;
  ASSERT_EQ(run("train detector --data " + data() + " --config " + dir.file("det.yaml") +
                    " --out " + dir.file("det.pt"),
                dir, &out, &err),
            0)
      << err;
  const std::vector<double> losses = epoch_losses(err);
  ASSERT_EQ(losses.size(), 40u) << err;
  EXPECT_LT(losses.back(), losses.front());
  EXPECT_NE(out.find("threshold P(success) >= "), std::string::npos) << out;
  ASSERT_EQ(run("eval detector --data " + data() + " --model " + dir.file("det.pt") + " --out " +
                    dir.file("report"),
                dir, &out, &err),
            0)
      << err;
  const nlohmann::json m = nlohmann::json::parse(read(dir.file("report/metrics.json")));
  EXPECT_EQ(m["set"], "test_seen_objects");
  EXPECT_GE(m["accuracy"].get<double>(), 0.0);
  EXPECT_LE(m["accuracy"].get<double>(), 1.0);
  EXPECT_GT(m["latency_ms"].get<double>(), 0.0);
  std::size_t total = 0;
  for (const auto& row : m["confusion"]) {
    ASSERT_EQ(row.size(), 2u);
    for (const auto& c : row) total += c.get<std::size_t>();
  }
  EXPECT_EQ(total, m["n"].get<std::size_t>());
  EXPECT_TRUE(m["per_class"].contains("success"));
  EXPECT_EQ(m["model"]["input"], "metrics");  // the paper's features by default
  EXPECT_TRUE(m["sets"].contains("unseen_objects"));
  // Per object: the held-out object alone in its set, and the counts add up to the set's.
  const nlohmann::json& unseen = m["sets"]["unseen_objects"]["per_object"];
  ASSERT_EQ(unseen.size(), 1u) << unseen.dump();
  EXPECT_EQ(unseen["gelatin_box"]["n"], m["sets"]["unseen_objects"]["n"]);
  EXPECT_NEAR(unseen["gelatin_box"]["accuracy"].get<double>(),
              m["sets"]["unseen_objects"]["accuracy"].get<double>(), 1e-12);
  std::size_t per_object = 0;
  for (const auto& [object, o] : m["per_object"].items()) {
    EXPECT_NE(object, "gelatin_box");
    per_object += o["n"].get<std::size_t>();
  }
  EXPECT_EQ(per_object, m["n"].get<std::size_t>());
  for (const char* f : {"report.md", "curves.png", "confusion_test_seen_objects.png",
                        "confusion_unseen_objects.png"}) {
    EXPECT_TRUE(fs::is_regular_file(dir.file("report/") + f)) << f;
  }
  EXPECT_FALSE(fs::exists(dir.file("report.partial")));
  // A model of the other kind is refused.
  EXPECT_EQ(
      run("eval attributor --data " + data() + " --model " + dir.file("det.pt"), dir, &out, &err),
      2);
  EXPECT_NE(err.find("holds a detector model, not the attributor asked for"), std::string::npos)
      << err;
}

TEST_F(LearningCommand, TheAttributorTrainsOnCloudsAndBeatsChanceOnItsTrainingData) {
  TempDir dir;
  std::ofstream(dir.file("att.yaml"))
      << "model:\n  architecture: pointnet\n  dropout: 0.0\nlabels:\n  points: 64\n"
         "training:\n  epochs: 6\n  batch_size: 8\n  learning_rate: 0.002\n";
  std::string out, err;
  ASSERT_EQ(run("train attributor --data " + data() + " --config " + dir.file("att.yaml") +
                    " --out " + dir.file("att.pt"),
                dir, &out, &err),
            0)
      << err;
  const std::vector<double> losses = epoch_losses(err);
  ASSERT_EQ(losses.size(), 6u) << err;
  EXPECT_LT(losses.back(), losses.front());
  const std::smatch best = [&] {
    std::smatch m;
    std::regex_search(out, m, std::regex(R"(validation ([0-9.]+) %)"));
    return m;
  }();
  ASSERT_FALSE(best.empty()) << out;
  EXPECT_GT(std::stod(best[1]), 100.0 / 3 + 10.0) << out;  // three classes
  ASSERT_EQ(run("eval attributor --data " + data() + " --model " + dir.file("att.pt") + " --out " +
                    dir.file("r"),
                dir, &out, &err),
            0)
      << err;
  const nlohmann::json m = nlohmann::json::parse(read(dir.file("r/metrics.json")));
  EXPECT_EQ(m["confusion"].size(), 3u);
  EXPECT_EQ(m["classes"], nlohmann::json({"noise", "bad_init", "occlusion"}));
}

// The residual input (labels.input: cloud_residual) from the stored ICP poses and model clouds:
// the model file records it, training beats chance and eval feeds the model what it takes. On
// this tiny set (8 validation samples) 6 epochs were too few once the scenes settled with the
// no-slip pass (validation 12.5 %, best at epoch 1); 8 epochs gave 62.5 %, 10-15 gave 100 %.
TEST_F(LearningCommand, TheAttributorTrainsOnCloudsWithResidualsAndEvalFeedsThem) {
  TempDir dir;
  std::ofstream(dir.file("att.yaml"))
      << "model:\n  architecture: pointnet\n  dropout: 0.0\nlabels:\n  points: 64\n"
         "  input: cloud_residual\ntraining:\n  epochs: 12\n  batch_size: 8\n"
         "  learning_rate: 0.002\n";
  std::string out, err;
  ASSERT_EQ(run("train attributor --data " + data() + " --config " + dir.file("att.yaml") +
                    " --out " + dir.file("att.pt"),
                dir, &out, &err),
            0)
      << err;
  std::smatch best;
  ASSERT_TRUE(std::regex_search(out, best, std::regex(R"(validation ([0-9.]+) %)"))) << out;
  EXPECT_GT(std::stod(best[1]), 100.0 / 3 + 10.0) << out;  // three classes
  core::learning::ModelMeta meta;
  core::learning::Network::load(dir.file("att.pt"), "attributor", &meta);
  EXPECT_EQ(meta.input, "cloud_residual");
  EXPECT_EQ(meta.input_shape, (std::vector<std::int64_t>{64, 4}));
  EXPECT_NE(meta.normalisation.find("diameter"), std::string::npos) << meta.normalisation;
  EXPECT_NE(meta.training_config.find("input: cloud_residual"), std::string::npos);
  ASSERT_EQ(run("eval attributor --data " + data() + " --model " + dir.file("att.pt") + " --out " +
                    dir.file("r"),
                dir, &out, &err),
            0)
      << err;
  const nlohmann::json m = nlohmann::json::parse(read(dir.file("r/metrics.json")));
  EXPECT_EQ(m["confusion"].size(), 3u);
  EXPECT_GT(m["n"].get<int>(), 0);
  // A misspelt kind names the key.
  std::ofstream(dir.file("bad.yaml")) << "labels:\n  input: voxels\n";
  EXPECT_EQ(run("train attributor --data " + data() + " --config " + dir.file("bad.yaml") +
                    " --out " + dir.file("bad.pt"),
                dir, nullptr, &err),
            2);
  EXPECT_NE(err.find("labels.input"), std::string::npos) << err;
  EXPECT_NE(err.find("must be cloud or cloud_residual, got 'voxels'"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir.file("bad.pt")));
}

// A tiny training over procedural objects (seeds 0-11) with the residual input beats chance on
// procedural objects it never saw (seeds 500-511): the shape distribution's point.
TEST_F(LearningCommand, ATinyTrainingOnProceduralObjectsBeatsChanceOnUnseenOnes) {
  TempDir dir;
  const auto data_config = [&](const std::string& name, int seed, int samples) {
    std::ofstream(dir.file(name + ".yaml"))
        << "objects:\n  procedural:\n    count: 12\n    seed: " << seed
        << "\n    cache_dir: " << dir.file("objects") << "\ndataset:\n  num_samples: " << samples
        << "\n  chunk_size: 24\n  points: 128\n  objects: [procedural]\n"
           "  case_weights: {none: 0, noise: 1, bad_init: 1, occlusion: 1}\n";
    std::string err;
    EXPECT_EQ(run("generate --config " + dir.file(name + ".yaml") + " --out " + dir.file(name) +
                      " --seed 5 --workers 2",
                  dir, nullptr, &err),
              0)
        << err;
  };
  data_config("train", 0, 120);
  data_config("unseen", 500, 48);
  std::ofstream(dir.file("att.yaml"))
      << "model:\n  architecture: pointnet\n  dropout: 0.0\nlabels:\n  points: 64\n"
         "  input: cloud_residual\ntraining:\n  epochs: 8\n  batch_size: 8\n"
         "  learning_rate: 0.002\n";
  std::string out, err;
  ASSERT_EQ(run("train attributor --data " + dir.file("train") + " --config " +
                    dir.file("att.yaml") + " --out " + dir.file("att.pt"),
                dir, &out, &err),
            0)
      << err;
  ASSERT_EQ(run("eval attributor --data " + dir.file("unseen") + " --model " + dir.file("att.pt") +
                    " --out " + dir.file("r"),
                dir, &out, &err),
            0)
      << err;
  const nlohmann::json m = nlohmann::json::parse(read(dir.file("r/metrics.json")));
  EXPECT_EQ(m["set"], "all");
  EXPECT_GE(m["n"].get<int>(), 20);
  EXPECT_GT(m["accuracy"].get<double>(), 1.0 / 3 + 0.15) << m.dump();  // three classes
  for (const auto& [object, o] : m["per_object"].items())
    EXPECT_EQ(object.rfind("procedural/5", 0), 0u) << object;  // only the unseen seeds
}

// The residual channel from the stored ICP poses and model clouds is in the right frames: estimates
// within ADD-S 5 mm read a few per cent of the diameter, those 3 cm or more off read more.
TEST_F(LearningCommand, StoredResidualsAreSmallForGoodEstimatesAndLargerForBadOnes) {
  const training::LearningData d =
      training::load_learning_data({data()}, 64, core::pipeline::AttributorInput::cloud_residual);
  ASSERT_EQ(d.channels, 4);
  ASSERT_EQ(d.clouds.size(), d.size() * 64 * 4);
  double good = 0.0, bad = 0.0;
  int goods = 0, bads = 0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    double mean = 0.0;
    for (int p = 0; p < 64; ++p) {
      const float r = d.clouds[(i * 64 + static_cast<std::size_t>(p)) * 4 + 3];
      ASSERT_GE(r, 0.0f);
      ASSERT_LE(r, static_cast<float>(core::pipeline::kResidualClip));
      mean += r / 64.0;
    }
    if (d.adds[i] < 0.005) good += mean, ++goods;
    if (d.adds[i] > 0.03) bad += mean, ++bads;
  }
  ASSERT_GT(goods, 0);
  ASSERT_GT(bads, 0);
  EXPECT_LT(good / goods, 0.03);
  EXPECT_GT(bad / bads, 1.5 * good / goods);
}

TEST_F(LearningCommand, EachDetectorFeatureKindTrainsAndEvalFeedsItsFeatures) {
  TempDir dir;
  for (const std::string kind : {"scale_free", "metrics_scale"}) {
    std::ofstream(dir.file(kind + ".yaml"))
        << "model:\n  hidden: [16, 16]\nlabels:\n  features: " << kind
        << "\ntraining:\n  epochs: 30\n  batch_size: 16\n  learning_rate: 0.01\n";
    std::string out, err;
    ASSERT_EQ(run("train detector --data " + data() + " --config " + dir.file(kind + ".yaml") +
                      " --out " + dir.file(kind + ".pt"),
                  dir, &out, &err),
              0)
        << err;
    const core::pipeline::LearnedDetector detector(dir.file(kind + ".pt"));
    EXPECT_EQ(core::pipeline::to_string(detector.input()), kind);
    EXPECT_EQ(detector.meta().input_shape.at(0), kind == "scale_free" ? 14 : 21);
    EXPECT_NE(detector.meta().normalisation.find(kind == "scale_free" ? "dt_x_rel" : "diameter"),
              std::string::npos)
        << detector.meta().normalisation;
    ASSERT_EQ(run("eval detector --data " + data() + " --model " + dir.file(kind + ".pt") +
                      " --out " + dir.file(kind),
                  dir, &out, &err),
              0)
        << err;
    const nlohmann::json m = nlohmann::json::parse(read(dir.file(kind + "/metrics.json")));
    EXPECT_EQ(m["model"]["input"], kind);
    EXPECT_GT(m["n"].get<int>(), 0);
  }
  // A kind this build does not know, and a detector setting given to the attributor.
  std::string err;
  EXPECT_EQ(train_with_config("detector", "voxels", "labels:\n  features: voxels\n", dir, &err), 2);
  EXPECT_NE(err.find("labels.features"), std::string::npos) << err;
  EXPECT_EQ(train_with_config("attributor", "attr", "labels:\n  features: scale_free\n", dir, &err),
            2);
  EXPECT_NE(err.find("is a detector setting"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir.file("m.pt")));
}

TEST_F(LearningCommand, BadDataConfigsAndModelsGiveOneMessage) {
  TempDir dir;
  std::ofstream(dir.file("det.yaml")) << "training:\n  epochs: 2\n";
  std::string err;
  const std::string det = " --config " + dir.file("det.yaml") + " --out " + dir.file("m.pt");
  EXPECT_EQ(run("train detector --data " + dir.file("nowhere") + det, dir, nullptr, &err), 2);
  EXPECT_NE(err.find("is not a dataset folder"), std::string::npos) << err;
  EXPECT_EQ(train_with_config("detector", "bad", "training:\n  epoch: 2\n", dir, &err), 2);
  EXPECT_NE(err.find("training.epoch"), std::string::npos) << err;
  EXPECT_EQ(
      train_with_config("detector", "unseen", "split:\n  unseen_objects: [teapot]\n", dir, &err),
      2);
  EXPECT_NE(err.find("'teapot' has no sample"), std::string::npos) << err;
  EXPECT_EQ(run("train teapot --data " + data() + det, dir, nullptr, &err), 2);
  EXPECT_EQ(train_with_config("attributor", "big", "labels:\n  points: 512\n", dir, &err), 2);
  EXPECT_NE(err.find("holds clouds of 128 points, 512 asked for"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir.file("m.pt")));

  // A shard with a NaN metric, and one with a misshapen dataset.
  const fs::path copy = dir.file("nan");
  fs::copy(data(), copy, fs::copy_options::recursive);
  const fs::path shard = *fs::directory_iterator(copy / "samples");
  dataset::SampleTable t = dataset::SampleTable::read(dataset::H5File::open(shard.string()));
  const dataset::H5File original = dataset::H5File::open(shard.string());
  std::vector<std::pair<std::string, std::vector<float>>> models;
  for (const std::string& m : original.members("/models"))
    models.push_back({m, original.read<float>("/models/" + m)});
  std::vector<std::pair<std::string, std::int64_t>> ids;
  for (const std::string& m : original.members("/models")) {
    ids.push_back({original.string_attribute("/models/" + m, "name"),
                   original.int_attribute("/models/" + m, "obj_id")});
  }
  const auto rewrite = [&](const dataset::SampleTable& table) {
    fs::remove(shard);
    dataset::H5File file = dataset::H5File::create(shard.string());
    table.write(file);
    for (std::size_t k = 0; k < models.size(); ++k) {
      const std::string path = "/models/" + models[k].first;
      file.write(path, models[k].second, {models[k].second.size() / 3, 3});
      file.set_attribute(path, "name", ids[k].first);
      file.set_attribute(path, "obj_id", ids[k].second);
    }
    file.close();
  };
  dataset::SampleTable nan = t;
  nan.fitness_1[2] = std::nan("");
  rewrite(nan);
  EXPECT_EQ(run("train detector --data " + copy.string() + det, dir, nullptr, &err), 2);
  EXPECT_NE(err.find("fitness_1 is not finite"), std::string::npos) << err;
  {  // a shard holding only some of its datasets
    fs::remove(shard);
    dataset::H5File file = dataset::H5File::create(shard.string());
    file.write("/samples/sample_index", t.sample_index, {t.size()});
    file.set_attribute("/samples", "points", static_cast<std::int64_t>(t.points));
    file.close();
  }
  EXPECT_EQ(run("train detector --data " + copy.string() + det, dir, nullptr, &err), 2);
  EXPECT_NE(err.find(shard.string()), std::string::npos) << err;
  EXPECT_NE(err.find("/samples/"), std::string::npos) << err;
  // Not a model file.
  std::ofstream(dir.file("x.pt")) << "weights";
  EXPECT_EQ(
      run("eval detector --data " + data() + " --model " + dir.file("x.pt"), dir, nullptr, &err),
      2);
  EXPECT_NE(err.find("is not a posetriage model file"), std::string::npos) << err;
}

// A reconstructor small enough to train in seconds on the 128-point clouds.
constexpr const char* kTinyReconstructor =
    "model:\n  groups: 16\n  group_size: 8\n  width: 32\n  depth: 1\n  decoder_depth: 1\n  heads: "
    "2\n  knn: 6\n"
    "  proxies: 8\nlabels:\n  cases: [noise, none]\n  points: 64\n  model_points: 32\n"
    "split:\n  validation: 0.3\n  test: 0.2\ntraining:\n  epochs: 2\n  batch_size: 4\n";

TEST_F(LearningCommand, TheReconstructorTrainsAndEvalReportsChamferAndIcpBeforeAndAfter) {
  TempDir dir;
  std::ofstream(dir.file("rec.yaml")) << kTinyReconstructor;
  std::string out, err;
  ASSERT_EQ(run("train reconstructor --data " + data() + " --config " + dir.file("rec.yaml") +
                    " --out " + dir.file("rec.pt"),
                dir, &out, &err),
            0)
      << err;
  EXPECT_NE(err.find("epoch   0/2  val"), std::string::npos)
      << err;  // the untrained network's anchor
  EXPECT_NE(err.find("epoch   2/2"), std::string::npos) << err;
  ASSERT_EQ(run("eval reconstructor --data " + data() + " --model " + dir.file("rec.pt") +
                    " --out " + dir.file("r"),
                dir, &out, &err),
            0)
      << err;
  const nlohmann::json m = nlohmann::json::parse(read(dir.file("r/metrics.json")));
  EXPECT_EQ(m["set"], "test_seen_objects");
  EXPECT_GT(m["n"].get<int>(), 0);
  EXPECT_GT(m["chamfer_before_mm"].get<double>(), 0.0);
  EXPECT_GT(m["chamfer_after_mm"].get<double>(), 0.0);
  for (const char* key : {"icp_success_before", "icp_success_after", "icp_success_clean"}) {
    EXPECT_GE(m[key].get<double>(), 0.0);
    EXPECT_LE(m[key].get<double>(), 1.0);
  }
  EXPECT_GT(m["latency_ms"].get<double>(), 0.0);
  EXPECT_TRUE(fs::exists(dir.file("r/report.md")));
  // A reconstructor is not an attributor, and the other way round.
  EXPECT_EQ(run("eval attributor --data " + data() + " --model " + dir.file("rec.pt"), dir, nullptr,
                &err),
            2);
  EXPECT_NE(err.find("holds a reconstructor model, not the attributor"), std::string::npos) << err;
}

TEST_F(LearningCommand, MitigateRunsEachCasesMitigationOnItsSamples) {
  TempDir dir;
  std::ofstream(dir.file("rec.yaml")) << kTinyReconstructor;
  std::string out, err;
  ASSERT_EQ(run("train reconstructor --data " + data() + " --config " + dir.file("rec.yaml") +
                    " --out " + dir.file("rec.pt"),
                dir, &out, &err),
            0)
      << err;
  // A small search budget; the reconstruction model just trained.
  std::ofstream(dir.file("mit.yaml"))
      << "budget:\n  max_evaluations: 12\nnoise:\n  method: reconstruction\nreconstruction:\n"
      << "  model: " << dir.file("rec.pt")
      << "\nbo_icp:\n  rotation_samples: 6\n  rotation_iterations: 4\n";
  ASSERT_EQ(run("mitigate --config " + dir.file("mit.yaml") + " --data " + data() +
                    " --case bad_init --limit 4 --out " + dir.file("b"),
                dir, &out, &err),
            0)
      << err;
  nlohmann::json m = nlohmann::json::parse(read(dir.file("b/metrics.json")));
  EXPECT_EQ(m["mitigation"], "bo_icp");
  EXPECT_EQ(m["n"], 4);
  EXPECT_LE(m["evaluations_mean"].get<double>(), 12.0);
  EXPECT_GE(m["success_after"].get<double>(), m["success_before"].get<double>());
  std::ifstream csv(dir.file("b/samples.csv"));
  std::string line;
  int lines = 0;
  while (std::getline(csv, line)) ++lines;
  EXPECT_EQ(lines, 5);  // header + one row per sample
  ASSERT_EQ(run("mitigate --config " + dir.file("mit.yaml") + " --data " + data() +
                    " --case noise --out " + dir.file("n"),
                dir, &out, &err),
            0)
      << err;
  m = nlohmann::json::parse(read(dir.file("n/metrics.json")));
  EXPECT_EQ(m["mitigation"], "reconstruction");
  EXPECT_DOUBLE_EQ(m["evaluations_mean"].get<double>(), 1.0);
  // The shipped default for noise, robust_icp: recorded samples carry no camera, so only its ICP
  // starts run (the estimate and the hypothesis), and no model file is needed.
  std::ofstream(dir.file("robust.yaml")) << "noise:\n  method: robust_icp\n";
  ASSERT_EQ(run("mitigate --config " + dir.file("robust.yaml") + " --data " + data() +
                    " --case noise --limit 4 --out " + dir.file("r"),
                dir, &out, &err),
            0)
      << err;
  m = nlohmann::json::parse(read(dir.file("r/metrics.json")));
  EXPECT_EQ(m["mitigation"], "robust_icp");
  EXPECT_EQ(m["n"], 4);
  EXPECT_GE(m["evaluations_mean"].get<double>(), 1.0);
  EXPECT_LE(m["evaluations_mean"].get<double>(), 2.0);

  // Bad input: one message, exit 2, no report folder.
  EXPECT_EQ(run("mitigate --config " + dir.file("mit.yaml") + " --data " + data() +
                    " --case occlusion --out " + dir.file("x"),
                dir, nullptr, &err),
            2);
  EXPECT_NE(err.find("live scenes (--scenes)"), std::string::npos) << err;
  EXPECT_EQ(run("mitigate --config " + dir.file("mit.yaml") + " --data " + data() + " --case none",
                dir, nullptr, &err),
            2);
  std::ofstream(dir.file("nomodel.yaml"))
      << "noise:\n  method: reconstruction\nreconstruction:\n  model: " << dir.file("missing.pt")
      << "\n";
  EXPECT_EQ(run("mitigate --config " + dir.file("nomodel.yaml") + " --data " + data() +
                    " --case noise --out " + dir.file("x"),
                dir, nullptr, &err),
            2);
  EXPECT_NE(err.find("missing.pt: no such model file"), std::string::npos) << err;
  std::ofstream(dir.file("typo.yaml")) << "bo_icp:\n  rotation_sample: 3\n";
  EXPECT_EQ(
      run("mitigate --config " + dir.file("typo.yaml") + " --data " + data() + " --case bad_init",
          dir, nullptr, &err),
      2);
  EXPECT_NE(err.find("bo_icp.rotation_sample"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir.file("x")));
}

// Failures leave nothing behind and say what is wrong in one line: train into an existing folder
// (before: exit 3 and DIR.partial left), eval of a model made for other inputs (before: a
// LibTorch stack trace, exit 3 and REPORT.partial/ left).
TEST_F(LearningCommand, FailedTrainAndEvalLeaveNothingAndNameTheFile) {
  TempDir dir;
  fs::create_directory(dir.file("taken"));
  std::string out, err;
  EXPECT_EQ(run("train detector --data " + data() + " --config configs/train_detector.yaml --out " +
                    dir.file("taken"),
                dir, &out, &err),
            2)
      << err;
  EXPECT_NE(err.find(dir.file("taken") + ": is a folder"), std::string::npos) << err;
  // A detector of three features, where the pipeline's detector takes more.
  core::learning::Architecture mlp;
  const core::learning::Network narrow(mlp, {3}, 2, 1);
  core::learning::ModelMeta meta;
  meta.kind = "detector";
  meta.architecture = mlp;
  meta.classes = {"fail", "success"};
  meta.input_shape = {3};
  meta.feature_mean = {0, 0, 0};
  meta.feature_std = {1, 1, 1};
  meta.training_config = "model:\n  hidden: [16, 16]\n";
  narrow.save(dir.file("narrow.pt"), meta);
  EXPECT_EQ(run("eval detector --data " + data() + " --model " + dir.file("narrow.pt") + " --out " +
                    dir.file("report"),
                dir, &out, &err),
            2)
      << err;
  EXPECT_NE(err.find(dir.file("narrow.pt") + ": is not a detector of the 14 features of metrics"),
            std::string::npos)
      << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir.path()))
    names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"narrow.pt", "stderr", "stdout", "taken"}));
  EXPECT_TRUE(fs::is_empty(dir.file("taken")));
}

}  // namespace
}  // namespace posetriage::experiments
