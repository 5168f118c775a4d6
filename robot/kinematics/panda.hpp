#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>

#include "robot/kinematics/arm_kinematics.hpp"

namespace posetriage::robot::kinematics {

/// The Franka Panda's kinematics (modified Denavit-Hartenberg, Craig's convention: each link is
/// RotX(alpha) TransX(a) RotZ(q) TransZ(d)), its joint limits, and the tool centre point of a
/// parallel-jaw hand mounted on the flange.
struct PandaKinematics : ArmKinematics {
  /// (a, d, alpha) of joints 1-7, m and rad (Franka's published table).
  static constexpr std::array<std::array<double, 3>, 7> kDh{{{0.0, 0.333, 0.0},
                                                             {0.0, 0.0, -M_PI / 2},
                                                             {0.0, 0.316, M_PI / 2},
                                                             {0.0825, 0.0, M_PI / 2},
                                                             {-0.0825, 0.384, -M_PI / 2},
                                                             {0.0, 0.0, M_PI / 2},
                                                             {0.088, 0.0, M_PI / 2}}};
  static constexpr double kFlange = 0.107;  ///< m, flange along joint 7's z
  static constexpr std::array<double, 7> kLower{-2.8973, -1.7628, -2.8973, -3.0718,
                                                -2.8973, -0.0175, -2.8973};
  static constexpr std::array<double, 7> kUpper{2.8973, 1.7628, 2.8973, -0.0698,
                                                2.8973, 3.7525, 2.8973};
  /// rad/s, Franka's joint speed limits.
  static constexpr std::array<double, 7> kMaxSpeed{2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61};

  /// Flange to TCP: the hand turned -45 deg about the flange axis, the TCP `tcp_offset` beyond
  /// the flange, between the fingertips.
  double tcp_offset = 0.1034;  ///< m

  /// Pose of the base to the TCP for joint angles q (T_base_tcp).
  Eigen::Isometry3d forward(const JointVector& q) const override;
  /// The frames of joints 1-7 and the TCP (T_base_joint_i), for Jacobians and drawing.
  std::array<Eigen::Isometry3d, 8> frames(const JointVector& q) const;
  /// Geometric Jacobian of the TCP in the base frame: rows 0-2 linear, 3-5 angular velocity.
  Eigen::Matrix<double, 6, 7> jacobian(const JointVector& q) const override;
  JointVector lower() const override { return Eigen::Map<const JointVector>(kLower.data()); }
  JointVector upper() const override { return Eigen::Map<const JointVector>(kUpper.data()); }
  JointVector max_speed() const override { return Eigen::Map<const JointVector>(kMaxSpeed.data()); }

  static bool within_limits(const JointVector& q, double margin = 0.0);
  /// The middle of every joint's range.
  static JointVector neutral();
};

/// How inverse kinematics searches.
struct IkConfig {
  double position_tolerance = 0.001;    ///< m, success when the TCP is this close...
  double rotation_tolerance = 0.01745;  ///< rad (1 deg), ...and turned at most this
  int max_iterations = 200;             ///< damped least-squares steps per start
  int restarts = 8;                     ///< random starts after the given seed fails
  double damping = 0.05;                ///< lambda of the damped least squares
  double max_step = 0.2;                ///< rad, largest joint change per step
  std::uint64_t seed = 1;               ///< random restarts draw from this
};

enum class IkStatus { reached, unreachable };

/// Result of one inverse-kinematics query.
struct IkResult {
  IkStatus status = IkStatus::unreachable;
  JointVector q = JointVector::Zero();  ///< the best solution found (within the joint limits)
  double position_error = 0.0;          ///< m, at q
  double rotation_error = 0.0;          ///< rad, at q
  int iterations = 0;                   ///< total steps over all starts
};

/// Joint angles that put the TCP at T_base_tcp: damped least squares on the geometric Jacobian,
/// steps clamped to the joint limits, from `q_start` and then from random starts. A target
/// outside the arm's reach comes back as IkStatus::unreachable with the closest pose found.
IkResult solve_ik(const ArmKinematics& arm, const Eigen::Isometry3d& T_base_tcp,
                  const JointVector& q_start, const IkConfig& config = {});

}  // namespace posetriage::robot::kinematics
