#pragma once

// Grasps validated in physics, as ACRONYM and Dex-Net label theirs, but robust to the pose
// estimator's error: every candidate is executed on the simulated arm from the object's true
// resting pose (approach, close, lift, hold, shake) and again planned from poses a few
// millimetres and degrees off it; only those that hold the object from the true pose are kept,
// ranked by the fraction of all trials they held it in. A set is computed once per (collision
// file contents, hand, validation settings) and kept on disk.

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "robot/grasp.hpp"
#include "robot/mujoco/sim_robot.hpp"
#include "scenes/object_spec.hpp"

namespace posetriage::robot::mujoco {

/// How grasp candidates are validated.
struct GraspValidationConfig {
  int candidates = 12;  ///< planned candidates executed from each resting pose, best first
  int enough = 6;       ///< per resting pose, stop once this many grasps held in every trial
  /// Drops the resting poses come from: the object's file orientation, then turned a quarter
  /// about x, back, a quarter about y, back, and a half turn about x (at most 6). Drops that come
  /// to rest within `distinct_rest` of an earlier one (the table normal in the object frame) are
  /// one resting pose; each distinct one has its own candidates executed.
  int rest_drops = 6;
  double distinct_rest = 15.0 * M_PI / 180.0;  ///< rad
  /// Offset trials per candidate that held from the true pose: the grasp planned from the true
  /// pose moved `offset_translation` on the table plane (direction k / trials of a turn) and
  /// turned `offset_rotation` about a horizontal axis perpendicular to that direction.
  int offset_trials = 2;
  double offset_translation = 0.004;            ///< m
  double offset_rotation = 2.0 * M_PI / 180.0;  ///< rad
  double shake = 0.02;                          ///< m, GraspConfig::shake of the trials
  double settle = 1.0;                          ///< s the dropped object gets to come to rest
  std::string cache_dir;  ///< folder of validated sets ("" keeps them in memory only)
};

/// A validated grasp set.
struct GraspSet {
  std::vector<Grasp> grasps;  ///< held from the true pose, most robust first (Grasp::robustness)
  /// Sampled grasps no trial executed (robustness 0): the planner's fallback behind `grasps` for
  /// a resting pose the validation did not see. Sampled grasps that failed are in neither.
  std::vector<Grasp> untested;
  int candidates = 0;                   ///< sampled grasps of the object
  int rests = 0;                        ///< distinct resting poses validated (0 when loaded)
  int executed = 0;                     ///< physics trials run (0 when loaded)
  std::map<std::string, int> outcomes;  ///< of the trials, by to_string(GraspOutcome)
  double seconds = 0.0;                 ///< wall time to compute it (0 when loaded)
  bool loaded = false;                  ///< read from the cache folder
  std::string file;                     ///< its cache file ("" without a cache folder)
};

/// The validated grasps of mesh object `object` for this hand (grasping.max_opening) and arm:
/// from `config.cache_dir` if a set with the same key is there, else computed (and written
/// there). The object is dropped from 5 mm at the table centre in each drop orientation and
/// settles; at each distinct resting pose the sampled grasps that approach from above are tried.
/// Deterministic: the same inputs give the same set. Throws core::InputError naming the object if
/// its meshes cannot be read or the cache file cannot be written.
GraspSet validated_grasps(const scenes::ObjectSpec& object, const GraspConfig& grasping,
                          const SimRobotConfig& robot, const GraspValidationConfig& config = {});

/// What the planner ranks for an object with this set: the validated grasps, then the untested.
std::vector<Grasp> planner_grasps(const GraspSet& set);

/// The pose offsets of the robustness trials, applied as T_world_estimate = offset(k) * T_world.
/// `centre` is the object's position: the turn is about it.
Eigen::Isometry3d validation_offset(const GraspValidationConfig& config, int k,
                                    const Eigen::Vector3d& centre);

}  // namespace posetriage::robot::mujoco
