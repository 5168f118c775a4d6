#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <string>

#include "core/error_case.hpp"
#include "sim/artifacts.hpp"
#include "sim/world.hpp"

namespace posetriage::sim {

/// The error cases, with their fixed labels on disk (defined in core, where the mitigations
/// use them too).
using core::error_case_from_string;
using core::ErrorCase;
using core::to_string;

/// How each error case is injected.
struct ErrorCaseConfig {
  double nominal_translation = 0.01;       ///< m, at most this far off for none / noise / occlusion
  double nominal_rotation = 0.1745;        ///< rad (10 deg), at most this turned
  double bad_init_translation_min = 0.15;  ///< m
  double bad_init_translation_max = 0.30;  ///< m
  double bad_init_rotation_min = 1.571;    ///< rad (90 deg)
  double bad_init_rotation_max = 3.1416;   ///< rad (180 deg)
  double visible_min = 0.15;               ///< occlusion: smallest visible fraction of the target
  double visible_max = 0.60;               ///< occlusion: largest visible fraction of the target
  int occlusion_attempts = 40;             ///< occluder placements tried before giving up
  ReflectiveConfig noise;                  ///< the noise case's structural artifacts
};

/// Checks the configuration; throws core::InputError("cases.<key>", ...).
void validate(const ErrorCaseConfig& config);

/// The initial pose hypothesis T_cam_object_init for the true pose: a small offset for every
/// case but bad_init, which is offset far (translation and rotation in the configured ranges).
Eigen::Isometry3d initial_hypothesis(ErrorCase error_case, const Eigen::Isometry3d& T_cam_object,
                                     const ErrorCaseConfig& config, std::uint64_t seed);

/// The target's footprint radius (half the diagonal of its extent in the table plane) and the
/// height of its top above the table, m.
struct TargetBounds {
  double radius = 0.0;
  double top = 0.0;
};
TargetBounds target_bounds(const SimWorld& world, int target_id);

/// Stands occluder `occluder_id` on the table between the target and the camera (a board
/// `width` wide, tall enough to hide the target's top from the camera) and slides it sideways
/// until the target's visible fraction lands in [visible_min, visible_max]. Returns the fraction
/// reached; throws core::InputError("cases.visible_min", ...) if no placement within
/// occlusion_attempts does.
double place_occluder(SimWorld& world, int target_id, int occluder_id, double width,
                      const ErrorCaseConfig& config, std::uint64_t seed);

}  // namespace posetriage::sim
