// The attributor's residual input: known answers (a scene on the placed model reads 0, a scene
// moved off a plane along its normal reads the offset over the diameter, far points are clipped),
// invariance to a rigid motion of the scene that the estimate follows, and its place in the input.

#include "core/pipeline/features.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "core/geometry/diameter.hpp"
#include "core/geometry/kdtree.hpp"
#include "core/geometry/mesh.hpp"
#include "core/geometry/region_crop.hpp"
#include "core/geometry/sampling.hpp"
#include "tests/support/test_support.hpp"

namespace posetriage::core::pipeline {
namespace {

// A square grid of side 0.1 m in the model's z = 0 plane, 2 mm apart.
std::vector<Eigen::Vector3d> plane_model() {
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i <= 50; ++i) {
    for (int j = 0; j <= 50; ++j) p.emplace_back(0.002 * i - 0.05, 0.002 * j - 0.05, 0.0);
  }
  return p;
}

Eigen::Isometry3d random_pose(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(3.0 * u(rng), Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized())
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.3 * u(rng), 0.3 * u(rng), 0.6 + 0.2 * u(rng));
  return T;
}

TEST(Features, InputKindsHaveNamesAndChannels) {
  for (const AttributorInput k : {AttributorInput::cloud, AttributorInput::cloud_residual})
    EXPECT_EQ(attributor_input_from_string(to_string(k)), k);
  EXPECT_EQ(attributor_input_from_string("cloud"), AttributorInput::cloud);
  EXPECT_FALSE(attributor_input_from_string("voxels").has_value());
  EXPECT_EQ(attributor_channels(AttributorInput::cloud), 3);
  EXPECT_EQ(attributor_channels(AttributorInput::cloud_residual), 4);
}

TEST(Features, DetectorKindsHaveNamesAndTakeTheirFeatures) {
  for (const DetectorInput k :
       {DetectorInput::metrics, DetectorInput::scale_free, DetectorInput::metrics_scale})
    EXPECT_EQ(detector_input_from_string(to_string(k)), k);
  EXPECT_FALSE(detector_input_from_string("cloud").has_value());
  EXPECT_EQ(detector_feature_indices(DetectorInput::metrics).size(), 14u);
  EXPECT_EQ(detector_feature_indices(DetectorInput::scale_free).size(), 14u);
  EXPECT_EQ(detector_feature_indices(DetectorInput::metrics_scale).size(),
            static_cast<std::size_t>(kDetectorFeatures));
  // The scale-free kind takes no length in metres and not the diameter.
  for (const int k : detector_feature_indices(DetectorInput::scale_free)) {
    const std::string name = kDetectorFeatureNames[static_cast<std::size_t>(k)];
    const bool length = name == "rmse_inlier" || name == "d_model_scene" ||
                        name == "d_scene_model" || name == "dt_x" || name == "dt_y" ||
                        name == "dt_z" || name == "diameter";
    EXPECT_FALSE(length) << name;
  }
}

TEST(Features, TheRelativeDetectorFeaturesAreTheLengthsOverTheDiameter) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 0.05);
  for (int trial = 0; trial < 20; ++trial) {
    metrics::AlignmentMetrics m;
    m.fitness_1 = 0.5;
    m.fitness_2 = 0.7;
    m.rmse_inlier = u(rng);
    m.d_model_scene = u(rng);
    m.d_scene_model = u(rng);
    const Eigen::Isometry3d T_init = random_pose(rng), T_icp = random_pose(rng);
    const double diameter = 0.03 + 4.0 * u(rng);
    const DetectorFeatures f = detector_features(m, T_icp, T_init, diameter);
    EXPECT_FLOAT_EQ(f[14], static_cast<float>(diameter));
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(f[static_cast<std::size_t>(15 + k)],
                  f[static_cast<std::size_t>(2 + k)] / diameter, 1e-5);
      EXPECT_NEAR(f[static_cast<std::size_t>(18 + k)],
                  f[static_cast<std::size_t>(5 + k)] / diameter, 1e-5);
    }
    // The correction is T_icp * T_init^-1: its translation and rotation columns.
    const Eigen::Isometry3d c = T_icp * T_init.inverse();
    EXPECT_NEAR(f[5], c.translation().x(), 1e-5);
    EXPECT_NEAR(f[12], c.linear()(1, 1), 1e-5);
  }
  // Without an extent the relative features are 0, not infinite.
  const DetectorFeatures f =
      detector_features(metrics::AlignmentMetrics{}, Eigen::Isometry3d::Identity(),
                        Eigen::Isometry3d::Identity(), 0.0);
  for (int k = 15; k < kDetectorFeatures; ++k) EXPECT_EQ(f[static_cast<std::size_t>(k)], 0.0f);
}

TEST(Features, ResidualsOfTheModelAtTheEstimateAreZero) {
  const std::vector<Eigen::Vector3d> model =
      geometry::sample_surface(geometry::make_box(Eigen::Vector3d(0.06, 0.16, 0.21)), 1500, 2)
          .points;
  const geometry::KdTree tree(model);
  std::mt19937_64 rng(5);
  const Eigen::Isometry3d T_scene_model = random_pose(rng);
  std::vector<Eigen::Vector3d> scene;
  for (std::size_t i = 0; i < model.size(); i += 3) scene.push_back(T_scene_model * model[i]);
  const std::vector<float> r =
      model_residuals(scene, {&tree, T_scene_model, geometry::point_set_diameter(model)});
  ASSERT_EQ(r.size(), scene.size());
  for (const float v : r) EXPECT_NEAR(v, 0.0f, 1e-6f);
}

TEST(Features, AnOffsetAlongThePlaneNormalReadsAsTheOffsetOverTheDiameter) {
  const std::vector<Eigen::Vector3d> model = plane_model();
  const geometry::KdTree tree(model);
  const double diameter = geometry::point_set_diameter(model);
  std::mt19937_64 rng(6);
  const Eigen::Isometry3d T_scene_model = random_pose(rng);
  const Eigen::Vector3d normal_scene = T_scene_model.linear() * Eigen::Vector3d::UnitZ();
  for (const double offset : {0.001, 0.004, -0.003}) {
    std::vector<Eigen::Vector3d> scene;
    for (std::size_t i = 0; i < model.size(); i += 7)
      scene.push_back(T_scene_model * model[i] + offset * normal_scene);
    const std::vector<float> r = model_residuals(scene, {&tree, T_scene_model, diameter});
    for (const float v : r) EXPECT_NEAR(v, std::abs(offset) / diameter, 1e-6) << offset;
  }
  // Far from the model the residual is clipped.
  const std::vector<float> far = model_residuals({T_scene_model * Eigen::Vector3d(0.0, 0.0, 0.2)},
                                                 {&tree, T_scene_model, diameter});
  EXPECT_FLOAT_EQ(far[0], static_cast<float>(kResidualClip));
}

TEST(Features, ResidualsDoNotChangeWhenTheSceneMovesWithItsEstimate) {
  const std::vector<Eigen::Vector3d> model =
      geometry::sample_surface(geometry::make_box(Eigen::Vector3d(0.05, 0.08, 0.12)), 1000, 3)
          .points;
  const geometry::KdTree tree(model);
  const double diameter = geometry::point_set_diameter(model);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 0.004);
  // A noisy view of the model at a slightly wrong estimate: residuals of a few millimetres.
  const Eigen::Isometry3d T_true = random_pose(rng);
  Eigen::Isometry3d T_icp = T_true;
  T_icp.translation() += Eigen::Vector3d(0.006, -0.004, 0.003);
  std::vector<Eigen::Vector3d> scene;
  for (std::size_t i = 0; i < model.size(); i += 2)
    scene.push_back(T_true * model[i] + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
  const std::vector<float> r = model_residuals(scene, {&tree, T_icp, diameter});
  EXPECT_GT(*std::max_element(r.begin(), r.end()), 0.02f);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::Isometry3d motion = random_pose(rng);
    std::vector<Eigen::Vector3d> moved;
    for (const auto& p : scene) moved.push_back(motion * p);
    const std::vector<float> m = model_residuals(moved, {&tree, motion * T_icp, diameter});
    ASSERT_EQ(m.size(), r.size());
    for (std::size_t i = 0; i < r.size(); ++i) EXPECT_NEAR(m[i], r[i], 1e-5) << trial;
  }
}

TEST(Features, TheResidualInputIsTheCloudInputWithTheResidualAsFourthChannel) {
  const std::vector<Eigen::Vector3d> model =
      geometry::sample_surface(geometry::make_box(Eigen::Vector3d(0.06, 0.16, 0.21)), 1500, 4)
          .points;
  const geometry::KdTree tree(model);
  std::mt19937_64 rng(8);
  const Eigen::Isometry3d T_scene_model = random_pose(rng);
  std::normal_distribution<double> noise(0.0, 0.003);
  geometry::PointCloud cloud;
  for (const auto& p : model)
    cloud.points.push_back(T_scene_model * p + Eigen::Vector3d(noise(rng), 0.0, noise(rng)));
  const ModelPlacement placement{&tree, T_scene_model, geometry::point_set_diameter(model)};
  const std::vector<float> xyz = attributor_input(cloud, 256);
  const std::vector<float> x =
      attributor_input(cloud, 256, AttributorInput::cloud_residual, &placement);
  ASSERT_EQ(x.size(), 256u * 4);
  // The residuals of the points in attributor order (the first 256 of farthest-point order).
  const std::vector<std::size_t> order = geometry::farthest_point_sampling(cloud.points, 256);
  std::vector<Eigen::Vector3d> ordered;
  for (const std::size_t i : order) ordered.push_back(cloud.points[i]);
  const std::vector<float> r = model_residuals(ordered, placement);
  for (int i = 0; i < 256; ++i) {
    for (int k = 0; k < 3; ++k) EXPECT_EQ(x[4 * i + k], xyz[3 * i + k]);
    EXPECT_EQ(x[4 * i + 3], r[static_cast<std::size_t>(i)]);
  }
  // The same points in attributor order give the same input (what training computes).
  EXPECT_EQ(attributor_features(ordered, AttributorInput::cloud_residual, &placement), x);
  EXPECT_EQ(attributor_features(ordered, AttributorInput::cloud, nullptr), xyz);
}

// The target cloud of a crop cut in the depth image is the target cloud of the same points
// taken as a plain cloud: the same 2,048 points in the same order, and the same count kept.
TEST(TargetCloud, OfADepthCropEqualsTheTargetCloudOfItsPoints) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const geometry::PinholeCamera camera;
  for (int trial = 0; trial < 6; ++trial) {
    const Eigen::Isometry3d T_world_cam =
        testing::looking_at({0.0, 0.0, 0.05}, 0.45 + 0.4 * unit(rng), 0.6 * unit(rng),
                            6.3 * unit(rng), 6.3 * unit(rng));
    const geometry::DepthImage depth = testing::table_frame(camera, T_world_cam, 40 + trial);
    geometry::CropRegion region;
    region.radius = 0.12, region.z_min = 0.005, region.z_max = 0.25;
    const geometry::DepthCrop crop =
        geometry::crop_depth_to_region(depth, camera, T_world_cam, region);
    const TargetCloudConfig config;
    std::size_t kept_plain = 0, kept_image = 0;
    const geometry::PointCloud plain = target_cloud(crop.cloud, config, &kept_plain);
    const geometry::PointCloud image =
        target_cloud(crop.cloud, crop.pixel, camera, config, &kept_image);
    ASSERT_GT(crop.cloud.size(), 4000u) << trial;
    EXPECT_EQ(plain.size(), config.points) << trial;
    EXPECT_EQ(image.points, plain.points) << trial;
    EXPECT_EQ(kept_image, kept_plain) << trial;
    // Without the kept count, only the points the sampling reaches are tested: the same cloud.
    EXPECT_EQ(target_cloud(crop.cloud, crop.pixel, camera, config).points, plain.points) << trial;
    EXPECT_LT(kept_plain, crop.cloud.size()) << trial;  // the speckle is dropped
  }
}

}  // namespace
}  // namespace posetriage::core::pipeline
