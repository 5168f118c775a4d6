#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace posetriage::core::geometry {

/// Pose from a translation (m) and roll, pitch, yaw (rad; R = Rz(yaw) Ry(pitch) Rx(roll)).
Eigen::Isometry3d pose_from_xyz_rpy(const Eigen::Vector3d& translation, double roll, double pitch,
                                    double yaw);

/// Pose from a translation (m) and a unit quaternion given as x, y, z, w.
Eigen::Isometry3d pose_from_translation_quaternion(const Eigen::Vector3d& translation,
                                                   const Eigen::Vector4d& q_xyzw);

/// Pose rotating by `angle` (rad) about `axis` (any non-zero length) and then translating.
Eigen::Isometry3d pose_from_axis_angle(const Eigen::Vector3d& axis, double angle,
                                       const Eigen::Vector3d& translation);

/// Roll, pitch, yaw (rad) of a rotation, inverse of pose_from_xyz_rpy's convention.
Eigen::Vector3d rpy_from_rotation(const Eigen::Matrix3d& R);

/// True if R^T R = I and det R = +1 within `tolerance` (max abs entry deviation).
bool is_rotation(const Eigen::Matrix3d& R, double tolerance = 1e-6);

/// Geodesic angle (rad, in [0, pi]) of the relative rotation R_a^T R_b.
double rotation_angle_between(const Eigen::Matrix3d& R_a, const Eigen::Matrix3d& R_b);

/// Rotation angle (rad) and translation length (m) of T_a^{-1} T_b.
struct PoseDelta {
  double angle = 0.0;        ///< rad
  double translation = 0.0;  ///< m
};
PoseDelta pose_delta(const Eigen::Isometry3d& T_a, const Eigen::Isometry3d& T_b);

}  // namespace posetriage::core::geometry
