#pragma once

#include <optional>
#include <string>

#include "robot/grasp.hpp"
#include "robot/interfaces.hpp"
#include "robot/mujoco/grasp_validation.hpp"
#include "robot/mujoco/sim_robot.hpp"
#include "robot/remote/remote_robot.hpp"

namespace posetriage::experiments::config {

/// The `robot` section: safety limits (both backends, both ends of the wire) and how to reach a
/// robot server.
struct RobotSettings {
  robot::SafetyLimits safety;
  robot::mujoco::ExternalArm
      arm;  ///< `robot.arm`: an arm from an MJCF file (mjcf empty: the built-in one)
  /// `robot.hand.max_opening`: m between the built-in hand's jaws fully open (the Panda hand's
  /// 0.08; wider for a hand like a 2F-140). The grasp planner takes it, or `robot.arm.max_opening`
  /// with an external arm; on the remote backend it must be the real gripper's.
  double hand_opening = robot::mujoco::kPandaMaxOpening;
  robot::RemoteConfig remote;  ///< its `safety` is a copy of the one above
  /// `robot.task`: what to pick where, for a backend that cannot build scenes (a real robot
  /// behind the robot server answers `prepare` with UNSUPPORTED): the object, its region on the
  /// table and the initial hypothesis. Unset: the backend must build the scene.
  std::optional<robot::SceneInfo> task;
  /// `robot.grasps`: a mesh object's grasps are validated in physics with this hand before the
  /// first pick (`validate`), and the sets kept in `cache_dir` (relative to the working
  /// directory; empty: in memory, computed again by every process).
  bool validate_grasps = true;
  std::string grasp_cache_dir;
};

class YamlReader;
/// Reads `robot.safety`, `robot.arm` and `robot.remote`; throws core::InputError naming the key.
void read_robot_section(YamlReader r, RobotSettings& settings);

/// The simulated arm's settings under these limits.
robot::mujoco::SimRobotConfig sim_robot_config(const RobotSettings& settings);

/// How grasps are planned and executed for this robot: the widest grasp follows its hand.
robot::GraspConfig grasp_config(const RobotSettings& settings);

/// How this robot's grasp sets are validated (its cache folder included).
robot::mujoco::GraspValidationConfig grasp_validation_config(const RobotSettings& settings);

/// The section as YAML text (indented under `robot:`).
std::string to_yaml(const RobotSettings& settings);

}  // namespace posetriage::experiments::config
