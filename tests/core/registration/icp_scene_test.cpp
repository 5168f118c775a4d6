#include "core/registration/icp_scene.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/geometry/mesh.hpp"
#include "core/geometry/pose.hpp"
#include "core/geometry/sampling.hpp"
#include "core/registration/icp.hpp"

namespace posetriage::core::registration {
namespace {

bool lexicographic(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
}

TEST(IcpScene, KeepsEveryFinitePointWithoutDownsampling) {
  geometry::PointCloud cloud =
      geometry::sample_surface(geometry::make_box({0.1, 0.2, 0.3}), 3000, 1);
  cloud.points[10] = Eigen::Vector3d(std::numeric_limits<double>::quiet_NaN(), 0, 0);
  cloud.points[20] = Eigen::Vector3d(0, std::numeric_limits<double>::infinity(), 0);
  const IcpScene scene(cloud, 0.0);
  EXPECT_EQ(scene.dropped_points(), 2u);
  ASSERT_EQ(scene.points().size(), 2998u);
  ASSERT_EQ(scene.packed().size(), 2998u);
  EXPECT_EQ(scene.tree(), nullptr);
  // The same points, reordered.
  std::vector<Eigen::Vector3d> expected;
  for (const auto& p : cloud.points) {
    if (p.allFinite()) expected.push_back(p);
  }
  std::vector<Eigen::Vector3d> got = scene.points();
  std::sort(expected.begin(), expected.end(), lexicographic);
  std::sort(got.begin(), got.end(), lexicographic);
  EXPECT_EQ(got, expected);
  for (std::size_t i = 0; i < scene.points().size(); ++i) {
    EXPECT_NEAR((scene.packed()[i].head<3>().cast<double>() - scene.points()[i]).norm(), 0.0, 1e-6);
    EXPECT_EQ(scene.packed()[i].w(), 1.0f);
  }
}

TEST(IcpScene, ConsecutivePointsAreNeighbours) {
  // Z-order keeps consecutive points close: far closer on average than the input's random order.
  const geometry::PointCloud cloud =
      geometry::sample_surface(geometry::make_box({0.06, 0.158, 0.21}), 4000, 2);
  const IcpScene scene(cloud, 0.0);
  double input_gap = 0.0, ordered_gap = 0.0;
  for (std::size_t i = 1; i < cloud.size(); ++i) {
    input_gap += (cloud.points[i] - cloud.points[i - 1]).norm();
    ordered_gap += (scene.points()[i] - scene.points()[i - 1]).norm();
  }
  EXPECT_LT(ordered_gap, 0.2 * input_gap);
}

TEST(IcpScene, PreparedOnceGivesTheSameResultAsTheOneShotCall) {
  const geometry::TriangleMesh box = geometry::make_box({0.06, 0.158, 0.21});
  const geometry::PointCloud model = geometry::sample_surface(box, 2048, 1);
  const ModelIndex index(model.points);
  const Eigen::Isometry3d T_truth = geometry::pose_from_xyz_rpy({0.0, 0.0, 0.6}, 0.3, 0.2, 0.1);
  const geometry::PointCloud scene = transformed(geometry::sample_surface(box, 20000, 2), T_truth);
  for (auto direction :
       {CorrespondenceDirection::scene_to_model, CorrespondenceDirection::model_to_scene}) {
    IcpConfig config;
    config.direction = direction;
    const IcpScene prepared(scene, config.voxel_size,
                            direction == CorrespondenceDirection::model_to_scene);
    EXPECT_LT(prepared.points().size(), scene.size());
    const Eigen::Isometry3d start =
        T_truth * geometry::pose_from_axis_angle({1, 0, 1}, 0.2, {0.01, 0.0, 0.0});
    const IcpResult once = icp(index, scene, start, config);
    const IcpResult reused = icp(index, prepared, start, config);
    EXPECT_TRUE(once.T_scene_model.isApprox(reused.T_scene_model, 1e-12));
    EXPECT_EQ(once.iterations, reused.iterations);
    EXPECT_EQ(once.scene_points, reused.scene_points);
    EXPECT_TRUE(reused.converged);
  }
}

}  // namespace
}  // namespace posetriage::core::registration
