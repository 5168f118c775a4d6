#pragma once

// The workspace crop of a pick: the points of a captured cloud inside a vertical cylinder over
// the target's footprint, before target_cloud() (core/pipeline/features.hpp) cleans and
// resamples them. The
// simulator cuts its training samples with it and the live loop its captures, real or simulated.

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "core/geometry/camera.hpp"
#include "core/geometry/point_cloud.hpp"

namespace posetriage::core::geometry {

/// A vertical cylinder in the world frame (z up, the table at z = 0): the target's footprint
/// with a margin, from just above the table to above the target's top.
struct CropRegion {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  ///< m, world x and y of the axis
  double radius = 0.0;                               ///< m
  double z_min = 0.0, z_max = 0.0;                   ///< m, world heights, exclusive bounds
};

/// The points (camera frame) of `cloud` (camera frame) that lie strictly inside `region`, in
/// their order.
PointCloud crop_to_region(const PointCloud& cloud, const Eigen::Isometry3d& T_world_cam,
                          const CropRegion& region);

/// A region crop of a depth image: the points and, for each, its pixel (v * width + u).
struct DepthCrop {
  PointCloud cloud;                  ///< camera frame, in pixel order
  std::vector<std::uint32_t> pixel;  ///< one per point
};

/// The same points as crop_to_region(back_project(depth, camera), ...), in the same order and
/// with the same coordinates, but only the pixels of the rectangle that the region's bounding
/// box projects into are back-projected and tested (the whole image when the box reaches behind
/// the camera's plane). `depth` must match `camera`'s size.
DepthCrop crop_depth_to_region(const DepthImage& depth, const PinholeCamera& camera,
                               const Eigen::Isometry3d& T_world_cam, const CropRegion& region);

}  // namespace posetriage::core::geometry
