#include "core/mitigation/gaussian_process.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace posetriage::core::mitigation {
namespace {

// A smooth test function on [-1, 1]^3 with its maximum 2.5 at (0.5, 0, 0).
double bump(const Eigen::VectorXd& x) {
  return 2.0 * std::exp(-4.0 * ((x[0] - 0.5) * (x[0] - 0.5) + x[1] * x[1])) +
         0.25 * std::cos(2.0 * x[2]) - 0.25 * x[2] * x[2] + 0.25 * (1.0 - x[2] * x[2]);
}

struct Data {
  Eigen::MatrixXd X;
  Eigen::VectorXd y;
};

// `n` uniform random inputs of the box and their values; `extra` rows are appended first.
Data sample(int n, std::uint64_t seed, const std::vector<Eigen::Vector3d>& extra = {}) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Data d;
  d.X.resize(n + static_cast<int>(extra.size()), 3);
  for (std::size_t i = 0; i < extra.size(); ++i)
    d.X.row(static_cast<Eigen::Index>(i)) = extra[i].transpose();
  for (int i = 0; i < n; ++i)
    d.X.row(static_cast<Eigen::Index>(extra.size()) + i) << u(rng), u(rng), u(rng);
  d.y.resize(d.X.rows());
  for (Eigen::Index i = 0; i < d.X.rows(); ++i) d.y[i] = bump(d.X.row(i).transpose());
  return d;
}

double stddev(const Eigen::VectorXd& y) {
  return std::sqrt((y.array() - y.mean()).square().mean());
}

GaussianProcess make_gp(std::uint64_t seed,
                        double max_noise_variance = GpConfig{}.max_noise_variance) {
  GpConfig config;
  config.seed = seed;
  config.max_noise_variance = max_noise_variance;
  return GaussianProcess(Eigen::Vector3d::Constant(-1.0), Eigen::Vector3d::Constant(1.0), config);
}

class GaussianProcessSeeds : public ::testing::TestWithParam<std::uint64_t> {};

TEST_P(GaussianProcessSeeds, FittedGpInterpolatesNoiseFreeTrainingPoints) {
  const Data d = sample(30, GetParam());
  GaussianProcess gp = make_gp(GetParam());
  gp.set_data(d.X, d.y);
  gp.fit_hyperparameters();
  const double scale = stddev(d.y);
  for (Eigen::Index i = 0; i < d.X.rows(); ++i) {
    const GpPrediction p = gp.predict(d.X.row(i).transpose());
    EXPECT_NEAR((p.mean - d.y[i]) / scale, 0.0, 1e-3) << "training point " << i;
    EXPECT_LT(p.variance / (scale * scale), 1e-4) << "training point " << i;
  }
}

TEST_P(GaussianProcessSeeds, FitRaisesTheLogMarginalLikelihood) {
  const Data d = sample(30, GetParam());
  GaussianProcess gp = make_gp(GetParam());
  gp.set_data(d.X, d.y);
  const double before = gp.log_marginal_likelihood(gp.hyperparameters());
  const double reached = gp.fit_hyperparameters();
  EXPECT_GT(reached, before + 1.0);
  EXPECT_NEAR(gp.log_marginal_likelihood(gp.hyperparameters()), reached, 1e-6);
}

TEST_P(GaussianProcessSeeds, PredictsUnseenPointsOfASmoothFunction) {
  // Held-out points: a fitted GP on 60 samples is far better than the training mean (whose
  // standardised RMSE is about 1); the narrow bump keeps it from being exact.
  const Data d = sample(60, GetParam());
  const Data test = sample(20, GetParam() + 1000);
  GaussianProcess gp = make_gp(GetParam());
  gp.set_data(d.X, d.y);
  gp.fit_hyperparameters();
  const double scale = stddev(d.y);
  double sq = 0.0;
  for (Eigen::Index i = 0; i < test.X.rows(); ++i) {
    const double e = (gp.predict(test.X.row(i).transpose()).mean - test.y[i]) / scale;
    sq += e * e;
  }
  EXPECT_LT(std::sqrt(sq / test.X.rows()), 0.3)
      << "l " << gp.hyperparameters().length_scales.transpose() << " s2 "
      << gp.hyperparameters().signal_variance << " n2 " << gp.hyperparameters().noise_variance;
}

INSTANTIATE_TEST_SUITE_P(Seeds, GaussianProcessSeeds, ::testing::Values(1u, 2u, 3u, 4u));

TEST(GaussianProcess, LikelihoodGradientMatchesFiniteDifferences) {
  const Data d = sample(15, 7);
  GaussianProcess gp = make_gp(7);
  gp.set_data(d.X, d.y);
  GpHyperparameters h;
  h.length_scales = Eigen::Vector3d(0.4, 0.7, 1.3);
  h.signal_variance = 1.5;
  h.noise_variance = 1e-3;
  Eigen::VectorXd gradient;
  gp.log_marginal_likelihood(h, &gradient);
  ASSERT_EQ(gradient.size(), 5);
  // Central differences in the log-parameters.
  const double step = 1e-5;
  for (int k = 0; k < 5; ++k) {
    GpHyperparameters plus = h, minus = h;
    const auto nudge = [&](GpHyperparameters& g, double s) {
      if (k < 3)
        g.length_scales[k] *= std::exp(s);
      else if (k == 3)
        g.signal_variance *= std::exp(s);
      else
        g.noise_variance *= std::exp(s);
    };
    nudge(plus, step);
    nudge(minus, -step);
    const double numeric =
        (gp.log_marginal_likelihood(plus) - gp.log_marginal_likelihood(minus)) / (2.0 * step);
    EXPECT_NEAR(gradient[k], numeric, 1e-4 * std::max(1.0, std::abs(numeric))) << "parameter " << k;
  }
}

TEST(GaussianProcess, ExpectedImprovementIsZeroAtTheSampledOptimumAndPositiveElsewhere) {
  // The optimum is a training point; every other sample lies in the half x0 < 0.
  const Eigen::Vector3d optimum(0.5, 0.0, 0.0);
  Data d = sample(25, 11, {optimum});
  for (Eigen::Index i = 1; i < d.X.rows(); ++i) {
    d.X(i, 0) = -std::abs(d.X(i, 0));
    d.y[i] = bump(d.X.row(i).transpose());
  }
  // The data are noise-free and the GP is told so: the noise term stays below 1e-8.
  GaussianProcess gp = make_gp(11, 1e-8);
  gp.set_data(d.X, d.y);
  gp.fit_hyperparameters();
  const double best = d.y.maxCoeff();
  ASSERT_DOUBLE_EQ(best, d.y[0]);
  EXPECT_LT(gp.expected_improvement(optimum, best, 0.01), 1e-12)
      << "l " << gp.hyperparameters().length_scales.transpose() << " s2 "
      << gp.hyperparameters().signal_variance << " n2 " << gp.hyperparameters().noise_variance
      << " mean " << gp.predict(optimum).mean << " var " << gp.predict(optimum).variance << " best "
      << best;
  // Unexplored corners of the x0 > 0 half.
  for (const Eigen::Vector3d& x : {Eigen::Vector3d(1.0, 1.0, 1.0), Eigen::Vector3d(1.0, -1.0, -1.0),
                                   Eigen::Vector3d(0.9, 0.9, -0.9)}) {
    EXPECT_GT(gp.expected_improvement(x, best, 0.01), 1e-6) << x.transpose();
  }
}

TEST(GaussianProcess, ExpectedImprovementIsExactlyZeroWithoutVariance) {
  // A single point with no noise: its own posterior variance is 0 up to round-off.
  GaussianProcess gp = make_gp(1);
  Eigen::MatrixXd X(1, 3);
  X << 0.2, 0.2, 0.2;
  gp.set_data(X, Eigen::VectorXd::Constant(1, 3.0));
  GpHyperparameters h = gp.hyperparameters();
  h.noise_variance = 1e-10;
  gp.set_hyperparameters(h);
  EXPECT_LT(gp.predict(X.row(0).transpose()).variance, 1e-9);
  EXPECT_LT(gp.expected_improvement(X.row(0).transpose(), 3.0, 0.01), 1e-12);
  // Far away the prior's variance returns and a better value is possible.
  EXPECT_GT(gp.predict(Eigen::Vector3d(-1.0, -1.0, -1.0)).variance, 0.5 * h.signal_variance);
}

TEST(GaussianProcess, UnitBoxMappingRoundTrips) {
  GaussianProcess gp(Eigen::Vector3d(-2.0, 0.0, 10.0), Eigen::Vector3d(2.0, 1.0, 30.0));
  const Eigen::Vector3d x(1.0, 0.25, 15.0);
  EXPECT_TRUE(gp.to_unit(x).isApprox(Eigen::Vector3d(0.75, 0.25, 0.25)));
  EXPECT_TRUE(gp.from_unit(gp.to_unit(x)).isApprox(x));
}

}  // namespace
}  // namespace posetriage::core::mitigation
