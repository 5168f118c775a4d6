#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/geometry/camera.hpp"
#include "robot/kinematics/panda.hpp"

namespace posetriage::robot {

/// One camera image as a Sensor delivers it.
struct Frame {
  core::geometry::DepthImage depth;        ///< metres, 0 = no measurement
  std::vector<std::uint8_t> rgb;           ///< optional, 3 bytes per pixel
  std::vector<std::int32_t> segmentation;  ///< optional (simulation only): object id per pixel
  /// Optional organised cloud, camera frame, 3 floats per pixel (NaN where depth is 0): for
  /// sensors that deliver points rather than depth along the ray (and the simulated sensor,
  /// whose noise case displaces points sideways).
  std::vector<float> xyz;
  core::geometry::PinholeCamera K;
  Eigen::Isometry3d T_world_cam = Eigen::Isometry3d::Identity();  ///< OpenCV convention
  double stamp = 0.0;                                             ///< s, the backend's clock
};

/// The frame's points (camera frame) in pixel order: its organised cloud where it has one, else
/// the depth back-projected through K.
core::geometry::PointCloud frame_points(const Frame& frame);

/// A depth camera (the wrist camera or a fixed scene camera).
class Sensor {
 public:
  virtual ~Sensor() = default;
  virtual Frame capture() = 0;
};

/// Limits of one Cartesian motion.
struct MotionLimits {
  double max_linear_speed = 0.25;  ///< m/s of the TCP
  double max_angular_speed = 1.0;  ///< rad/s of the TCP
  bool stop_on_contact = true;  ///< any contact of the arm or hand with the world stops the motion
  /// Check and plan only: the result says whether the motion would be reached (or why not),
  /// with the planned duration; nothing moves.
  bool plan_only = false;
};

/// What an arm may be asked to do at all; checked before a command leaves and again where it
/// is executed.
struct SafetyLimits {
  Eigen::AlignedBox3d workspace{Eigen::Vector3d(-0.45, -0.45, 0.0),
                                Eigen::Vector3d(0.45, 0.45, 0.7)};  ///< m, TCP, world
  double max_linear_speed = 0.5;                                    ///< m/s
  double max_angular_speed = 2.0;                                   ///< rad/s
  double max_grip_force = 70.0;  ///< N (the Panda hand's continuous force)
};

/// The hard physical bounds of a Franka Panda with its hand: no SafetyLimits may exceed them, so
/// a config can only tighten them (checked where limits enter: the config reader, RobotServer,
/// RemoteRobot).
struct HardLimits {
  static constexpr double max_linear_speed =
      1.7;  ///< m/s, the Panda's Cartesian translational limit
  static constexpr double max_angular_speed = 2.5;  ///< rad/s, its Cartesian rotational limit
  static constexpr double max_grip_force = 70.0;    ///< N, the hand's continuous force (140 N peak)
  /// m, the largest |x|, |y|, |z| of a workspace corner (world frame): the Panda reaches 0.855 m
  /// from its base, which stands within about 0.6 m of the world origin (the simulated one at 0.5
  /// m).
  static constexpr double max_workspace_extent = 1.5;
};

/// A safety limit out of its range: the key under `robot.safety` and why.
struct LimitProblem {
  std::string key;  ///< e.g. "max_grip_force"
  std::string
      message;  ///< e.g. "must lie in (0, 70] N (the Panda hand's continuous force), got 1e+09"
};

/// Unset if `safety` is finite, positive, an ordered box, and within HardLimits; else the first
/// problem.
std::optional<LimitProblem> check_safety_limits(const SafetyLimits& safety);

/// Empty if the target and limits are acceptable, else why not (finite values, the workspace
/// box, the speed limits).
std::string safety_violation(const Eigen::Isometry3d& T_world_ee, const struct MotionLimits& limits,
                             const SafetyLimits& safety);

enum class MotionStatus { reached, unreachable, collision, refused };
std::string to_string(MotionStatus status);

/// What a motion did.
struct MotionResult {
  MotionStatus status = MotionStatus::refused;
  std::string message;                                           ///< why, for people
  Eigen::Isometry3d T_world_ee = Eigen::Isometry3d::Identity();  ///< TCP where the motion ended
  double duration = 0.0;                                         ///< s of (simulated) time
  /// collision: where the arm or hand touched the world, in the TCP frame at the stop, when the
  /// backend knows (a simulation's contact, a real arm's estimate from its wrench); else unset.
  std::optional<Eigen::Vector3d> contact_tcp;
};

/// Joint angles and TCP pose now.
struct ArmState {
  kinematics::JointVector q = kinematics::JointVector::Zero();
  Eigen::Isometry3d T_world_ee = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_world_base = Eigen::Isometry3d::Identity();  ///< where the arm is mounted
};

/// An arm moving its TCP in straight lines.
class Arm {
 public:
  virtual ~Arm() = default;
  virtual MotionResult move_to(const Eigen::Isometry3d& T_world_ee, const MotionLimits& limits) = 0;
  virtual ArmState state() const = 0;
  /// Keeps the current set-point for `seconds` (a real arm holds position while time passes).
  virtual void hold(double seconds) = 0;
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

/// Ground truth a simulation knows and a real robot does not; grasp checks use it where present.
class Truth {
 public:
  virtual ~Truth() = default;
  /// World pose of object `object_id` now.
  virtual Eigen::Isometry3d T_world_object(int object_id) const = 0;
  /// True if a finger pad touches object `object_id` (anything, for a negative id). A simulation
  /// may count a touch of the last few milliseconds: a held object's contacts can flicker.
  virtual bool fingers_touch(int object_id) const = 0;
  /// True if `object_id` names an object of the scene: the ids T_world_object accepts (a
  /// request from the network is checked against this first).
  virtual bool has_object(int object_id) const = 0;
};

/// What a simulation backend is asked to build (a hardware backend has its scene in front of it).
struct SceneRequest {
  std::string object;               ///< catalog name of the target; empty: the backend's default
  std::string error_case = "none";  ///< none, noise, bad_init or occlusion
  std::uint64_t seed = 1;
};

/// The task a backend sets: which object to pick, where to look for it, where to start.
struct SceneInfo {
  std::string object;  ///< catalog name of the target
  int object_id = 1;   ///< its id in segmentation images and Truth queries
  /// Where the target stands: a vertical cylinder (world frame) over its footprint with a margin.
  Eigen::Vector2d region_centre = Eigen::Vector2d::Zero();
  double region_radius = 0.0;
  double region_z_min = 0.0, region_z_max = 0.0;
  Eigen::Isometry3d T_world_object_init =
      Eigen::Isometry3d::Identity();  ///< the initial hypothesis
  bool has_truth = false;             ///< simulation only:
  Eigen::Isometry3d T_world_object_truth = Eigen::Isometry3d::Identity();  ///< the settled pose
};

/// A robot as the pipeline sees it: cameras, arm, gripper, and (simulation) ground truth.
/// Backends: sim (MuJoCo, in process) and remote (a robot server over the network).
class Robot {
 public:
  virtual ~Robot() = default;
  /// Sets up the scene of `request` (simulation) and says what to pick. Throws core::InputError
  /// for a bad request and UnsupportedError where the backend cannot build scenes.
  virtual SceneInfo prepare(const SceneRequest& request) = 0;
  virtual Sensor& wrist_camera() = 0;
  /// The fixed camera looking at the table; nullptr if the robot has none.
  virtual Sensor* scene_camera() = 0;
  virtual Arm& arm() = 0;
  virtual Gripper& gripper() = 0;
  /// nullptr on hardware.
  virtual const Truth* truth() const = 0;
};

/// A call a backend does not offer (e.g. building scenes on a real robot).
class UnsupportedError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace posetriage::robot
