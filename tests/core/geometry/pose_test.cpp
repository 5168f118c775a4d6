#include "core/geometry/pose.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace posetriage::core::geometry {
namespace {

TEST(Pose, RollPitchYawRoundTripOverRange) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  std::uniform_real_distribution<double> pitch(-M_PI / 2 + 1e-3, M_PI / 2 - 1e-3);
  for (int i = 0; i < 500; ++i) {
    const double r = angle(rng), p = pitch(rng), y = angle(rng);
    const Eigen::Isometry3d T = pose_from_xyz_rpy({0, 0, 0}, r, p, y);
    ASSERT_TRUE(is_rotation(T.linear(), 1e-12));
    const Eigen::Vector3d rpy = rpy_from_rotation(T.linear());
    const Eigen::Isometry3d back = pose_from_xyz_rpy({0, 0, 0}, rpy[0], rpy[1], rpy[2]);
    EXPECT_LT(rotation_angle_between(T.linear(), back.linear()), 1e-9);
  }
}

TEST(Pose, RpyConventionIsZyx) {
  // Yaw alone turns x towards y.
  const Eigen::Isometry3d T = pose_from_xyz_rpy({1, 2, 3}, 0.0, 0.0, M_PI / 2);
  EXPECT_TRUE((T.linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY()));
  EXPECT_TRUE(T.translation().isApprox(Eigen::Vector3d(1, 2, 3)));
}

TEST(Pose, QuaternionIsXyzwAndNormalised) {
  // 90 degrees about z: (x, y, z, w) = (0, 0, sin 45, cos 45), given at twice the length.
  const double s = std::sqrt(0.5);
  const Eigen::Isometry3d T = pose_from_translation_quaternion({0, 0, 1}, {0, 0, 2 * s, 2 * s});
  EXPECT_TRUE((T.linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY()));
  EXPECT_TRUE(is_rotation(T.linear()));
}

TEST(Pose, RotationAngleKnownAnswersAndPrecision) {
  for (double a : {1e-7, 1e-4, 0.3, 1.0, 2.5, M_PI - 1e-6}) {
    const Eigen::Isometry3d T = pose_from_axis_angle({1, -2, 0.5}, a, {0, 0, 0});
    EXPECT_NEAR(rotation_angle_between(Eigen::Matrix3d::Identity(), T.linear()), a,
                1e-12 + 1e-9 * a);
  }
}

TEST(Pose, ComposedWithInverseIsIdentity) {
  std::mt19937_64 rng(2);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Isometry3d T =
        pose_from_axis_angle({g(rng), g(rng), g(rng)}, 3.0 * g(rng), {g(rng), g(rng), g(rng)});
    const PoseDelta d = pose_delta(T, T);
    EXPECT_LT(d.angle, 1e-7);
    EXPECT_LT(d.translation, 1e-12);
    EXPECT_TRUE((T * T.inverse()).matrix().isIdentity(1e-12));
  }
}

TEST(Pose, PoseDeltaMeasuresTheRelativeMotion) {
  const Eigen::Isometry3d A = pose_from_xyz_rpy({1, 0, 0}, 0.1, 0.2, 0.3);
  const Eigen::Isometry3d step = pose_from_axis_angle({0, 0, 1}, 0.25, {0.0, 0.03, 0.04});
  const PoseDelta d = pose_delta(A, A * step);
  EXPECT_NEAR(d.angle, 0.25, 1e-12);
  EXPECT_NEAR(d.translation, 0.05, 1e-12);
}

TEST(Pose, IsRotationRejects) {
  Eigen::Matrix3d scaled = 1.01 * Eigen::Matrix3d::Identity();
  EXPECT_FALSE(is_rotation(scaled));
  Eigen::Matrix3d reflection = Eigen::Matrix3d::Identity();
  reflection(2, 2) = -1.0;
  EXPECT_FALSE(is_rotation(reflection));
  Eigen::Matrix3d nan = Eigen::Matrix3d::Identity();
  nan(0, 1) = std::nan("");
  EXPECT_FALSE(is_rotation(nan));
  EXPECT_TRUE(is_rotation(Eigen::Matrix3d::Identity()));
}

}  // namespace
}  // namespace posetriage::core::geometry
