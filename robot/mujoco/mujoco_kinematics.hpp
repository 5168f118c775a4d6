#pragma once

#include <array>
#include <memory>

#include "robot/kinematics/arm_kinematics.hpp"

struct mjModel_;
struct mjData_;

namespace posetriage::robot::mujoco {

/// The kinematics of a 7-DoF arm inside a MuJoCo model, from MuJoCo itself: forward kinematics
/// of its own scratch data and the site Jacobian (mj_jacSite), both relative to the arm's base
/// body; joint limits from the model. For arms loaded from an external MJCF file. Not thread-safe
/// (one scratch mjData).
class MujocoKinematics : public kinematics::ArmKinematics {
 public:
  /// `joints`: the 7 hinge joints, base to flange; `tcp_site`, `base_body`: ids in `model`.
  /// `max_speed`: rad/s per joint (MuJoCo models carry none).
  MujocoKinematics(const mjModel_* model, const std::array<int, 7>& joints, int tcp_site,
                   int base_body, const kinematics::JointVector& max_speed);
  ~MujocoKinematics() override;

  Eigen::Isometry3d forward(const kinematics::JointVector& q) const override;
  Eigen::Matrix<double, 6, 7> jacobian(const kinematics::JointVector& q) const override;
  kinematics::JointVector lower() const override { return lower_; }
  kinematics::JointVector upper() const override { return upper_; }
  kinematics::JointVector max_speed() const override { return max_speed_; }

  /// Where the base body stands in the world (fixed).
  const Eigen::Isometry3d& T_world_base() const { return T_world_base_; }

 private:
  void pose(const kinematics::JointVector& q) const;  // forward kinematics of the scratch data at q

  const mjModel_* model_;
  mjData_* data_;
  std::array<int, 7> qpos_, dof_;
  int site_, base_;
  kinematics::JointVector lower_, upper_, max_speed_;
  Eigen::Isometry3d T_world_base_ = Eigen::Isometry3d::Identity();
};

}  // namespace posetriage::robot::mujoco
