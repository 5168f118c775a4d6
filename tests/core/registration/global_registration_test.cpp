#include "core/registration/global_registration.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <limits>
#include <random>

#include "core/error.hpp"
#include "core/geometry/mesh.hpp"
#include "core/geometry/pose.hpp"
#include "core/geometry/sampling.hpp"
#include "core/metrics/pose_error.hpp"
#include "core/registration/icp.hpp"

namespace posetriage::core::registration {
namespace {

constexpr double kDeg = M_PI / 180.0;

// A cracker-box-sized box, 16 x 8 x 22 cm.
geometry::TriangleMesh test_box() { return geometry::make_box({0.16, 0.08, 0.22}); }

// What a depth camera at the origin sees of the convex `mesh` placed by T_cam_object: surface
// samples whose face looks towards the camera, with Gaussian noise of `sigma` (m) per axis.
geometry::PointCloud camera_view(const geometry::TriangleMesh& mesh,
                                 const Eigen::Isometry3d& T_cam_object, std::size_t surface_samples,
                                 double sigma, std::uint64_t seed) {
  const geometry::PointCloud surface =
      transformed(geometry::sample_surface(mesh, surface_samples, seed), T_cam_object);
  std::mt19937_64 rng(seed + 1000);
  std::normal_distribution<double> noise(0.0, sigma);
  geometry::PointCloud view;
  for (std::size_t i = 0; i < surface.size(); ++i) {
    if (surface.normals[i].dot(surface.points[i]) >= 0.0) continue;
    view.points.push_back(surface.points[i] + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
  }
  return view;
}

// The box's symmetries: identity and the half turns about its axes.
const Eigen::Matrix3d kBoxSymmetries[] = {
    Eigen::Matrix3d::Identity(),
    Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix(),
    Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()).toRotationMatrix(),
    Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix(),
};

// Angle (rad) from R to the nearest orientation that looks like the model frame's.
double angle_to_nearest_symmetry(const Eigen::Matrix3d& R) {
  double nearest = M_PI;
  for (const Eigen::Matrix3d& S : kBoxSymmetries) {
    nearest = std::min(nearest, Eigen::AngleAxisd(R * S.transpose()).angle());
  }
  return nearest;
}

// Object poses 0.6 m in front of the camera, uniformly random orientations at least 80 deg from
// every symmetric equivalent of the model frame (so a start at the model's own orientation is
// far off), a few cm off the optical axis.
std::vector<Eigen::Isometry3d> test_poses(int count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Eigen::Isometry3d> poses;
  while (static_cast<int>(poses.size()) < count) {
    const Eigen::Vector4d q_xyzw = Eigen::Vector4d(g(rng), g(rng), g(rng), g(rng)).normalized();
    const Eigen::Vector3d t(0.03 * g(rng), 0.03 * g(rng), 0.6 + 0.03 * g(rng));
    const Eigen::Isometry3d T = geometry::pose_from_translation_quaternion(t, q_xyzw);
    if (angle_to_nearest_symmetry(T.linear()) >= 80 * kDeg) poses.push_back(T);
  }
  return poses;
}

// The model as a registration would get it: a dense surface sample with face normals.
geometry::PointCloud dense_model(const geometry::TriangleMesh& mesh) {
  return geometry::sample_surface(mesh, 20000, 7);
}

// One prepared registration per model variant, shared by the tests (preparing takes a second).
const GlobalRegistration& box_registration(bool with_normals) {
  static const geometry::PointCloud model = dense_model(test_box());
  static const GlobalRegistration given(model.points, model.normals);
  static const GlobalRegistration estimated(model.points, {});
  return with_normals ? given : estimated;
}

class GlobalRegistrationRecovery : public ::testing::TestWithParam<bool> {};

// Twenty poses, partial ~2k-point views with 1 mm noise: FPFH + RANSAC + ICP lands within 1 cm
// ADD-S on at least 16, and on all but at most two of those where ICP from the scene's centroid in
// the model's own orientation does not (on a box that start still recovers about half of the
// views; from the literal identity, 0.6 m off, it recovers none). With and without the mesh's
// normals for the model.
TEST_P(GlobalRegistrationRecovery, RecoversLargeRotationsWhereIcpFromIdentityFails) {
  const bool with_normals = GetParam();
  const geometry::TriangleMesh mesh = test_box();
  const std::vector<Eigen::Vector3d> metric_points = geometry::sample_surface(mesh, 5000, 9).points;
  const GlobalRegistration& registration = box_registration(with_normals);

  constexpr int kPoses = 20;
  const std::vector<Eigen::Isometry3d> poses = test_poses(kPoses, 3);
  int global_ok = 0, icp_ok = 0, rescued = 0, beyond_90 = 0;
  double total_ms = 0.0;
  std::size_t total_points = 0;
  for (int k = 0; k < kPoses; ++k) {
    const Eigen::Isometry3d& T_truth = poses[k];
    const geometry::PointCloud scene = camera_view(mesh, T_truth, 4000, 0.001, 10 + k);
    total_points += scene.size();
    const double angle = Eigen::AngleAxisd(T_truth.linear()).angle();
    beyond_90 += angle > 90 * kDeg;

    const GlobalRegistrationResult r = registration.register_scene(scene);
    const double e = r.found ? metrics::adds_error(metric_points, r.T_scene_model, T_truth)
                             : std::numeric_limits<double>::infinity();
    global_ok += e < 0.01;
    total_ms += r.time_ms;

    // Plain ICP: the model's own orientation at the scene's centroid.
    Eigen::Isometry3d T_init = Eigen::Isometry3d::Identity();
    T_init.translation() = geometry::centroid(scene.points);
    const IcpResult plain = icp(registration.model_index(), scene, T_init);
    const double e_icp = metrics::adds_error(metric_points, plain.T_scene_model, T_truth);
    icp_ok += e_icp < 0.01;
    rescued += e < 0.01 && e_icp >= 0.01;

    std::cout << "pose " << k << ": " << angle / kDeg << " deg, " << scene.size() << " points ("
              << r.scene_points << " described), " << to_string(r.status) << ", inliers "
              << r.inlier_fraction << ", ADD-S RANSAC "
              << metrics::adds_error(metric_points, r.T_scene_model_ransac, T_truth) * 1000
              << " mm, refined " << e * 1000 << " mm (plain ICP " << e_icp * 1000 << " mm); "
              << r.features_ms << " + " << r.ransac_ms << " + " << r.refine_ms << " ms\n";
  }
  std::cout << (with_normals ? "mesh" : "estimated") << " model normals: global " << global_ok
            << "/" << kPoses << ", plain ICP " << icp_ok << "/" << kPoses << ", mean "
            << total_ms / kPoses << " ms per registration of " << total_points / kPoses
            << " points, " << registration.config().max_iterations << " RANSAC iterations\n";
  ASSERT_GE(beyond_90, 3) << "the poses should include turns beyond 90 deg";
  EXPECT_GE(global_ok, 16);
  EXPECT_GE(rescued, kPoses - icp_ok - 2) << "plain ICP failed on " << kPoses - icp_ok;
}

INSTANTIATE_TEST_SUITE_P(ModelNormals, GlobalRegistrationRecovery, ::testing::Bool(),
                         [](const auto& info) { return info.param ? "mesh" : "estimated"; });

// The same scene and seed give the same pose, bit for bit, also after other seeds ran (the
// reseed makes RANSAC independent of what drew from std::rand before).
TEST(GlobalRegistration, SameSeedGivesTheSameResult) {
  const geometry::TriangleMesh mesh = test_box();
  const GlobalRegistration& registration = box_registration(true);
  const Eigen::Isometry3d T_truth = test_poses(1, 5).front();
  const geometry::PointCloud scene = camera_view(mesh, T_truth, 4000, 0.001, 77);

  const GlobalRegistrationResult a = registration.register_scene(scene, 42);
  const GlobalRegistrationResult other = registration.register_scene(scene, 43);
  std::rand();
  const GlobalRegistrationResult b = registration.register_scene(scene, 42);
  ASSERT_TRUE(a.found) << a.message;
  EXPECT_TRUE(b.found) << b.message;
  EXPECT_EQ(a.T_scene_model_ransac.matrix(), b.T_scene_model_ransac.matrix());
  EXPECT_EQ(a.T_scene_model.matrix(), b.T_scene_model.matrix());
  EXPECT_EQ(a.inlier_fraction, b.inlier_fraction);
  // Another seed draws other hypotheses: RANSAC ends elsewhere or finds nothing.
  EXPECT_TRUE(!other.found ||
              other.T_scene_model_ransac.matrix() != a.T_scene_model_ransac.matrix());
}

// With refinement off the RANSAC pose is returned as it is, and it is the pose that the
// refinement starts from with the same seed.
TEST(GlobalRegistration, RefinementOffReturnsTheRansacPose) {
  const geometry::TriangleMesh mesh = test_box();
  const geometry::PointCloud model = dense_model(mesh);
  GlobalRegistrationConfig config;
  config.refine_enabled = false;
  const GlobalRegistration unrefined(model.points, model.normals, config);
  const geometry::PointCloud scene = camera_view(mesh, test_poses(1, 5).front(), 4000, 0.001, 77);
  const GlobalRegistrationResult r = unrefined.register_scene(scene, 42);
  const GlobalRegistrationResult refined = box_registration(true).register_scene(scene, 42);
  ASSERT_TRUE(r.found) << r.message;
  ASSERT_TRUE(refined.found) << refined.message;
  EXPECT_FALSE(r.refined);
  EXPECT_EQ(r.refinement.iterations, 0);
  EXPECT_EQ(r.refine_ms, 0.0);
  EXPECT_EQ(r.T_scene_model.matrix(), r.T_scene_model_ransac.matrix());
  EXPECT_EQ(r.T_scene_model_ransac.matrix(), refined.T_scene_model_ransac.matrix());
  EXPECT_TRUE(refined.refined);
  EXPECT_GT(refined.refinement.iterations, 0);
  EXPECT_NE(refined.T_scene_model.matrix(), refined.T_scene_model_ransac.matrix());
}

// Scenes that cannot be registered come back as found = false with a reason, never a throw.
TEST(GlobalRegistration, UnusableScenesAreReportedNotThrown) {
  const GlobalRegistration& registration = box_registration(true);
  const auto expect_not_found = [&](const geometry::PointCloud& scene,
                                    GlobalRegistrationStatus status, const std::string& what) {
    GlobalRegistrationResult r;
    ASSERT_NO_THROW(r = registration.register_scene(scene)) << what;
    EXPECT_FALSE(r.found) << what;
    EXPECT_EQ(r.status, status) << what << ": " << to_string(r.status);
    EXPECT_FALSE(r.message.empty()) << what;
    EXPECT_TRUE(r.T_scene_model.matrix().isIdentity()) << what;
  };

  expect_not_found({}, GlobalRegistrationStatus::too_few_points, "empty scene");

  geometry::PointCloud tiny;
  for (int i = 0; i < 10; ++i) tiny.points.emplace_back(0.01 * i, 0.0, 0.6);
  expect_not_found(tiny, GlobalRegistrationStatus::too_few_points, "ten points");

  geometry::PointCloud non_finite;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int i = 0; i < 500; ++i) non_finite.points.emplace_back(nan, 0.01 * i, 0.6);
  expect_not_found(non_finite, GlobalRegistrationStatus::too_few_points, "NaN points");

  // Points 5 cm apart: each is alone within the normal radius, so none gets a normal.
  geometry::PointCloud sparse;
  for (int i = 0; i < 10; ++i) {
    for (int j = 0; j < 10; ++j) sparse.points.emplace_back(0.05 * i, 0.05 * j, 0.6);
  }
  expect_not_found(sparse, GlobalRegistrationStatus::no_features, "isolated points");

  // A flat patch has features but no pose of the box explains it with few enough misses.
  geometry::PointCloud wave;
  for (int i = 0; i < 60; ++i) {
    for (int j = 0; j < 60; ++j) {
      const double x = 0.005 * i, y = 0.005 * j;
      wave.points.emplace_back(x, y, 0.6 + 0.02 * std::sin(x * 60.0) * std::cos(y * 60.0));
    }
  }
  expect_not_found(wave, GlobalRegistrationStatus::no_hypothesis, "egg-crate surface");
}

// Bad settings and models are a boundary error that names the field.
struct BadConfig {
  std::string field;
  std::function<void(GlobalRegistrationConfig&)> spoil;
};

void PrintTo(const BadConfig& bad, std::ostream* os) { *os << bad.field; }

class GlobalRegistrationBadConfig : public ::testing::TestWithParam<BadConfig> {};

TEST_P(GlobalRegistrationBadConfig, ThrowsInputErrorNamingTheField) {
  const BadConfig& bad = GetParam();
  GlobalRegistrationConfig config;
  bad.spoil(config);
  const geometry::PointCloud model = geometry::sample_surface(test_box(), 2000, 1);
  try {
    const GlobalRegistration registration(model.points, model.normals, config);
    FAIL() << "no InputError for " << bad.field;
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "GlobalRegistrationConfig." + bad.field) << e.what();
  }
  EXPECT_THROW(validate(config), InputError);
}

const double kNaN = std::numeric_limits<double>::quiet_NaN();

INSTANTIATE_TEST_SUITE_P(
    Fields, GlobalRegistrationBadConfig,
    ::testing::Values(
        BadConfig{"voxel_size", [](auto& c) { c.voxel_size = 0.0; }},
        BadConfig{"voxel_size", [](auto& c) { c.voxel_size = kNaN; }},
        BadConfig{"normal_radius", [](auto& c) { c.normal_radius = -0.01; }},
        BadConfig{"feature_radius", [](auto& c) { c.feature_radius = -0.02; }},
        BadConfig{"feature_radius", [](auto& c) { c.feature_radius = kNaN; }},
        BadConfig{"max_iterations", [](auto& c) { c.max_iterations = 0; }},
        BadConfig{"samples", [](auto& c) { c.samples = 2; }},
        BadConfig{"correspondence_randomness", [](auto& c) { c.correspondence_randomness = 0; }},
        BadConfig{"similarity_threshold", [](auto& c) { c.similarity_threshold = 1.0; }},
        BadConfig{"similarity_threshold", [](auto& c) { c.similarity_threshold = kNaN; }},
        BadConfig{"max_correspondence_distance",
                  [](auto& c) { c.max_correspondence_distance = -1.0; }},
        BadConfig{"inlier_fraction", [](auto& c) { c.inlier_fraction = 1.5; }},
        BadConfig{"inlier_fraction", [](auto& c) { c.inlier_fraction = kNaN; }},
        BadConfig{"min_scene_points", [](auto& c) { c.min_scene_points = 2; }},
        BadConfig{"refine.max_correspondence_distance",
                  [](auto& c) { c.refine.max_correspondence_distance = kNaN; }},
        BadConfig{"refine.max_iterations", [](auto& c) { c.refine.max_iterations = -1; }},
        BadConfig{"refine.min_correspondences", [](auto& c) { c.refine.min_correspondences = 2; }}),
    [](const auto& info) {
      std::string name = info.param.field + "_" + std::to_string(info.index);
      std::replace(name.begin(), name.end(), '.', '_');
      return name;
    });

TEST(GlobalRegistration, ThrowsInputErrorForAnUnusableModel) {
  const geometry::PointCloud model = geometry::sample_surface(test_box(), 2000, 1);
  EXPECT_THROW(GlobalRegistration({}, {}), InputError);
  EXPECT_THROW(GlobalRegistration(model.points, {model.normals.begin(), model.normals.end() - 1}),
               InputError);
  std::vector<Eigen::Vector3d> with_nan = model.points;
  with_nan[5].x() = kNaN;
  EXPECT_THROW(GlobalRegistration(with_nan, {}), InputError);
  // Points too far apart for any normal: no descriptor.
  std::vector<Eigen::Vector3d> sparse;
  for (int i = 0; i < 50; ++i) sparse.emplace_back(0.1 * i, 0.0, 0.0);
  EXPECT_THROW(GlobalRegistration(sparse, {}), InputError);
}

}  // namespace
}  // namespace posetriage::core::registration
