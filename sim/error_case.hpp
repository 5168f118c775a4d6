#pragma once

#include <Eigen/Geometry>
#include <array>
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

/// How far an error case's initial hypothesis starts from the truth: turned about the object's
/// centre by an angle drawn uniformly in [rotation_min, rotation_max] about a random axis, and
/// moved by a distance drawn uniformly in [translation_min, translation_max] in a random
/// direction.
struct HypothesisOffset {
  double translation_min = 0.0, translation_max = 0.0;  ///< m
  double rotation_min = 0.0, rotation_max = 0.0;        ///< rad, <= pi
};

/// The hypothesis offsets of the default protocol, per case (none, noise, bad_init, occlusion):
/// none, noise and occlusion start 3-5 cm and 20-35 deg off, far enough that grasping at the
/// hypothesis itself mostly fails, yet inside ICP's basin on clean data; bad_init 15-30 cm and
/// 90-180 deg off, beyond it (docs/benchmark.md has the measurements they were chosen on).
std::array<HypothesisOffset, 4> default_hypothesis_offsets();
/// The near protocol (the paper's setup: objects placed near fixed hypotheses): none, noise and
/// occlusion at most 1 cm and 10 deg off; bad_init as in the default.
std::array<HypothesisOffset, 4> near_hypothesis_offsets();

/// How each error case is injected.
struct ErrorCaseConfig {
  /// The initial hypothesis's offset per case, indexed by ErrorCase.
  std::array<HypothesisOffset, 4> hypothesis = default_hypothesis_offsets();
  double visible_min = 0.15;    ///< occlusion: smallest visible fraction of the target
  double visible_max = 0.60;    ///< occlusion: largest visible fraction of the target
  int occlusion_attempts = 40;  ///< occluder placements tried before giving up
  ReflectiveConfig noise;       ///< the noise case's structural artifacts
};

/// Checks the configuration; throws core::InputError("cases.<key>", ...).
void validate(const ErrorCaseConfig& config);

/// The initial pose hypothesis T_cam_object_init for the true pose: the truth moved by an offset
/// drawn from the case's configured ranges (config.hypothesis), reproducibly by `seed`.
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
