// The learned attributor and detector behind the stage interfaces: their model files say which
// input they take, the shipped models load with theirs, a detector reads only its kind's features
// (and a scale-free one answers alike for an object and its scaled copy), and a model asked to run
// without what its input needs, or of a kind or shape this build does not know, is refused with
// one message naming the file and kind.

#include "core/pipeline/learned_stages.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <numeric>
#include <random>

#include "core/error.hpp"
#include "core/geometry/mesh.hpp"
#include "core/geometry/sampling.hpp"
#include "core/registration/model_index.hpp"
#include "tests/support/test_support.hpp"

namespace posetriage::core::pipeline {
namespace {

// A small untrained PointNet attributor of `input` written to `path` (`shape_channels` floats per
// point in its input shape).
void write_attributor(const std::string& path, const std::string& input, int shape_channels) {
  learning::Architecture a;
  a.name = "pointnet";
  const learning::Network net(a, {64, shape_channels}, 3, 1);
  learning::ModelMeta meta;
  meta.kind = "attributor";
  meta.architecture = a;
  meta.classes = {"noise", "bad_init", "occlusion"};
  meta.input_shape = {64, shape_channels};
  meta.input = input;
  net.save(path, meta);
}

// A small untrained MLP detector of `input` taking `features` features, with a made-up
// standardisation, written to `path`.
void write_detector(const std::string& path, const std::string& input, int features) {
  learning::Architecture a;
  a.name = "mlp";
  a.hidden = {16};
  const learning::Network net(a, {features}, 2, 3);
  learning::ModelMeta meta;
  meta.kind = "detector";
  meta.architecture = a;
  meta.classes = {"fail", "success"};
  meta.input_shape = {features};
  meta.input = input;
  for (int f = 0; f < features; ++f) {
    meta.feature_mean.push_back(0.01f * static_cast<float>(f));
    meta.feature_std.push_back(0.5f + 0.1f * static_cast<float>(f));
  }
  meta.threshold = 0.5;
  net.save(path, meta);
}

std::string refusal(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

// `attributor` judges a box's cloud with the box's model at the estimate (probabilities summing
// to 1) and refuses without the model, in one message naming `path` and the input kind.
void expect_runs_with_the_estimate_only(const LearnedAttributor& attributor,
                                        const std::string& path) {
  const registration::ModelIndex model(
      geometry::sample_surface(geometry::make_box(Eigen::Vector3d(0.06, 0.1, 0.2)), 800, 1).points);
  Eigen::Isometry3d T_scene_model = Eigen::Isometry3d::Identity();
  T_scene_model.translation() = Eigen::Vector3d(0.02, -0.01, 0.6);
  geometry::PointCloud scene;
  for (std::size_t i = 0; i < model.points().size(); i += 4)
    scene.points.push_back(T_scene_model * model.points()[i]);
  JudgedEstimate estimate;
  estimate.model = &model;
  estimate.T_scene_model = T_scene_model;
  const CaseProbabilities p = attributor.probabilities(scene, estimate);
  EXPECT_NEAR(std::accumulate(p.begin(), p.end(), 0.0), 1.0, 1e-5);
  const std::string message = refusal([&] { attributor.probabilities(scene, JudgedEstimate{}); });
  EXPECT_NE(message.find(path), std::string::npos) << message;
  EXPECT_NE(message.find("cloud_residual"), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}

TEST(LearnedAttributor, TheShippedModelsLoadWithTheirInputKinds) {
  const std::string attributor_path = std::string(POSETRIAGE_SOURCE_DIR) + "/models/attributor.pt";
  const LearnedAttributor attributor(attributor_path);
  EXPECT_EQ(attributor.input(), AttributorInput::cloud_residual);
  EXPECT_EQ(attributor.meta().input, "cloud_residual");
  EXPECT_EQ(attributor.meta().input_shape.at(1), 4);
  expect_runs_with_the_estimate_only(attributor, attributor_path);
  const LearnedDetector detector(std::string(POSETRIAGE_SOURCE_DIR) + "/models/detector.pt");
  EXPECT_EQ(detector.input(), DetectorInput::metrics_scale);
  EXPECT_GT(detector.threshold(), 0.0);
  EXPECT_LT(detector.threshold(), 1.0);
}

TEST(LearnedAttributor, AResidualModelRunsWithTheEstimateAndRefusesWithoutIt) {
  testing::TempDir dir;
  const std::string path = dir.file("residual.pt");
  write_attributor(path, "cloud_residual", 4);
  const LearnedAttributor attributor(path);
  EXPECT_EQ(attributor.input(), AttributorInput::cloud_residual);
  expect_runs_with_the_estimate_only(attributor, path);
}

TEST(LearnedAttributor, UnknownKindsAndShapesThatDoNotFitTheKindAreRefused) {
  testing::TempDir dir;
  write_attributor(dir.file("voxels.pt"), "voxels", 3);
  std::string message = refusal([&] { LearnedAttributor a(dir.file("voxels.pt")); });
  EXPECT_NE(message.find(dir.file("voxels.pt")), std::string::npos) << message;
  EXPECT_NE(message.find("'voxels'"), std::string::npos) << message;
  // A cloud model must take 3 floats per point, a residual one 4.
  write_attributor(dir.file("wide.pt"), "cloud", 4);
  message = refusal([&] { LearnedAttributor a(dir.file("wide.pt")); });
  EXPECT_NE(message.find("input cloud takes [N, 3]"), std::string::npos) << message;
  write_attributor(dir.file("narrow.pt"), "cloud_residual", 3);
  message = refusal([&] { LearnedAttributor a(dir.file("narrow.pt")); });
  EXPECT_NE(message.find("input cloud_residual takes [N, 4]"), std::string::npos) << message;
}

// The features of a made-up ICP run on an object of diameter `diameter`, every length scaled with
// it.
DetectorFeatures features_at_scale(double diameter) {
  metrics::AlignmentMetrics m;
  m.fitness_1 = 0.6;
  m.fitness_2 = 0.8;
  const double s = diameter / 0.2;
  m.rmse_inlier = 0.003 * s;
  m.d_model_scene = 0.012 * s;
  m.d_scene_model = 0.004 * s;
  Eigen::Isometry3d T_init = Eigen::Isometry3d::Identity();
  T_init.translation() = Eigen::Vector3d(0.05, -0.02, 0.7);
  Eigen::Isometry3d correction = Eigen::Isometry3d::Identity();
  correction.linear() =
      Eigen::AngleAxisd(0.2, Eigen::Vector3d(0.3, 1.0, 0.1).normalized()).toRotationMatrix();
  correction.translation() = Eigen::Vector3d(0.01, 0.015, -0.02) * s;
  return detector_features(m, correction * T_init, T_init, diameter);
}

TEST(LearnedDetector, EachKindReadsOnlyItsFeatures) {
  testing::TempDir dir;
  const DetectorFeatures small = features_at_scale(0.1), large = features_at_scale(0.3);
  // The paper's kind takes the first 14: moving the diameter and relative features changes nothing.
  write_detector(dir.file("metrics.pt"), "metrics", 14);
  const LearnedDetector metrics(dir.file("metrics.pt"));
  EXPECT_EQ(metrics.input(), DetectorInput::metrics);
  DetectorFeatures moved = small;
  for (int k = 14; k < kDetectorFeatures; ++k) moved[static_cast<std::size_t>(k)] += 1.0f;
  EXPECT_DOUBLE_EQ(metrics.success_probability(small), metrics.success_probability(moved));
  EXPECT_NE(metrics.success_probability(small), metrics.success_probability(large));
  // A scale-free one answers alike for an object and its copy three times the size.
  write_detector(dir.file("scale_free.pt"), "scale_free", 14);
  const LearnedDetector scale_free(dir.file("scale_free.pt"));
  EXPECT_EQ(scale_free.input(), DetectorInput::scale_free);
  EXPECT_NEAR(scale_free.success_probability(small), scale_free.success_probability(large), 1e-5);
  // All features: the diameter alone moves it.
  write_detector(dir.file("all.pt"), "metrics_scale", kDetectorFeatures);
  const LearnedDetector all(dir.file("all.pt"));
  moved = small;
  moved[14] *= 2.0f;
  EXPECT_NE(all.success_probability(small), all.success_probability(moved));
  // A broken estimate is no evidence of success, whichever feature broke.
  for (const LearnedDetector* d : {&metrics, &scale_free, &all}) {
    for (const int k : detector_feature_indices(d->input())) {
      DetectorFeatures broken = small;
      broken[static_cast<std::size_t>(k)] = std::numeric_limits<float>::quiet_NaN();
      EXPECT_EQ(d->success_probability(broken), 0.0)
          << kDetectorFeatureNames[static_cast<std::size_t>(k)];
    }
  }
}

TEST(LearnedDetector, FilesWithoutAKindTakeThePapersFeaturesAndWrongShapesAreRefused) {
  testing::TempDir dir;
  write_detector(dir.file("old.pt"), "cloud", 14);  // what files before the kinds record
  EXPECT_EQ(LearnedDetector(dir.file("old.pt")).input(), DetectorInput::metrics);
  write_detector(dir.file("voxels.pt"), "voxels", 14);
  std::string message = refusal([&] { LearnedDetector d(dir.file("voxels.pt")); });
  EXPECT_NE(message.find(dir.file("voxels.pt")), std::string::npos) << message;
  EXPECT_NE(message.find("'voxels'"), std::string::npos) << message;
  write_detector(dir.file("wide.pt"), "scale_free", kDetectorFeatures);
  message = refusal([&] { LearnedDetector d(dir.file("wide.pt")); });
  EXPECT_NE(message.find("14 features of scale_free"), std::string::npos) << message;
  write_detector(dir.file("narrow.pt"), "metrics_scale", 14);
  message = refusal([&] { LearnedDetector d(dir.file("narrow.pt")); });
  EXPECT_NE(message.find("21 features of metrics_scale"), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}

}  // namespace
}  // namespace posetriage::core::pipeline
