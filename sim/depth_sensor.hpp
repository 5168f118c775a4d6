#pragma once

#include <Eigen/Geometry>
#include <cstdint>

#include "core/geometry/camera.hpp"

namespace posetriage::sim {

/// The parametric depth sensor: composable stages applied in this order to an ideal depth
/// image, each enabled on its own and drawing from its own seeded generator.
struct DepthSensorConfig {
  bool lateral_noise = true;  ///< sigma_L = 0.8 + 0.035 theta / (pi/2 - theta) px (Nguyen 2012)
  bool axial_noise =
      true;  ///< sigma_z = 0.0012 + 0.0019 (z - 0.4)^2 + 0.0001/sqrt(z) theta^2/(pi/2 - theta)^2 m
  bool quantization = true;         ///< stereo disparity d = f b / z rounded to `subpixel`
  double subpixel = 0.125;          ///< px, disparity resolution
  double baseline = 0.05;           ///< m, stereo baseline used by quantisation
  bool flying_pixels = true;        ///< mixed depths at depth discontinuities
  double discontinuity = 0.02;      ///< m, neighbour depth jump that counts as an edge
  double flying_probability = 0.5;  ///< chance an edge pixel takes a mixed depth
  bool dropout = true;              ///< missing depth: grazing angles, stereo shadow, range
  double dropout_base = 0.002;      ///< chance of a missing pixel anywhere
  double dropout_angle = 1.15;      ///< rad, incidence angle where angular dropout starts
  double dropout_grazing = 0.9;     ///< chance of a missing pixel at 90 degrees incidence
  bool stereo_shadow = true;        ///< drop what the projector cannot see (needs its depth image)
  double shadow_tolerance = 0.01;   ///< m, depth slack of the shadow test
  double min_range = 0.2;           ///< m, nearer is missing
  double max_range = 3.0;           ///< m, farther is missing
};

/// Checks the configuration; throws core::InputError("sensor.<key>", ...) naming the bad key.
void validate(const DepthSensorConfig& config);

/// Incidence angle (rad) of every pixel: between the viewing ray and the surface normal
/// estimated from the depth image (central differences, one-sided at borders and depth edges);
/// NaN where no normal can be estimated, and the angle-dependent terms are then left out.
std::vector<float> incidence_angles(const core::geometry::DepthImage& depth,
                                    const core::geometry::PinholeCamera& camera);

/// The cosines of the same angles, NaN where there are none (no arc cosine taken).
std::vector<float> incidence_cosines(const core::geometry::DepthImage& depth,
                                     const core::geometry::PinholeCamera& camera);

/// Applies the sensor to ideal depth. `projector_depth` (ideal depth seen from the projector,
/// same intrinsics, pose T_cam_projector) is needed for the stereo shadow; pass null to skip it.
core::geometry::DepthImage apply_depth_sensor(const core::geometry::DepthImage& ideal,
                                              const core::geometry::PinholeCamera& camera,
                                              const core::geometry::DepthImage* projector_depth,
                                              const Eigen::Isometry3d& T_cam_projector,
                                              const DepthSensorConfig& config, std::uint64_t seed);

/// The axial noise formula (m) at depth z (m) and incidence angle theta (rad).
double axial_sigma(double z, double theta);
/// The lateral noise formula (px) at incidence angle theta (rad).
double lateral_sigma(double theta);

}  // namespace posetriage::sim
