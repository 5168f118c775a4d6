#include "core/geometry/region_crop.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/geometry/pose.hpp"

namespace posetriage::core::geometry {
namespace {

// Over random camera poses and clouds around the cylinder: exactly the points strictly inside
// it (world frame), in their order, returned in the camera frame.
TEST(RegionCrop, KeepsExactlyThePointsInsideTheCylinderInOrder) {
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Isometry3d T_world_cam = pose_from_xyz_rpy(
        {0.3 * u(rng), 0.3 * u(rng), 0.6 + 0.2 * u(rng)}, 3 * u(rng), 3 * u(rng), 3 * u(rng));
    CropRegion region;
    region.centre = {0.1 * u(rng), 0.1 * u(rng)};
    region.radius = 0.05 + 0.1 * std::abs(u(rng));
    region.z_min = 0.005;
    region.z_max = 0.1 + 0.2 * std::abs(u(rng));
    PointCloud cloud;
    std::vector<Eigen::Vector3d> expected;
    for (int k = 0; k < 3000; ++k) {
      const Eigen::Vector3d world(region.centre.x() + 1.5 * region.radius * u(rng),
                                  region.centre.y() + 1.5 * region.radius * u(rng),
                                  region.z_max * (0.5 + 0.7 * u(rng)));
      const Eigen::Vector3d cam = T_world_cam.inverse() * world;
      cloud.points.push_back(cam);
      const Eigen::Vector3d w = T_world_cam * cam;
      if (w.z() > region.z_min && w.z() < region.z_max &&
          std::hypot(w.x() - region.centre.x(), w.y() - region.centre.y()) < region.radius) {
        expected.push_back(cam);
      }
    }
    const PointCloud cropped = crop_to_region(cloud, T_world_cam, region);
    ASSERT_EQ(cropped.points, expected) << "trial " << trial;
    EXPECT_GT(expected.size(), 300u);
    EXPECT_LT(expected.size(), 2700u);
  }
}

}  // namespace
}  // namespace posetriage::core::geometry
