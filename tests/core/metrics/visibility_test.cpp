// The free-space test: a box's model at its true pose agrees with the box's depth image in front
// of a wall; moved sideways, the camera sees the wall through part of it; an occluder in front
// counts as occlusion, not as seen through; holes and points out of view are not counted.

#include "core/metrics/visibility.hpp"

#include <gtest/gtest.h>

#include "core/geometry/depth_raster.hpp"
#include "core/geometry/mesh.hpp"
#include "core/geometry/pose.hpp"
#include "core/geometry/sampling.hpp"

namespace posetriage::core::metrics {
namespace {

struct BoxScene {
  geometry::PinholeCamera camera;
  geometry::TriangleMesh mesh = geometry::make_box(Eigen::Vector3d(0.06, 0.16, 0.21));
  std::vector<Eigen::Vector3d> model = geometry::sample_surface(mesh, 2048, 1).points;
  Eigen::Isometry3d truth = geometry::pose_from_xyz_rpy({0.02, -0.01, 0.6}, 0.3, 0.4, 0.2);
  geometry::DepthImage depth;

  explicit BoxScene(double wall = 1.0) {
    depth = geometry::render_depth(mesh, truth, camera);
    for (float& z : depth.depth) {
      if (!(z > 0.0f)) z = static_cast<float>(wall);
    }
  }
};

TEST(Visibility, TheTruePoseIsNotSeenThroughAndAMovedOneIs) {
  const BoxScene s;
  const Visibility at_truth = visibility(s.model, s.truth, s.depth, s.camera, 0.01);
  EXPECT_EQ(at_truth.measured, s.model.size());  // all in view, all over a measurement
  EXPECT_LT(at_truth.seen_through_fraction(), 0.01);
  // About half the box faces away: those points lie behind its near side, which the box itself
  // hides; its near side is not occluded.
  EXPECT_GT(at_truth.occluded, s.model.size() / 4);
  EXPECT_GT(at_truth.near_side, s.model.size() / 4);
  EXPECT_LT(at_truth.occluded_fraction(), 0.05);
  for (const double shift : {0.02, 0.04, 0.08}) {
    Eigen::Isometry3d moved = s.truth;
    moved.translation().x() += shift;  // sideways, across the view
    const double f = visibility(s.model, moved, s.depth, s.camera, 0.01).seen_through_fraction();
    EXPECT_GT(f, shift * 2.0) << shift;  // a box 6-21 cm wide: a growing part over the wall
  }
  Eigen::Isometry3d nearer = s.truth;
  nearer.translation().z() -= 0.05;  // towards the camera: where it saw through to the box
  EXPECT_GT(visibility(s.model, nearer, s.depth, s.camera, 0.01).seen_through_fraction(), 0.3);
  Eigen::Isometry3d farther = s.truth;
  farther.translation().z() += 0.05;  // behind the measured surface: hidden by it, not seen through
  const Visibility hidden = visibility(s.model, farther, s.depth, s.camera, 0.01);
  EXPECT_LT(hidden.seen_through_fraction(), 0.01);
  EXPECT_GT(hidden.occluded, s.model.size() / 2);
}

TEST(Visibility, AnOccluderInFrontIsOcclusionNotFreeSpace) {
  BoxScene s;
  // A board at 0.4 m over the left half of the image.
  for (int v = 0; v < s.depth.height; ++v) {
    for (int u = 0; u < s.depth.width / 2 + 20; ++u)
      s.depth.depth[static_cast<std::size_t>(v) * s.depth.width + u] = 0.4f;
  }
  const Visibility v = visibility(s.model, s.truth, s.depth, s.camera, 0.01);
  EXPECT_LT(v.seen_through_fraction(), 0.01);
  EXPECT_GT(v.occluded, s.model.size() / 2);
  EXPECT_GT(v.occluded_fraction(), 0.3);  // the board hides part of the near side
  EXPECT_LT(v.occluded_fraction(), 0.9);
}

TEST(Visibility, HolesAndPointsOutOfViewAreNotCounted) {
  BoxScene s;
  for (float& z : s.depth.depth) z = 0.0f;  // no measurement anywhere
  Visibility v = visibility(s.model, s.truth, s.depth, s.camera, 0.01);
  EXPECT_EQ(v.measured, 0u);
  EXPECT_EQ(v.seen_through_fraction(), 0.0);
  const BoxScene wall;
  Eigen::Isometry3d behind = wall.truth;
  behind.translation().z() = -0.6;  // behind the camera
  EXPECT_EQ(visibility(wall.model, behind, wall.depth, wall.camera, 0.01).measured, 0u);
  Eigen::Isometry3d aside = wall.truth;
  aside.translation().x() = 2.0;  // out of the image
  EXPECT_EQ(visibility(wall.model, aside, wall.depth, wall.camera, 0.01).measured, 0u);
  EXPECT_EQ(visibility(wall.model, wall.truth, geometry::DepthImage{}, wall.camera, 0.01).measured,
            0u);
}

}  // namespace
}  // namespace posetriage::core::metrics
