#include "core/registration/icp.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "core/geometry/mesh.hpp"
#include "core/geometry/pose.hpp"
#include "core/geometry/sampling.hpp"
#include "core/io/mesh_io.hpp"
#include "core/metrics/pose_error.hpp"
#include "tests/support/test_support.hpp"

namespace posetriage::core::registration {
namespace {

constexpr double kDeg = M_PI / 180.0;

// An object to register: its mesh and whether it has a continuous symmetry (then ADD-S decides).
struct Shape {
  std::string name;
  bool symmetric;
  geometry::TriangleMesh (*make)();
};

void PrintTo(const Shape& shape, std::ostream* os) { *os << shape.name; }

geometry::TriangleMesh cracker_box() { return geometry::make_box({0.060, 0.158, 0.210}); }
geometry::TriangleMesh master_chef_can() { return geometry::make_cylinder(0.051, 0.140); }
geometry::TriangleMesh ycb_cracker_box() {
  return io::load_mesh(testing::ycb_mesh_path("003_cracker_box"));
}
geometry::TriangleMesh ycb_soup_can() {
  return io::load_mesh(testing::ycb_mesh_path("005_tomato_soup_can"));
}
geometry::TriangleMesh ycb_potted_meat() {
  return io::load_mesh(testing::ycb_mesh_path("010_potted_meat_can"));
}

const Shape kShapes[] = {
    {"box_cracker", false, &cracker_box},
    {"can_master_chef", true, &master_chef_can},
    {"ycb_003_cracker_box", false, &ycb_cracker_box},      // needs ../shared/ycb
    {"ycb_005_tomato_soup_can", true, &ycb_soup_can},      // needs ../shared/ycb
    {"ycb_010_potted_meat_can", false, &ycb_potted_meat},  // needs ../shared/ycb
};

// Start offsets inside the basin: every combination of rotation angle and translation length
// along fixed spread-out axes. `inverse` applies each offset inverted (the other direction).
std::vector<Eigen::Isometry3d> basin_offsets(double max_angle, double max_translation,
                                             bool inverse) {
  const Eigen::Vector3d axes[] = {{1, 0, 0}, {0, 1, 0},    {0, 0, 1},
                                  {1, 1, 1}, {-1, 2, 0.5}, {0.3, -1, 2}};
  const Eigen::Vector3d shifts[] = {{1, 0, 0},  {0, -1, 0}, {0, 0, 1},
                                    {1, -1, 1}, {-2, 1, 1}, {0.5, 1, -1}};
  std::vector<Eigen::Isometry3d> offsets;
  for (double a : {0.0, 0.5, 1.0}) {
    for (double t : {0.0, 0.5, 1.0}) {
      for (int k = 0; k < 6; ++k) {
        const Eigen::Isometry3d d = geometry::pose_from_axis_angle(
            axes[k], a * max_angle, t * max_translation * shifts[k].normalized());
        offsets.push_back(inverse ? d.inverse() : d);
      }
    }
  }
  return offsets;
}

// Registers from every start of the basin and returns the worst pose error (ADD, or ADD-S for
// symmetric shapes), m.
double worst_error(const Shape& shape, const geometry::TriangleMesh& mesh,
                   const geometry::PointCloud& model, const geometry::PointCloud& scene,
                   const Eigen::Isometry3d& T_truth, double max_angle, double max_translation,
                   bool inverse) {
  const ModelIndex index(model.points);
  // ADD-S against a dense sample: against the sparse model itself a turn about the symmetry
  // axis would score half the sample spacing.
  const std::vector<Eigen::Vector3d> dense = geometry::sample_surface(mesh, 20000, 9).points;
  double worst = 0.0;
  for (const Eigen::Isometry3d& offset : basin_offsets(max_angle, max_translation, inverse)) {
    // The offset is expressed in the scene frame about the object's position.
    Eigen::Isometry3d T_init = T_truth;
    T_init.linear() = offset.linear() * T_truth.linear();
    T_init.translation() += offset.translation();
    const IcpResult r = icp(index, scene, T_init);
    EXPECT_TRUE(r.converged) << shape.name << ": " << to_string(r.status) << " after "
                             << r.iterations << " iterations";
    const double e = shape.symmetric ? metrics::adds_error(dense, r.T_scene_model, T_truth)
                                     : metrics::add_error(model.points, r.T_scene_model, T_truth);
    worst = std::max(worst, e);
  }
  return worst;
}

class IcpBasin : public ::testing::TestWithParam<std::tuple<Shape, bool>> {};

// Full-surface scenes: the object resampled with 1 mm noise. Basin: 30 deg and 3 cm.
TEST_P(IcpBasin, RecoversFromEveryStartWithin30DegAnd3cmOnTheWholeSurface) {
  const auto& [shape, inverse] = GetParam();
  const geometry::TriangleMesh mesh = shape.make();
  const geometry::PointCloud model = geometry::sample_surface(mesh, 2048, 1);
  const Eigen::Isometry3d T_truth = geometry::pose_from_xyz_rpy({0.05, -0.02, 0.6}, 0.4, -0.3, 1.1);
  std::mt19937_64 rng(2);
  std::normal_distribution<double> noise(0.0, 0.001);
  geometry::PointCloud scene;
  for (const auto& p : geometry::sample_surface(mesh, 4096, 2).points) {
    scene.points.push_back(T_truth * p + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
  }
  EXPECT_LT(worst_error(shape, mesh, model, scene, T_truth, 30 * kDeg, 0.03, inverse), 0.002);
}

// Noise-free single views from a camera 0.6 m away, six object poses. From starts within
// 20 deg and 2 cm at least 90 % of runs end below 3 mm; the rest are views that show too little
// (one face of a box slides along itself).
TEST_P(IcpBasin, MostStartsWithin20DegAnd2cmRecoverInSingleViews) {
  const auto& [shape, inverse] = GetParam();
  const geometry::TriangleMesh mesh = shape.make();
  const geometry::PointCloud model = geometry::sample_surface(mesh, 2048, 1);
  const ModelIndex index(model.points);
  const std::vector<Eigen::Vector3d> dense = geometry::sample_surface(mesh, 20000, 9).points;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  int good = 0, runs = 0;
  for (int view = 0; view < 6; ++view) {
    const Eigen::Isometry3d T_truth = geometry::pose_from_xyz_rpy(
        {0.03 * g(rng), 0.02 * g(rng), 0.6}, 3 * g(rng), 3 * g(rng), 3 * g(rng));
    const geometry::PointCloud scene = testing::single_view(mesh, T_truth);
    for (const Eigen::Isometry3d& offset : basin_offsets(20 * kDeg, 0.02, inverse)) {
      Eigen::Isometry3d T_init = T_truth;
      T_init.linear() = offset.linear() * T_truth.linear();
      T_init.translation() += offset.translation();
      const IcpResult r = icp(index, scene, T_init);
      const double e = shape.symmetric ? metrics::adds_error(dense, r.T_scene_model, T_truth)
                                       : metrics::add_error(model.points, r.T_scene_model, T_truth);
      good += e < 0.003;
      ++runs;
    }
  }
  EXPECT_GE(good, 0.9 * runs) << shape.name << ": " << good << " of " << runs;
}

INSTANTIATE_TEST_SUITE_P(Shapes, IcpBasin,
                         ::testing::Combine(::testing::ValuesIn(kShapes), ::testing::Bool()),
                         [](const ::testing::TestParamInfo<IcpBasin::ParamType>& info) {
                           return std::get<0>(info.param).name +
                                  (std::get<1>(info.param) ? "_inverse" : "_forward");
                         });

// A single view of a YCB mesh, started at the truth: how far each correspondence direction
// pulls the estimate away (the bias of matching the whole model to a partial view).
TEST(IcpBias, SceneToModelIsUnbiasedOnASingleView) {
  const geometry::TriangleMesh mesh =
      io::load_mesh(testing::ycb_mesh_path("003_cracker_box"));  // needs ../shared/ycb
  const geometry::PointCloud model = geometry::sample_surface(mesh, 2048, 1);
  const ModelIndex index(model.points);
  double bias[2] = {0.0, 0.0};
  const int views = 6;
  for (int v = 0; v < views; ++v) {
    const Eigen::Isometry3d T_truth =
        geometry::pose_from_xyz_rpy({0.0, 0.0, 0.6}, 0.5 * v, 0.3 + 0.2 * v, 1.0 * v);
    const geometry::PointCloud scene = testing::single_view(mesh, T_truth);
    for (int d = 0; d < 2; ++d) {
      IcpConfig config;
      config.direction = d == 0 ? CorrespondenceDirection::scene_to_model
                                : CorrespondenceDirection::model_to_scene;
      const IcpResult r = icp(index, scene, T_truth, config);
      bias[d] += metrics::translation_error(r.T_scene_model, T_truth) / views;
    }
  }
  RecordProperty("scene_to_model_bias_mm", std::to_string(bias[0] * 1e3));
  RecordProperty("model_to_scene_bias_mm", std::to_string(bias[1] * 1e3));
  EXPECT_LT(bias[0], 0.001);
  EXPECT_GT(bias[1], 3.0 * bias[0]);
}

TEST(Icp, ExactCopyConvergesToTheTruth) {
  const geometry::PointCloud model = geometry::sample_surface(cracker_box(), 2048, 1);
  const Eigen::Isometry3d T_truth = geometry::pose_from_xyz_rpy({0.1, 0.0, 0.5}, 0.2, 0.3, -0.4);
  const geometry::PointCloud scene = transformed(model, T_truth);
  IcpConfig config;
  config.voxel_size = 0.0;
  const IcpResult r =
      icp(ModelIndex(model.points), scene,
          T_truth * geometry::pose_from_axis_angle({0, 1, 0}, 0.1, {0.01, 0, 0}), config);
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.status, IcpStatus::converged);
  EXPECT_LT(metrics::rotation_error(r.T_scene_model, T_truth), 1e-5);
  EXPECT_LT(metrics::translation_error(r.T_scene_model, T_truth), 1e-6);
  EXPECT_EQ(r.inliers, scene.size());
  // Not 0: about 2 % of nearest-point answers are a neighbour (see ModelIndex).
  EXPECT_LT(r.rmse, 1e-4);
  EXPECT_GT(r.time_ms, 0.0);
}

TEST(Icp, NonFinitePointsAreDroppedAndCounted) {
  const geometry::PointCloud model = geometry::sample_surface(cracker_box(), 1000, 1);
  geometry::PointCloud scene = transformed(model, Eigen::Isometry3d::Identity());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int i = 0; i < 37; ++i)
    scene.points.emplace_back(nan, 0.0, std::numeric_limits<double>::infinity());
  IcpConfig config;
  config.voxel_size = 0.0;
  const IcpResult r = icp(ModelIndex(model.points), scene, Eigen::Isometry3d::Identity(), config);
  EXPECT_EQ(r.dropped_points, 37u);
  EXPECT_EQ(r.scene_points, 1000u);
  EXPECT_TRUE(r.converged);
  EXPECT_TRUE(r.T_scene_model.matrix().allFinite());
}

TEST(Icp, FarAwayFinitePointsDoNotBreakIt) {
  const geometry::PointCloud model = geometry::sample_surface(cracker_box(), 1000, 1);
  geometry::PointCloud scene = transformed(model, Eigen::Isometry3d::Identity());
  scene.points.emplace_back(1e8, 0.0, 0.0);
  scene.points.emplace_back(0.0, -3e38, 1e30);
  for (double voxel : {0.0, 0.003}) {
    IcpConfig config;
    config.voxel_size = voxel;
    const IcpResult r = icp(ModelIndex(model.points), scene, Eigen::Isometry3d::Identity(), config);
    EXPECT_TRUE(r.converged);
    EXPECT_LT(r.T_scene_model.translation().norm(), 1e-3);
  }
}

TEST(Icp, TooFewPointsIsReportedNotThrown) {
  const geometry::PointCloud model = geometry::sample_surface(cracker_box(), 500, 1);
  const ModelIndex index(model.points);
  geometry::PointCloud scene;
  scene.points = {{0, 0, 0}, {0.01, 0, 0}, {std::nan(""), 0, 0}};
  const IcpResult r = icp(index, scene, Eigen::Isometry3d::Identity());
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.status, IcpStatus::too_few_points);
  EXPECT_EQ(r.dropped_points, 1u);
  EXPECT_TRUE(r.T_scene_model.isApprox(Eigen::Isometry3d::Identity()));
  EXPECT_EQ(icp(index, geometry::PointCloud{}, Eigen::Isometry3d::Identity()).status,
            IcpStatus::too_few_points);
}

TEST(Icp, SceneOutOfReachIsTooFewCorrespondences) {
  const geometry::PointCloud model = geometry::sample_surface(cracker_box(), 1000, 1);
  const Eigen::Isometry3d far = geometry::pose_from_xyz_rpy({1.0, 0.0, 0.0}, 0, 0, 0);
  const Eigen::Isometry3d start = geometry::pose_from_xyz_rpy({0.3, 0.1, 0.0}, 0.1, 0.0, 0.0);
  const IcpResult r = icp(ModelIndex(model.points), transformed(model, far), start);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.status, IcpStatus::too_few_correspondences);
  EXPECT_TRUE(r.T_scene_model.isApprox(start));
}

TEST(Icp, IterationCapIsMaxIterations) {
  const geometry::PointCloud model = geometry::sample_surface(cracker_box(), 1000, 1);
  const Eigen::Isometry3d T_truth = geometry::pose_from_xyz_rpy({0.0, 0.0, 0.5}, 0.0, 0.0, 0.3);
  IcpConfig config;
  config.max_iterations = 2;
  const IcpResult r = icp(ModelIndex(model.points), transformed(model, T_truth),
                          Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.5)), config);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.status, IcpStatus::max_iterations);
  EXPECT_EQ(r.iterations, 2);
}

TEST(Icp, DenseSceneIsDownsampledToTheVoxelSize) {
  const geometry::PointCloud model = geometry::sample_surface(cracker_box(), 2048, 1);
  const Eigen::Isometry3d T_truth = geometry::pose_from_xyz_rpy({0.0, 0.0, 0.6}, 0.3, 0.2, 0.1);
  const geometry::PointCloud dense =
      transformed(geometry::sample_surface(cracker_box(), 40000, 2), T_truth);
  IcpConfig config;
  config.voxel_size = 0.005;
  const IcpResult r =
      icp(ModelIndex(model.points), dense,
          T_truth * geometry::pose_from_axis_angle({1, 0, 0}, 0.1, {0, 0.01, 0}), config);
  EXPECT_TRUE(r.converged);
  EXPECT_LT(r.scene_points, 8000u);
  EXPECT_GT(r.scene_points, 2000u);
  EXPECT_LT(metrics::add_error(model.points, r.T_scene_model, T_truth), 0.001);
}

}  // namespace
}  // namespace posetriage::core::registration
