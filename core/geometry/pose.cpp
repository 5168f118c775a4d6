#include "core/geometry/pose.hpp"

#include <algorithm>
#include <cmath>

namespace posetriage::core::geometry {

Eigen::Isometry3d pose_from_xyz_rpy(const Eigen::Vector3d& translation, double roll, double pitch,
                                    double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = translation;
  return T;
}

Eigen::Isometry3d pose_from_translation_quaternion(const Eigen::Vector3d& translation,
                                                   const Eigen::Vector4d& q_xyzw) {
  const Eigen::Quaterniond q(q_xyzw[3], q_xyzw[0], q_xyzw[1], q_xyzw[2]);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = q.normalized().toRotationMatrix();
  T.translation() = translation;
  return T;
}

Eigen::Isometry3d pose_from_axis_angle(const Eigen::Vector3d& axis, double angle,
                                       const Eigen::Vector3d& translation) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  T.translation() = translation;
  return T;
}

Eigen::Vector3d rpy_from_rotation(const Eigen::Matrix3d& R) {
  // R = Rz(yaw) Ry(pitch) Rx(roll): pitch from R(2,0), the rest from the first column / last row.
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  return {roll, pitch, yaw};
}

bool is_rotation(const Eigen::Matrix3d& R, double tolerance) {
  if (!R.allFinite()) return false;
  const double orthogonality =
      (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  return orthogonality <= tolerance && std::abs(R.determinant() - 1.0) <= tolerance;
}

double rotation_angle_between(const Eigen::Matrix3d& R_a, const Eigen::Matrix3d& R_b) {
  // Through the quaternion, which stays precise near zero where acos of the trace does not.
  const Eigen::Quaterniond q(Eigen::Matrix3d(R_a.transpose() * R_b));
  return 2.0 * std::atan2(q.vec().norm(), std::abs(q.w()));
}

PoseDelta pose_delta(const Eigen::Isometry3d& T_a, const Eigen::Isometry3d& T_b) {
  const Eigen::Isometry3d delta = T_a.inverse() * T_b;
  return {rotation_angle_between(Eigen::Matrix3d::Identity(), delta.linear()),
          delta.translation().norm()};
}

}  // namespace posetriage::core::geometry
