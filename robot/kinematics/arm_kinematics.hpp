#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace posetriage::robot::kinematics {

/// Joint angles of a 7-DoF arm, rad.
using JointVector = Eigen::Matrix<double, 7, 1>;

/// What inverse kinematics and motion planning need of a 7-DoF arm: the TCP pose and its
/// geometric Jacobian in the base frame, joint limits and joint speed limits.
class ArmKinematics {
 public:
  virtual ~ArmKinematics() = default;
  /// T_base_tcp for joint angles q.
  virtual Eigen::Isometry3d forward(const JointVector& q) const = 0;
  /// Geometric Jacobian of the TCP in the base frame: rows 0-2 linear, 3-5 angular velocity.
  virtual Eigen::Matrix<double, 6, 7> jacobian(const JointVector& q) const = 0;
  virtual JointVector lower() const = 0;      ///< rad
  virtual JointVector upper() const = 0;      ///< rad
  virtual JointVector max_speed() const = 0;  ///< rad/s

  /// q clamped into the limits.
  JointVector clamp(const JointVector& q) const { return q.cwiseMax(lower()).cwiseMin(upper()); }
};

}  // namespace posetriage::robot::kinematics
