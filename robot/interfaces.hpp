#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "core/geometry/camera.hpp"
#include "robot/kinematics/panda.hpp"

namespace posetriage::robot {

/// One camera image as a Sensor delivers it.
struct Frame {
  core::DepthImage depth;                  ///< metres, 0 = no measurement
  std::vector<std::uint8_t> rgb;           ///< optional, 3 bytes per pixel
  std::vector<std::int32_t> segmentation;  ///< optional (simulation only): object id per pixel
  core::PinholeCamera K;
  Eigen::Isometry3d T_world_cam = Eigen::Isometry3d::Identity();  ///< OpenCV convention
  double stamp = 0.0;                      ///< s, the backend's clock
};

/// A depth camera (the wrist camera or a fixed scene camera).
class Sensor {
 public:
  virtual ~Sensor() = default;
  virtual Frame capture() = 0;
};

/// Limits of one Cartesian motion.
struct MotionLimits {
  double max_linear_speed = 0.25;   ///< m/s of the TCP
  double max_angular_speed = 1.0;   ///< rad/s of the TCP
  bool stop_on_contact = true;      ///< any contact of the arm or hand with the world stops the motion
};

/// What an arm may be asked to do at all; checked before a command leaves and again where it
/// is executed.
struct SafetyLimits {
  Eigen::AlignedBox3d workspace{Eigen::Vector3d(-0.45, -0.45, 0.0), Eigen::Vector3d(0.45, 0.45, 0.7)};  ///< m, TCP, world
  double max_linear_speed = 0.5;   ///< m/s
  double max_angular_speed = 2.0;  ///< rad/s
};

/// Empty if the target and limits are acceptable, else why not (finite values, the workspace
/// box, the speed limits).
std::string safety_violation(const Eigen::Isometry3d& T_world_ee, const struct MotionLimits& limits,
                             const SafetyLimits& safety);

enum class MotionStatus { reached, unreachable, collision, refused };
std::string to_string(MotionStatus status);

/// What a motion did.
struct MotionResult {
  MotionStatus status = MotionStatus::refused;
  std::string message;                                             ///< why, for people
  Eigen::Isometry3d T_world_ee = Eigen::Isometry3d::Identity();   ///< TCP where the motion ended
  double duration = 0.0;                                           ///< s of (simulated) time
};

/// Joint angles and TCP pose now.
struct ArmState {
  JointVector q = JointVector::Zero();
  Eigen::Isometry3d T_world_ee = Eigen::Isometry3d::Identity();
};

/// An arm moving its TCP in straight lines.
class Arm {
 public:
  virtual ~Arm() = default;
  virtual MotionResult move_to(const Eigen::Isometry3d& T_world_ee, const MotionLimits& limits) = 0;
  virtual ArmState state() const = 0;
};

/// Opening and contact of a parallel-jaw gripper.
struct GraspState {
  double width = 0.0;       ///< m between the fingers
  bool in_contact = false;  ///< a finger touches something
};

class Gripper {
 public:
  virtual ~Gripper() = default;
  virtual GraspState open() = 0;
  /// Closes with `force` newtons (at most the gripper's limit).
  virtual GraspState close(double force) = 0;
};

}  // namespace posetriage::robot
