// Panda kinematics: known poses, the Jacobian against finite differences, and IK over random
// reachable and unreachable targets.

#include "robot/kinematics/panda.hpp"

#include <gtest/gtest.h>

#include <random>

namespace posetriage::robot {
namespace {

kinematics::JointVector random_joints(std::mt19937_64& rng, double margin) {
  kinematics::JointVector q;
  for (int i = 0; i < 7; ++i) {
    std::uniform_real_distribution<double> u(kinematics::PandaKinematics::kLower[i] + margin,
                                             kinematics::PandaKinematics::kUpper[i] - margin);
    q[i] = u(rng);
  }
  return q;
}

TEST(PandaKinematics, KnownAnswerAtZeroAndReadyPose) {
  kinematics::PandaKinematics arm;
  // All joints at zero: the arm stands straight up with the elbow offsets: flange at
  // x = 0.0825 - 0.0825 + 0.088 = 0.088, z = 0.333 + 0.316 + 0.384 - 0.107 - tcp (pointing down).
  const Eigen::Isometry3d T = arm.forward(kinematics::JointVector::Zero());
  EXPECT_NEAR(T.translation().x(), 0.088, 1e-9);
  EXPECT_NEAR(T.translation().y(), 0.0, 1e-9);
  EXPECT_NEAR(T.translation().z(), 0.333 + 0.316 + 0.384 - 0.107 - arm.tcp_offset, 1e-9);
  EXPECT_NEAR(T.linear().col(2).z(), -1.0, 1e-9);  // the tool points down
  // Franka's "ready" pose puts the flange about 0.307 m in front of the base, 0.59 m up (z
  // without the TCP offset); its TCP looks straight down.
  kinematics::JointVector ready;
  ready << 0.0, -M_PI / 4, 0.0, -3 * M_PI / 4, 0.0, M_PI / 2, M_PI / 4;
  arm.tcp_offset = 0.0;
  const Eigen::Isometry3d F = arm.forward(ready);
  EXPECT_NEAR(F.translation().x(), 0.307, 1e-3);
  EXPECT_NEAR(F.translation().y(), 0.0, 1e-9);
  EXPECT_NEAR(F.translation().z(), 0.590, 1e-3);
  EXPECT_NEAR(F.linear().col(2).z(), -1.0, 1e-9);
}

TEST(PandaKinematics, JacobianMatchesFiniteDifferences) {
  const kinematics::PandaKinematics arm;
  std::mt19937_64 rng(2);
  for (int trial = 0; trial < 20; ++trial) {
    const kinematics::JointVector q = random_joints(rng, 0.1);
    const Eigen::Matrix<double, 6, 7> J = arm.jacobian(q);
    const Eigen::Isometry3d T = arm.forward(q);
    for (int i = 0; i < 7; ++i) {
      kinematics::JointVector dq = q;
      dq[i] += 1e-6;
      const Eigen::Isometry3d Td = arm.forward(dq);
      const Eigen::Vector3d v = (Td.translation() - T.translation()) / 1e-6;
      const Eigen::AngleAxisd w(Td.linear() * T.linear().transpose());
      EXPECT_LT((v - J.block<3, 1>(0, i)).norm(), 1e-5);
      EXPECT_LT((w.angle() / 1e-6 * w.axis() - J.block<3, 1>(3, i)).norm(), 1e-4);
    }
  }
}

TEST(PandaKinematics, IkReachesRandomReachablePosesWithinTolerance) {
  const kinematics::PandaKinematics arm;
  std::mt19937_64 rng(3);
  int reached = 0;
  constexpr int kTrials = 100;
  for (int trial = 0; trial < kTrials; ++trial) {
    // A reachable target: the TCP pose of random joints inside the limits.
    const kinematics::JointVector truth = random_joints(rng, 0.05);
    const Eigen::Isometry3d target = arm.forward(truth);
    const kinematics::IkResult r =
        kinematics::solve_ik(arm, target, kinematics::PandaKinematics::neutral());
    if (r.status != kinematics::IkStatus::reached) continue;
    ++reached;
    const Eigen::Isometry3d T = arm.forward(r.q);
    EXPECT_LT((T.translation() - target.translation()).norm(), 0.001);
    EXPECT_LT(Eigen::AngleAxisd(T.linear() * target.linear().transpose()).angle(), 0.01745);
    EXPECT_TRUE(kinematics::PandaKinematics::within_limits(r.q));
  }
  // Random joint sets include awkward configurations; the solver with restarts finds nearly all.
  EXPECT_GE(reached, 95) << reached << " of " << kTrials;
}

TEST(PandaKinematics, IkReportsUnreachableTargets) {
  const kinematics::PandaKinematics arm;
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(1.5, 0.0, 0.3), Eigen::Vector3d(0.0, 0.0, 2.0),
                                   Eigen::Vector3d(0.0, -1.2, -0.5)}) {
    Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
    target.translation() = p;
    const kinematics::IkResult r =
        kinematics::solve_ik(arm, target, kinematics::PandaKinematics::neutral());
    EXPECT_EQ(r.status, kinematics::IkStatus::unreachable) << p.transpose();
    EXPECT_GT(r.position_error, 0.1);
    EXPECT_TRUE(kinematics::PandaKinematics::within_limits(r.q));
  }
}

}  // namespace
}  // namespace posetriage::robot
