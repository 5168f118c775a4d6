#include "core/geometry/point_cloud.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/geometry/pose.hpp"

namespace posetriage::core::geometry {
namespace {

TEST(PointCloud, TransformThenInverseIsIdentity) {
  PointCloud cloud;
  for (int i = 0; i < 50; ++i) {
    cloud.points.emplace_back(0.01 * i, -0.02 * i, 0.5 + 0.001 * i * i);
    cloud.normals.push_back(Eigen::Vector3d(i, 1.0, -2.0).normalized());
  }
  const Eigen::Isometry3d T_b_a = pose_from_xyz_rpy({0.1, -0.2, 0.3}, 0.4, -0.5, 2.0);
  const PointCloud back = transformed(transformed(cloud, T_b_a), T_b_a.inverse());
  ASSERT_EQ(back.size(), cloud.size());
  ASSERT_TRUE(back.has_normals());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    EXPECT_LT((back.points[i] - cloud.points[i]).norm(), 1e-12);
    EXPECT_LT((back.normals[i] - cloud.normals[i]).norm(), 1e-12);
  }
}

TEST(PointCloud, DropNonFiniteKeepsOrderAndNormals) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  PointCloud cloud;
  cloud.points = {{1, 0, 0}, {nan, 0, 0}, {2, 0, 0}, {0, inf, 0}, {3, 0, 0}, {0, 0, -inf}};
  for (std::size_t i = 0; i < cloud.points.size(); ++i) cloud.normals.emplace_back(0, 0, i);
  EXPECT_EQ(drop_non_finite(cloud), 3u);
  ASSERT_EQ(cloud.size(), 3u);
  EXPECT_EQ(cloud.points[0].x(), 1.0);
  EXPECT_EQ(cloud.points[1].x(), 2.0);
  EXPECT_EQ(cloud.points[2].x(), 3.0);
  EXPECT_EQ(cloud.normals[1].z(), 2.0);
  EXPECT_EQ(cloud.normals[2].z(), 4.0);
}

TEST(PointCloud, CentroidAndBounds) {
  const std::vector<Eigen::Vector3d> points = {{0, 0, 0}, {2, 0, 0}, {0, 4, -2}, {2, 4, 6}};
  EXPECT_TRUE(centroid(points).isApprox(Eigen::Vector3d(1, 2, 1)));
  const Eigen::AlignedBox3d box = bounds(points);
  EXPECT_TRUE(box.min().isApprox(Eigen::Vector3d(0, 0, -2)));
  EXPECT_TRUE(box.max().isApprox(Eigen::Vector3d(2, 4, 6)));
  EXPECT_TRUE(centroid({}).isZero());
}

}  // namespace
}  // namespace posetriage::core::geometry
