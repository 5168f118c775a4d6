// The learned attributor behind the stage interface: its model file says which input it takes,
// the shipped (cloud) models still load, and a model asked to run without what its input needs,
// or of a kind this build does not know, is refused with one message naming the file and kind.

#include "core/pipeline/learned_stages.hpp"

#include <gtest/gtest.h>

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

std::string refusal(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(LearnedAttributor, TheShippedModelsLoadAsCloudModels) {
  const LearnedAttributor attributor(std::string(POSETRIAGE_SOURCE_DIR) + "/models/attributor.pt");
  EXPECT_EQ(attributor.input(), AttributorInput::cloud);
  EXPECT_EQ(attributor.meta().input, "cloud");
  EXPECT_EQ(attributor.meta().input_shape.at(1), 3);
  // A cloud model needs no estimate.
  PointCloud cloud;
  std::mt19937_64 rng(1);
  std::normal_distribution<double> g(0.0, 0.03);
  for (int i = 0; i < 600; ++i) cloud.points.emplace_back(g(rng), g(rng), 0.6 + g(rng));
  const CaseProbabilities p = attributor.probabilities(cloud, JudgedEstimate{});
  EXPECT_NEAR(std::accumulate(p.begin(), p.end(), 0.0), 1.0, 1e-5);
  EXPECT_NO_THROW(LearnedDetector(std::string(POSETRIAGE_SOURCE_DIR) + "/models/detector.pt"));
}

TEST(LearnedAttributor, AResidualModelRunsWithTheEstimateAndRefusesWithoutIt) {
  testing::TempDir dir;
  const std::string path = dir.file("residual.pt");
  write_attributor(path, "cloud_residual", 4);
  const LearnedAttributor attributor(path);
  EXPECT_EQ(attributor.input(), AttributorInput::cloud_residual);
  // The model and the estimate it judges.
  const ModelIndex model(sample_surface(make_box(Eigen::Vector3d(0.06, 0.1, 0.2)), 800, 1).points);
  Eigen::Isometry3d T_scene_model = Eigen::Isometry3d::Identity();
  T_scene_model.translation() = Eigen::Vector3d(0.02, -0.01, 0.6);
  PointCloud scene;
  for (std::size_t i = 0; i < model.points().size(); i += 4)
    scene.points.push_back(T_scene_model * model.points()[i]);
  JudgedEstimate estimate;
  estimate.model = &model;
  estimate.T_scene_model = T_scene_model;
  const CaseProbabilities p = attributor.probabilities(scene, estimate);
  EXPECT_NEAR(std::accumulate(p.begin(), p.end(), 0.0), 1.0, 1e-5);
  // Without the model: one message naming the file and the kind.
  const std::string message = refusal([&] { attributor.probabilities(scene, JudgedEstimate{}); });
  EXPECT_NE(message.find(path), std::string::npos) << message;
  EXPECT_NE(message.find("cloud_residual"), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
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

}  // namespace
}  // namespace posetriage::core::pipeline
