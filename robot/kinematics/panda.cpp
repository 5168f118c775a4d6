#include "robot/kinematics/panda.hpp"

#include <algorithm>
#include <cmath>
#include <random>

namespace posetriage::robot::kinematics {

namespace {

// One modified-DH link: RotX(alpha) TransX(a) RotZ(q) TransZ(d).
Eigen::Isometry3d link(double a, double d, double alpha, double q) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.rotate(Eigen::AngleAxisd(alpha, Eigen::Vector3d::UnitX()));
  T.translate(Eigen::Vector3d(a, 0.0, 0.0));
  T.rotate(Eigen::AngleAxisd(q, Eigen::Vector3d::UnitZ()));
  T.translate(Eigen::Vector3d(0.0, 0.0, d));
  return T;
}

// Rotation error as an axis-angle vector (base frame) turning R into R_target.
Eigen::Vector3d rotation_error(const Eigen::Matrix3d& R_target, const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R_target * R.transpose());
  return aa.angle() * aa.axis();
}

}  // namespace

std::array<Eigen::Isometry3d, 8> PandaKinematics::frames(const JointVector& q) const {
  std::array<Eigen::Isometry3d, 8> T;
  Eigen::Isometry3d current = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 7; ++i) {
    current = current * link(kDh[i][0], kDh[i][1], kDh[i][2], q[i]);
    T[i] = current;
  }
  // Flange, the hand's -45 deg mounting, and the TCP between the fingertips.
  Eigen::Isometry3d flange_tcp = Eigen::Isometry3d::Identity();
  flange_tcp.translate(Eigen::Vector3d(0.0, 0.0, kFlange + tcp_offset));
  flange_tcp.rotate(Eigen::AngleAxisd(-M_PI / 4, Eigen::Vector3d::UnitZ()));
  T[7] = current * flange_tcp;
  return T;
}

Eigen::Isometry3d PandaKinematics::forward(const JointVector& q) const { return frames(q)[7]; }

Eigen::Matrix<double, 6, 7> PandaKinematics::jacobian(const JointVector& q) const {
  const std::array<Eigen::Isometry3d, 8> T = frames(q);
  const Eigen::Vector3d tcp = T[7].translation();
  Eigen::Matrix<double, 6, 7> J;
  for (int i = 0; i < 7; ++i) {
    // Joint i turns about the z axis of its own frame.
    const Eigen::Vector3d axis = T[i].linear().col(2);
    J.block<3, 1>(0, i) = axis.cross(tcp - T[i].translation());
    J.block<3, 1>(3, i) = axis;
  }
  return J;
}

bool PandaKinematics::within_limits(const JointVector& q, double margin) {
  for (int i = 0; i < 7; ++i) {
    if (!(q[i] >= kLower[i] - margin && q[i] <= kUpper[i] + margin)) return false;
  }
  return true;
}

JointVector PandaKinematics::neutral() {
  JointVector q;
  for (int i = 0; i < 7; ++i) q[i] = 0.5 * (kLower[i] + kUpper[i]);
  return q;
}

IkResult solve_ik(const ArmKinematics& arm, const Eigen::Isometry3d& T_base_tcp,
                  const JointVector& q_start, const IkConfig& config) {
  IkResult best;
  best.position_error = best.rotation_error = std::numeric_limits<double>::infinity();
  std::mt19937_64 rng(config.seed);
  const auto score = [](double p, double r) { return p + 0.1 * r; };  // 1 cm ~ 0.1 rad
  const JointVector lower = arm.lower(), upper = arm.upper();
  for (int start = 0; start <= config.restarts; ++start) {
    JointVector q;
    if (start == 0) {
      q = arm.clamp(q_start);
    } else {
      for (int i = 0; i < 7; ++i) {
        std::uniform_real_distribution<double> u(lower[i], upper[i]);
        q[i] = u(rng);
      }
    }
    for (int it = 0; it < config.max_iterations; ++it) {
      ++best.iterations;
      const Eigen::Isometry3d T = arm.forward(q);
      Eigen::Matrix<double, 6, 1> e;
      e.head<3>() = T_base_tcp.translation() - T.translation();
      e.tail<3>() = rotation_error(T_base_tcp.linear(), T.linear());
      const double p = e.head<3>().norm(), r = e.tail<3>().norm();
      if (score(p, r) < score(best.position_error, best.rotation_error)) {
        best.q = q, best.position_error = p, best.rotation_error = r;
      }
      if (p <= config.position_tolerance && r <= config.rotation_tolerance) {
        best.status = IkStatus::reached;
        best.q = q, best.position_error = p,
        best.rotation_error = r;  // this iterate, within tolerance
        return best;
      }
      // Damped least squares: dq = J^T (J J^T + lambda^2 I)^-1 e, capped per step.
      const Eigen::Matrix<double, 6, 7> J = arm.jacobian(q);
      const Eigen::Matrix<double, 6, 6> A =
          J * J.transpose() +
          config.damping * config.damping * Eigen::Matrix<double, 6, 6>::Identity();
      JointVector dq = J.transpose() * A.ldlt().solve(e);
      const double largest = dq.cwiseAbs().maxCoeff();
      if (largest > config.max_step) dq *= config.max_step / largest;
      q = (q + dq).cwiseMax(lower).cwiseMin(upper);
    }
  }
  return best;
}

}  // namespace posetriage::robot::kinematics
