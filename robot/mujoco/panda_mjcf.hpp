#pragma once

#include <Eigen/Geometry>
#include <string>

#include "robot/kinematics/panda.hpp"

namespace posetriage::robot::mujoco {

inline constexpr double kPandaMaxOpening = 0.08;  ///< m, the Panda hand's jaws fully open

/// Where the simulated arm stands and what its wrist camera is like.
struct PandaMount {
  Eigen::Isometry3d T_world_base = Eigen::Isometry3d::Identity();
  double wrist_camera_fovy = 58.0;  ///< degrees, vertical (a RealSense D405-like wrist camera)
  double finger_friction = 1.5;     ///< sliding friction of the finger pads
  double max_opening = kPandaMaxOpening;  ///< m between the pads fully open
};

/// MJCF pieces of a Panda-like arm built from primitive geoms (no model files): nested bodies
/// whose frames follow PandaKinematics' modified DH table exactly, hinge joints with the Panda's
/// limits, capsule links, a parallel-jaw hand (two slide fingers, 0 to mount.max_opening / 2 each)
/// turned -45 deg on the flange, the TCP site between the fingertips and an eye-in-hand camera.
/// Joints are driven by position actuators, fingers by force (motor) actuators in newtons.
struct PandaMjcf {
  std::string bodies;     ///< for <worldbody>
  std::string actuators;  ///< for <actuator>
};
PandaMjcf panda_mjcf(const PandaMount& mount, const kinematics::PandaKinematics& kinematics);
/// The same arm as a whole <mujoco> document: a template for an external arm file
/// (SimRobotConfig::external).
std::string panda_mjcf_document(const PandaMount& mount);

/// Names of the arm's elements in the MJCF.
std::string panda_joint_name(int joint);  ///< joint 0-6: "panda_joint1" .. "panda_joint7"
inline constexpr const char* kPandaTcpSite = "panda_tcp";
inline constexpr const char* kPandaWristCamera = "panda_wrist_camera";
inline constexpr const char* kPandaLeftFinger = "panda_finger_left";
inline constexpr const char* kPandaRightFinger = "panda_finger_right";
inline constexpr double kPandaMaxGripForce = 70.0;  ///< N

}  // namespace posetriage::robot::mujoco
