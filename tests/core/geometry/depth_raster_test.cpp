#include "core/geometry/depth_raster.hpp"

#include <gtest/gtest.h>

#include "core/geometry/pose.hpp"

namespace posetriage::core::geometry {
namespace {

TEST(DepthRaster, BoxFaceIsAPlaneAtItsDistance) {
  // A 0.2 m cube 1 m in front of the camera, face-on: its front face is at z = 0.9 m.
  const TriangleMesh cube = make_box({0.2, 0.2, 0.2});
  const PinholeCamera camera;
  const Eigen::Isometry3d T_cam_box = pose_from_xyz_rpy({0, 0, 1.0}, 0, 0, 0);
  const DepthImage depth = render_depth(cube, T_cam_box, camera);
  // The face spans 0.2 / 0.9 * fx = 116.7 pixels round the principal point.
  int filled = 0;
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const float z = depth.at(u, v);
      const bool inside = std::abs(u - camera.cx) < 57.0 && std::abs(v - camera.cy) < 57.0;
      const bool outside = std::abs(u - camera.cx) > 60.0 || std::abs(v - camera.cy) > 60.0;
      if (inside) {
        EXPECT_NEAR(z, 0.9, 1e-5) << u << "," << v;
      }
      if (outside) {
        EXPECT_EQ(z, 0.0f) << u << "," << v;
      }
      filled += z > 0.0f;
    }
  }
  EXPECT_NEAR(filled, (0.2 / 0.9 * camera.fx) * (0.2 / 0.9 * camera.fy), 600);
}

TEST(DepthRaster, BackProjectionLandsOnTheVisibleSurface) {
  const TriangleMesh cube = make_box({0.1, 0.1, 0.1});
  const PinholeCamera camera;
  const Eigen::Isometry3d T_cam_box = pose_from_xyz_rpy({0.02, -0.01, 0.7}, 0.5, 0.6, 0.2);
  const PointCloud view = back_project(render_depth(cube, T_cam_box, camera), camera);
  ASSERT_GT(view.size(), 2000u);
  // In the box frame every point is on the surface: max |coordinate| = half the edge.
  // and on a face whose outward normal looks towards the camera (a convex object shows only
  // those).
  for (const auto& p_cam : view.points) {
    const Eigen::Vector3d p = T_cam_box.inverse() * p_cam;
    int axis;
    EXPECT_NEAR(p.cwiseAbs().maxCoeff(&axis), 0.05, 1e-5);
    const Eigen::Vector3d n_cam =
        T_cam_box.linear() * (Eigen::Vector3d::Unit(axis) * (p[axis] > 0 ? 1 : -1));
    EXPECT_LT(n_cam.dot(p_cam), 1e-9);
  }
}

}  // namespace
}  // namespace posetriage::core::geometry
