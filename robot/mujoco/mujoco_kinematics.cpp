#include "robot/mujoco/mujoco_kinematics.hpp"

#include <mujoco/mujoco.h>

#include <vector>

#include "core/error.hpp"

namespace posetriage::robot::mujoco {

namespace {

Eigen::Isometry3d pose_of(const mjtNum* pos, const mjtNum* mat) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Map<const Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>>(mat);
  T.translation() = Eigen::Map<const Eigen::Vector3d>(pos);
  return T;
}

}  // namespace

MujocoKinematics::MujocoKinematics(const mjModel* model, const std::array<int, 7>& joints,
                                   int tcp_site, int base_body,
                                   const kinematics::JointVector& max_speed)
    : model_(model),
      data_(mj_makeData(model)),
      site_(tcp_site),
      base_(base_body),
      max_speed_(max_speed) {
  for (int i = 0; i < 7; ++i) {
    const int j = joints[static_cast<std::size_t>(i)];
    if (model->jnt_type[j] != mjJNT_HINGE) {
      throw core::InputError("robot.arm.joints",
                             "joint " + std::to_string(i + 1) + " is not a hinge");
    }
    qpos_[static_cast<std::size_t>(i)] = model->jnt_qposadr[j];
    dof_[static_cast<std::size_t>(i)] = model->jnt_dofadr[j];
    const bool limited = model->jnt_limited[j] != 0;
    lower_[i] = limited ? model->jnt_range[2 * j] : -M_PI;
    upper_[i] = limited ? model->jnt_range[2 * j + 1] : M_PI;
  }
  mj_kinematics(model_, data_);
  T_world_base_ = pose_of(data_->xpos + 3 * base_, data_->xmat + 9 * base_);
}

MujocoKinematics::~MujocoKinematics() { mj_deleteData(data_); }

void MujocoKinematics::pose(const kinematics::JointVector& q) const {
  for (int i = 0; i < 7; ++i) data_->qpos[qpos_[static_cast<std::size_t>(i)]] = q[i];
  mj_kinematics(model_, data_);
}

Eigen::Isometry3d MujocoKinematics::forward(const kinematics::JointVector& q) const {
  pose(q);
  return T_world_base_.inverse() *
         pose_of(data_->site_xpos + 3 * site_, data_->site_xmat + 9 * site_);
}

Eigen::Matrix<double, 6, 7> MujocoKinematics::jacobian(const kinematics::JointVector& q) const {
  pose(q);
  mj_comPos(model_, data_);
  std::vector<mjtNum> jp(3 * static_cast<std::size_t>(model_->nv)), jr(jp.size());
  mj_jacSite(model_, data_, jp.data(), jr.data(), site_);
  // World-frame columns of the arm's dofs, turned into the base frame.
  const Eigen::Matrix3d R = T_world_base_.linear().transpose();
  Eigen::Matrix<double, 6, 7> J;
  for (int i = 0; i < 7; ++i) {
    const int c = dof_[static_cast<std::size_t>(i)];
    const Eigen::Vector3d v(jp[c], jp[model_->nv + c], jp[2 * model_->nv + c]);
    const Eigen::Vector3d w(jr[c], jr[model_->nv + c], jr[2 * model_->nv + c]);
    J.block<3, 1>(0, i) = R * v;
    J.block<3, 1>(3, i) = R * w;
  }
  return J;
}

}  // namespace posetriage::robot::mujoco
