#pragma once

#include <Eigen/Geometry>
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "robot/interfaces.hpp"
#include "robot/kinematics/panda.hpp"
#include "robot/mujoco/panda_mjcf.hpp"
#include "scenes/scene_spec.hpp"
#include "sim/sample.hpp"
#include "sim/world.hpp"

namespace posetriage::robot::mujoco {

/// A simulated sample's scene for the arm: its objects at the poses they settled in, without the
/// occluder boards (they have no contacts).
scenes::SceneSpec settled_scene(const sim::Sample& sample);

/// An arm from an MJCF file instead of the built-in one. The file is a <mujoco> document included
/// into the scene (with every file of its folder, for meshes) that holds a 7-joint arm with
/// position servos, two slide fingers driven by force actuators (newtons, positive closes), a pad
/// geom on each finger, a TCP site between the fingertips (z along the approach, y along the
/// closing direction) and a wrist camera, named below; where it stands is up to the file. Its
/// kinematics for IK come from MuJoCo (MujocoKinematics). The defaults are the built-in arm's
/// names, so `panda_mjcf_document()` written to a file loads as it is.
struct ExternalArm {
  std::string mjcf;  ///< path; empty: the built-in arm
  std::array<std::string, 7> joints{"panda_joint1", "panda_joint2", "panda_joint3", "panda_joint4",
                                    "panda_joint5", "panda_joint6", "panda_joint7"};
  std::array<std::string, 7> servos{
      "panda_joint1_servo", "panda_joint2_servo", "panda_joint3_servo", "panda_joint4_servo",
      "panda_joint5_servo", "panda_joint6_servo", "panda_joint7_servo"};
  std::array<std::string, 2> fingers{"panda_finger_left_joint", "panda_finger_right_joint"};
  std::array<std::string, 2> finger_motors{"panda_finger_left_force", "panda_finger_right_force"};
  std::array<std::string, 2> pads{"panda_finger_left_pad", "panda_finger_right_pad"};
  std::string tcp_site = kPandaTcpSite;
  std::string wrist_camera = kPandaWristCamera;
  std::string base_body = "panda_base";
  kinematics::JointVector ready =
      (kinematics::JointVector() << 0.0, -M_PI / 4, 0.0, -3 * M_PI / 4, 0.0, M_PI / 2, M_PI / 4)
          .finished();
  kinematics::JointVector max_speed = kinematics::PandaKinematics{}.max_speed();  ///< rad/s
  double max_opening = kPandaMaxOpening;                                          ///< m
};

/// Settings of the simulated robot.
struct SimRobotConfig {
  PandaMount mount = [] {
    PandaMount m;
    m.T_world_base.translation() =
        Eigen::Vector3d(-0.5, 0.0, 0.0);  // beside the table's short edge
    return m;
  }();
  double control_period = 0.01;      ///< s between servo set-points along a straight line
  double settle_after_motion = 0.3;  ///< s the servos get to converge at the end of a motion
  double gripper_time = 0.6;         ///< s an open or close takes
  kinematics::IkConfig ik;
  SafetyLimits safety;
  ExternalArm external;  ///< used when external.mjcf names a file
};

/// The MuJoCo backend: the scene with the Panda-like arm added, its servos driven along
/// IK-planned straight lines (gravity compensated, as the real arm's controller does), force-
/// controlled fingers and the wrist camera. Arm, Gripper and the wrist Sensor in one object.
class SimRobot : public Arm, public Gripper, public Sensor, public Truth {
 public:
  /// Builds the scene with the arm in its ready pose and lets objects settle for `settle` s.
  SimRobot(scenes::SceneSpec spec, const SimRobotConfig& config = {}, double settle = 1.0);

  MotionResult move_to(const Eigen::Isometry3d& T_world_ee, const MotionLimits& limits) override;
  ArmState state() const override;
  GraspState open() override;
  GraspState close(double force) override;

  /// Holds the current set-points for `seconds` of simulated time.
  void hold(double seconds) override;
  /// True if a finger pad touches the body of object `object_id` (anything, for a negative id).
  bool fingers_touch(int object_id) const override;
  /// Throws core::InputError for an id that names no object of the scene (see has_object).
  Eigen::Isometry3d T_world_object(int object_id) const override;
  /// True if `object_id` is one of the scene's placed objects (occluder boards are not objects).
  bool has_object(int object_id) const override;
  /// The wrist camera's image (ideal depth, RGB, labels), with the reflective patches of
  /// set_reflective on the object they belong to.
  Frame capture_wrist(int width, int height);
  /// Makes object `object_id` reflective in every wrist capture from now on: `surface` displaces
  /// its depth along the wrist camera's rays (holes and outliers drawn anew per capture, by its
  /// number). An empty surface turns it off. Throws core::InputError for an unknown object.
  void set_reflective(int object_id, sim::ReflectiveSurface surface);
  /// Sensor: the wrist camera at 640 x 480.
  Frame capture() override { return capture_wrist(640, 480); }

  sim::SimWorld& world() { return *world_; }
  const kinematics::ArmKinematics& kinematics() const { return *kinematics_; }
  const Eigen::Isometry3d& T_world_base() const { return T_world_base_; }

 private:
  void step(double seconds);
  /// After each step: which bodies a pad touches (touch_age_).
  void note_pad_contacts();
  static constexpr int kTouchSteps = 10;  ///< a touch counts this many steps (20 ms)
  /// "" or a description of the first arm-world contact; `where` gets its point (world).
  std::string arm_contact(Eigen::Vector3d* where = nullptr) const;
  kinematics::JointVector joints() const;
  double jaw_width() const;

  SimRobotConfig config_;
  std::unique_ptr<sim::SimWorld> world_;
  std::unique_ptr<kinematics::ArmKinematics> kinematics_;
  Eigen::Isometry3d T_world_base_ = Eigen::Isometry3d::Identity();
  std::string wrist_camera_;
  sim::ReflectiveSurface reflective_;
  int reflective_id_ = -1;
  std::uint64_t wrist_captures_ = 0;
  double max_opening_ = kPandaMaxOpening;
  int qpos_[7], dof_[7], servo_[7], finger_qpos_[2], finger_motor_[2], pad_geom_[2];
  std::vector<bool> arm_geom_;  // geoms of the arm's bodies (base and every descendant)
  // Steps since a pad last touched each body (index nbody: anything), counted in step().
  std::vector<int> touch_age_;
  kinematics::JointVector set_point_;
  double finger_force_ = -10.0;  // N per finger, negative opens
};

}  // namespace posetriage::robot::mujoco
