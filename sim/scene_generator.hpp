#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "scenes/object_spec.hpp"
#include "scenes/scene_spec.hpp"

namespace posetriage::sim {

/// How random scenes are drawn: the target on the table at its nominal pose plus jitter,
/// distractors beside it (on the far side from the camera), the camera on a spherical band
/// looking at the target.
struct SceneGeneratorConfig {
  std::string target = "cracker_box";    ///< catalog name of the target object
  std::vector<std::string> distractors;  ///< catalog names drawn from for distractors
  int distractor_count = 0;              ///< distractors per scene
  double position_jitter = 0.03;      ///< m, uniform +- on the table plane around the nominal pose
  double yaw_jitter = 0.5;            ///< rad, uniform +- about the vertical
  double camera_distance_min = 0.55;  ///< m, camera to target
  double camera_distance_max = 0.75;  ///< m
  double camera_elevation_min = 0.6;  ///< rad above the table plane
  double camera_elevation_max = 1.0;  ///< rad
  double fovy = 45.0;                 ///< degrees
  int width = 640;                    ///< pixels
  int height = 480;                   ///< pixels
  double baseline = 0.05;             ///< m, camera to projector
};

/// The nominal (expected) target pose: upright at the table centre, resting on its base. This is
/// the initial hypothesis a user of the method would start ICP from.
Eigen::Isometry3d nominal_target_pose(const scenes::ObjectSpec& target);

/// A camera pose (OpenCV convention) at `eye` looking at `target`, image y pointing down.
Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target);

/// Draws scene `index` of a run seeded with `seed`; the same pair gives the same scene.
/// Throws core::InputError for an unknown object name.
scenes::SceneSpec generate_scene(const scenes::ObjectCatalog& catalog,
                                 const SceneGeneratorConfig& config, std::uint64_t seed,
                                 std::uint64_t index);

/// A generator seeded from (run seed, sample index, stream): every random choice of one sample
/// draws from its own stream, so adding a stage does not change the others.
std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t index, std::uint64_t stream);

}  // namespace posetriage::sim
