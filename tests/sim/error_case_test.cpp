// The initial hypotheses of the error cases: offsets inside each case's configured ranges,
// reproduced by seed, spread over the ranges, and the near protocol drawing exactly what the
// single-range code before per-case ranges drew.

#include "sim/error_case.hpp"

#include <gtest/gtest.h>

#include <random>

#include "core/error.hpp"

namespace posetriage::sim {
namespace {

Eigen::Isometry3d truth() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.05, -0.02, 0.6);
  return T;
}

double turned(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}

// The hypothesis as drawn before the ranges were per case: none, noise and occlusion in
// [0, nominal], bad_init in its [min, max] (the near protocol's values).
Eigen::Isometry3d single_range_hypothesis(ErrorCase error_case, const Eigen::Isometry3d& T,
                                          std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  const Eigen::Vector3d direction = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
  const Eigen::Vector3d axis = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
  double translation, angle;
  if (error_case == ErrorCase::bad_init) {
    translation = 0.15 + (0.30 - 0.15) * unit(rng);
    angle = 1.571 + (3.1416 - 1.571) * unit(rng);
  } else {
    translation = 0.01 * unit(rng);
    angle = 0.1745 * unit(rng);
  }
  Eigen::Isometry3d T_init = T;
  T_init.linear() = T.linear() * Eigen::AngleAxisd(angle, axis).toRotationMatrix();
  T_init.translation() += translation * direction;
  return T_init;
}

TEST(InitialHypothesis, NearProtocolDrawsWhatTheSingleRangeCodeDrew) {
  ErrorCaseConfig near;
  near.hypothesis = near_hypothesis_offsets();
  for (int c = 0; c < 4; ++c) {
    const auto error_case = static_cast<ErrorCase>(c);
    for (std::uint64_t seed = 1; seed <= 200; ++seed) {
      const Eigen::Isometry3d a = initial_hypothesis(error_case, truth(), near, seed);
      const Eigen::Isometry3d b = single_range_hypothesis(error_case, truth(), seed);
      EXPECT_EQ(a.matrix(), b.matrix()) << to_string(error_case) << " seed " << seed;
    }
  }
}

TEST(InitialHypothesis, OffsetsStayInTheirCaseRangesAndSpreadOverThem) {
  const ErrorCaseConfig config;  // the default protocol
  for (int c = 0; c < 4; ++c) {
    const auto error_case = static_cast<ErrorCase>(c);
    const HypothesisOffset& h = config.hypothesis[c];
    double t_lo = 1e9, t_hi = 0, r_lo = 1e9, r_hi = 0;
    for (std::uint64_t seed = 1; seed <= 500; ++seed) {
      const Eigen::Isometry3d T = initial_hypothesis(error_case, truth(), config, seed);
      const double t = (T.translation() - truth().translation()).norm();
      const double r = turned(T, truth());
      EXPECT_GE(t, h.translation_min - 1e-12);
      EXPECT_LE(t, h.translation_max + 1e-12);
      EXPECT_GE(r, h.rotation_min - 1e-9);
      EXPECT_LE(r, h.rotation_max + 1e-9);
      t_lo = std::min(t_lo, t), t_hi = std::max(t_hi, t);
      r_lo = std::min(r_lo, r), r_hi = std::max(r_hi, r);
    }
    // 500 uniform draws come within 2 % of the range's ends.
    const double t_span = h.translation_max - h.translation_min;
    const double r_span = h.rotation_max - h.rotation_min;
    EXPECT_LT(t_lo - h.translation_min, 0.02 * t_span) << to_string(error_case);
    EXPECT_LT(h.translation_max - t_hi, 0.02 * t_span) << to_string(error_case);
    EXPECT_LT(r_lo - h.rotation_min, 0.02 * r_span) << to_string(error_case);
    EXPECT_LT(h.rotation_max - r_hi, 0.02 * r_span) << to_string(error_case);
  }
}

TEST(InitialHypothesis, SameSeedSameHypothesisOtherSeedAnother) {
  const ErrorCaseConfig config;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const Eigen::Isometry3d a = initial_hypothesis(ErrorCase::noise, truth(), config, seed);
    EXPECT_EQ(a.matrix(), initial_hypothesis(ErrorCase::noise, truth(), config, seed).matrix());
    EXPECT_NE(a.matrix(), initial_hypothesis(ErrorCase::noise, truth(), config, seed + 1).matrix());
  }
}

TEST(InitialHypothesis, DefaultProtocolStartsFartherThanTheNearOne) {
  const auto wide = default_hypothesis_offsets(), near = near_hypothesis_offsets();
  for (const ErrorCase c : {ErrorCase::none, ErrorCase::noise, ErrorCase::occlusion}) {
    EXPECT_GE(wide[static_cast<int>(c)].translation_min, near[static_cast<int>(c)].translation_max);
    EXPECT_GE(wide[static_cast<int>(c)].rotation_min, near[static_cast<int>(c)].rotation_max);
  }
  ErrorCaseConfig bad;
  bad.hypothesis[1].translation_min = 0.05;
  bad.hypothesis[1].translation_max = 0.01;
  try {
    validate(bad);
    FAIL() << "an inverted range was accepted";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cases.hypothesis.noise.translation"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace posetriage::sim
