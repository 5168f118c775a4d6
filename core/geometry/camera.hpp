#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/geometry/point_cloud.hpp"

namespace posetriage::core::geometry {

/// Pinhole intrinsics in the OpenCV convention (x right, y down, z forward), pixels.
struct PinholeCamera {
  int width = 640;
  int height = 480;
  double fx = 525.0;
  double fy = 525.0;
  double cx = 319.5;
  double cy = 239.5;

  Eigen::Matrix3d K() const {
    Eigen::Matrix3d k;
    k << fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0;
    return k;
  }
};

/// A metric depth image, row-major, metres; 0 means no measurement.
struct DepthImage {
  int width = 0;
  int height = 0;
  std::vector<float> depth;

  float at(int u, int v) const { return depth[static_cast<std::size_t>(v) * width + u]; }
};

/// Points (camera frame) of every valid pixel, taking every `stride`-th row and column.
PointCloud back_project(const DepthImage& image, const PinholeCamera& camera, int stride = 1);

}  // namespace posetriage::core::geometry
