#include "core/pipeline/scene_crop.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "tests/support/test_support.hpp"

namespace posetriage::core::pipeline {
namespace {

// crop_mask as it was, in two passes: count the valid mask pixels, then back-project those on
// every k-th row and column (k from the count).
geometry::PointCloud reference_crop_mask(const geometry::DepthImage& depth,
                                         const geometry::PinholeCamera& camera,
                                         const std::vector<std::uint8_t>& mask,
                                         std::size_t max_points) {
  const auto valid = [&](std::size_t i) {
    return mask[i] != 0 && depth.depth[i] > 0.0f && std::isfinite(depth.depth[i]);
  };
  std::size_t count = 0;
  for (std::size_t i = 0; i < mask.size(); ++i) count += valid(i);
  const int stride =
      max_points == 0 || count <= max_points
          ? 1
          : static_cast<int>(std::ceil(std::sqrt(static_cast<double>(count) / max_points)));
  geometry::PointCloud out;
  for (int v = 0; v < depth.height; v += stride) {
    for (int u = 0; u < depth.width; u += stride) {
      const std::size_t i = static_cast<std::size_t>(v) * depth.width + u;
      if (!valid(i)) continue;
      const double z = depth.depth[i];
      out.points.emplace_back((u - camera.cx) * z / camera.fx, (v - camera.cy) * z / camera.fy, z);
    }
  }
  return out;
}

// A 640 x 480 image with a disc-shaped mask of the given radius (pixels), depth holes, NaNs and
// zeros inside it: the one-pass crop gives the two-pass reference's points, in the same order.
TEST(CropMask, SameAsTheTwoPassReferenceAtEveryStride) {
  const geometry::PinholeCamera camera;
  geometry::DepthImage depth;
  depth.width = camera.width;
  depth.height = camera.height;
  depth.depth.assign(static_cast<std::size_t>(depth.width) * depth.height, 0.0f);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> z(0.4f, 1.2f), u01(0.0f, 1.0f);
  for (float& d : depth.depth) {
    const float r = u01(rng);
    d = r < 0.05f ? 0.0f : r < 0.07f ? std::numeric_limits<float>::quiet_NaN() : z(rng);
  }
  for (int radius : {5, 60, 200}) {
    std::vector<std::uint8_t> mask(depth.depth.size(), 0);
    for (int v = 0; v < depth.height; ++v) {
      for (int u = 0; u < depth.width; ++u) {
        mask[static_cast<std::size_t>(v) * depth.width + u] =
            (u - 300) * (u - 300) + (v - 250) * (v - 250) < radius * radius;
      }
    }
    for (std::size_t max_points : {std::size_t{0}, std::size_t{500}, std::size_t{16384}}) {
      const geometry::PointCloud got = crop_mask(depth, camera, mask, max_points);
      const geometry::PointCloud want = reference_crop_mask(depth, camera, mask, max_points);
      ASSERT_EQ(got.size(), want.size()) << "radius " << radius << " max " << max_points;
      for (std::size_t k = 0; k < got.size(); ++k) {
        EXPECT_EQ(got.points[k], want.points[k]);
      }
      if (max_points > 0) {
        EXPECT_LE(got.size(), max_points);
      }
    }
  }
  // A mask of the wrong size gives nothing.
  EXPECT_TRUE(crop_mask(depth, camera, std::vector<std::uint8_t>(10, 1)).empty());
}

}  // namespace
}  // namespace posetriage::core::pipeline

namespace posetriage::core::pipeline {
namespace {

TEST(HypothesisCrop, ReportsTheSupportPlaneItRemoved) {
  // The table frames of the test support: a box on a table whose top is world z = 0.
  const geometry::PinholeCamera camera;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const Eigen::Isometry3d T_world_cam =
        testing::looking_at(Eigen::Vector3d::Zero(), 0.7, 0.6 + 0.1 * seed, 0.5 * seed, 0.0);
    const geometry::DepthImage depth = testing::table_frame(camera, T_world_cam, seed);
    const Eigen::Isometry3d T_cam_world = T_world_cam.inverse();
    const Eigen::Vector3d centre = T_cam_world * Eigen::Vector3d(0.0, 0.0, 0.03);
    const HypothesisCrop c = crop_around_hypothesis(depth, camera, centre, 0.15, {centre});
    ASSERT_TRUE(c.plane_removed) << seed;
    // Its plane is the table: world heights, to the RANSAC threshold's order.
    for (const Eigen::Vector3d& world :
         {Eigen::Vector3d(0.1, 0.05, 0.0), Eigen::Vector3d(-0.05, 0.1, 0.0),
          Eigen::Vector3d(0.0, 0.0, 0.1)}) {
      EXPECT_NEAR(c.up_cam.dot(T_cam_world * world) + c.plane_offset, world.z(), 0.006) << seed;
    }
  }
}

}  // namespace
}  // namespace posetriage::core::pipeline
