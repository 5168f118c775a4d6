#include "core/metrics/pose_error.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "core/geometry/mesh.hpp"
#include "core/geometry/pose.hpp"
#include "core/geometry/sampling.hpp"

namespace posetriage::core::metrics {
namespace {

TEST(PoseError, AddAndAddsMatchTheDefinitions) {
  std::mt19937_64 rng(4);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Eigen::Vector3d> model;
  for (int i = 0; i < 300; ++i) model.emplace_back(0.05 * g(rng), 0.03 * g(rng), 0.08 * g(rng));
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Isometry3d T_gt =
        geometry::pose_from_xyz_rpy({g(rng), g(rng), g(rng)}, g(rng), g(rng), g(rng));
    const Eigen::Isometry3d T_est =
        T_gt * geometry::pose_from_axis_angle({g(rng), g(rng), g(rng)}, 0.2 * g(rng),
                                              0.02 * Eigen::Vector3d(g(rng), g(rng), g(rng)));
    double add = 0.0, adds = 0.0;
    for (const auto& p : model) {
      add += (T_est * p - T_gt * p).norm();
      double best = std::numeric_limits<double>::infinity();
      for (const auto& q : model) best = std::min(best, (T_est * p - T_gt * q).norm());
      adds += best;
    }
    EXPECT_NEAR(add_error(model, T_est, T_gt), add / model.size(), 1e-12);
    EXPECT_NEAR(adds_error(model, T_est, T_gt), adds / model.size(), 1e-12);
    EXPECT_LE(adds_error(model, T_est, T_gt), add_error(model, T_est, T_gt) + 1e-15);
  }
}

TEST(PoseError, AddsForgivesASymmetry) {
  // A cylinder turned about its own axis: ADD sees the turn, ADD-S hardly does.
  const std::vector<Eigen::Vector3d> can =
      geometry::sample_surface(geometry::make_cylinder(0.0335, 0.102), 4000, 1).points;
  const Eigen::Isometry3d T_gt = geometry::pose_from_xyz_rpy({0, 0, 0.6}, 0.2, 0.1, 0.0);
  const Eigen::Isometry3d T_est = T_gt * geometry::pose_from_axis_angle({0, 0, 1}, 1.0, {0, 0, 0});
  EXPECT_GT(add_error(can, T_est, T_gt), 0.02);
  EXPECT_LT(adds_error(can, T_est, T_gt), 0.003);
}

TEST(PoseError, RotationAndTranslationKnownAnswers) {
  const Eigen::Isometry3d A = geometry::pose_from_xyz_rpy({0.1, 0.2, 0.3}, 0.3, -0.1, 0.7);
  const Eigen::Isometry3d B = A * geometry::pose_from_axis_angle({1, 1, 0}, 0.4, {0, 0, 0});
  EXPECT_NEAR(rotation_error(B, A), 0.4, 1e-12);
  Eigen::Isometry3d C = A;
  C.translation() += Eigen::Vector3d(0.03, 0.0, -0.04);
  EXPECT_NEAR(translation_error(C, A), 0.05, 1e-12);
  EXPECT_NEAR(rotation_error(C, A), 0.0, 1e-7);
}

TEST(PoseError, RotationAndTranslationMatchTheDefinitionsOnRandomPoses) {
  std::mt19937_64 rng(12);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Isometry3d A =
        geometry::pose_from_xyz_rpy({g(rng), g(rng), g(rng)}, 3 * g(rng), g(rng), 3 * g(rng));
    const Eigen::Isometry3d B =
        geometry::pose_from_xyz_rpy({g(rng), g(rng), g(rng)}, 3 * g(rng), g(rng), 3 * g(rng));
    // Definition: arccos((trace(R_a^T R_b) - 1) / 2) and |t_a - t_b|.
    const double c = ((A.linear().transpose() * B.linear()).trace() - 1.0) / 2.0;
    EXPECT_NEAR(rotation_error(A, B), std::acos(std::clamp(c, -1.0, 1.0)), 1e-6);
    EXPECT_NEAR(translation_error(A, B), (A.translation() - B.translation()).norm(), 1e-12);
  }
}

TEST(PoseError, AucMatchesNumericIntegrationOfTheAccuracyCurve) {
  std::mt19937_64 rng(9);
  std::exponential_distribution<double> e(30.0);
  std::vector<double> errors;
  for (int i = 0; i < 500; ++i) errors.push_back(e(rng));
  // Accuracy at threshold t = share of errors <= t; midpoint rule over 100,000 steps.
  const int steps = 100000;
  double area = 0.0;
  for (int s = 0; s < steps; ++s) {
    const double t = (s + 0.5) * 0.1 / steps;
    int ok = 0;
    for (double x : errors) ok += x <= t;
    area += static_cast<double>(ok) / errors.size();
  }
  EXPECT_NEAR(error_auc(errors, 0.1), area / steps, 1e-4);
}

TEST(PoseError, AucKnownAnswers) {
  EXPECT_DOUBLE_EQ(error_auc({0.0, 0.0}), 1.0);
  EXPECT_DOUBLE_EQ(error_auc({0.2, 1.0}), 0.0);
  EXPECT_DOUBLE_EQ(error_auc({0.05}), 0.5);
  EXPECT_DOUBLE_EQ(error_auc({0.0, 0.1}), 0.5);
  EXPECT_DOUBLE_EQ(error_auc({}), 0.0);
  // A failed estimate (NaN) counts as wrong at every threshold.
  EXPECT_DOUBLE_EQ(error_auc({0.0, std::nan("")}), 0.5);
}

}  // namespace
}  // namespace posetriage::core::metrics
