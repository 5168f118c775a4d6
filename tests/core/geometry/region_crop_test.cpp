#include "core/geometry/region_crop.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/geometry/pose.hpp"
#include "tests/support/test_support.hpp"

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

// Cut in the image, the crop is crop_to_region of the whole frame back-projected: the same
// points to the last bit, in the same order, each with its pixel. Over camera poses, regions
// round the box and beside it, regions partly or wholly outside the image or behind the camera,
// and frames with holes, speckle, NaN and +Inf pixels.
TEST(RegionCrop, CutInTheImageEqualsTheCropOfTheWholeFrame) {
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const PinholeCamera camera;
  int empty = 0, partial = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const Eigen::Isometry3d T_world_cam =
        testing::looking_at({0.0, 0.0, 0.05}, 0.45 + 0.45 * unit(rng), 0.7 * unit(rng),
                            6.3 * unit(rng), 6.3 * unit(rng));
    const DepthImage depth = testing::table_frame(camera, T_world_cam, 100 + trial);
    CropRegion region;
    region.centre = {0.3 * (unit(rng) - 0.5), 0.3 * (unit(rng) - 0.5)};
    region.radius = 0.02 + 0.12 * unit(rng);
    region.z_min = 0.005;
    region.z_max = 0.05 + 0.25 * unit(rng);
    if (trial % 10 == 7) region.centre = {3.0, 0.0};  // far outside the image
    if (trial % 10 == 8) region.z_max = 5.0;          // reaches behind the camera's plane
    if (trial % 10 == 9) region.radius = 0.0;         // empty
    const PointCloud whole = back_project(depth, camera);
    const PointCloud expected = crop_to_region(whole, T_world_cam, region);
    const DepthCrop crop = crop_depth_to_region(depth, camera, T_world_cam, region);
    ASSERT_EQ(crop.cloud.points, expected.points) << "trial " << trial;
    ASSERT_EQ(crop.pixel.size(), crop.cloud.size());
    for (std::size_t i = 0; i < crop.pixel.size(); ++i) {
      const int u = static_cast<int>(crop.pixel[i] % camera.width);
      const int v = static_cast<int>(crop.pixel[i] / camera.width);
      const double z = depth.at(u, v);
      ASSERT_EQ(crop.cloud.points[i], Eigen::Vector3d((u - camera.cx) * z / camera.fx,
                                                      (v - camera.cy) * z / camera.fy, z));
      if (i > 0) ASSERT_LT(crop.pixel[i - 1], crop.pixel[i]);
    }
    empty += expected.empty();
    partial += !expected.empty() && expected.size() < whole.size() / 2;
  }
  EXPECT_GE(partial, 30);  // most trials crop a real part of the frame
  EXPECT_GE(empty, 6);     // and the empty regions are empty
}

}  // namespace
}  // namespace posetriage::core::geometry
