#pragma once

// The target's points in a recorded depth image, before target_cloud() resamples them: the pixels
// of a mask, or the points around a pose hypothesis with the supporting plane removed and the
// connected component the hypothesis overlaps kept.

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "core/geometry/camera.hpp"
#include "core/geometry/point_cloud.hpp"

namespace posetriage::core::pipeline {

/// How the points around a hypothesis are cut out.
struct HypothesisCropConfig {
  double radius_scale = 1.25;       ///< sphere radius: this times half the model's diameter
  double plane_threshold = 0.006;   ///< m: a point this close to the support plane belongs to it
  int plane_iterations = 200;       ///< RANSAC draws for the support plane
  double min_plane_fraction = 0.1;  ///< a plane with fewer of the sphere's points is not removed
  double above_plane = 0.005;  ///< m: the hypothesis centre must lie this far on the camera side
  double cluster_gap = 0.01;   ///< m: points this close join one connected component
  std::uint64_t seed = 1;      ///< RANSAC draws
  /// More points than this in the sphere: every k-th pixel row and column only (k as small as
  /// keeps them under it). The target cloud keeps 2,048 of them (farthest points) anyway; a
  /// close object would otherwise cost the crop tens of milliseconds.
  std::size_t max_points = 16384;
};

/// What the hypothesis crop found.
struct HypothesisCrop {
  geometry::PointCloud cloud;                          ///< camera frame, m
  std::size_t sphere_points = 0;                       ///< valid points inside the sphere
  bool plane_removed = false;                          ///< a support plane was found and removed
  Eigen::Vector3d up_cam = Eigen::Vector3d(0, -1, 0);  ///< the plane normal towards the camera
                                                       ///< (the camera's up if no plane)
  double plane_offset = 0.0;   ///< the plane is up_cam . p + plane_offset = 0 (if removed)
  std::size_t components = 0;  ///< connected components left after the plane
  bool overlapped = false;     ///< the kept component touches the placed model
};

/// Back-projects the pixels where `mask` (width x height, non-zero = target) has a depth; above
/// `max_points` pixels, every k-th pixel row and column as in HypothesisCropConfig.
geometry::PointCloud crop_mask(const geometry::DepthImage& depth,
                               const geometry::PinholeCamera& camera,
                               const std::vector<std::uint8_t>& mask,
                               std::size_t max_points = 16384);

/// The points of `depth` within `radius` (m) of `centre` (camera frame), less the support plane
/// (the largest plane that the centre lies above, seen from the camera), reduced to the connected
/// component with the most points near `placed_model` (the model cloud placed by the hypothesis,
/// camera frame), or the one nearest `centre` if none touches it.
HypothesisCrop crop_around_hypothesis(const geometry::DepthImage& depth,
                                      const geometry::PinholeCamera& camera,
                                      const Eigen::Vector3d& centre, double radius,
                                      const std::vector<Eigen::Vector3d>& placed_model,
                                      const HypothesisCropConfig& config = {});

}  // namespace posetriage::core::pipeline
