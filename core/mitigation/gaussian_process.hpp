#pragma once

// Gaussian-process regression for Bayesian optimisation (BO-ICP): a Matérn 5/2 kernel with one
// length scale per input dimension, hyperparameters fitted by maximising the log marginal
// likelihood, and the Expected Improvement acquisition for maximisation.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace posetriage::core::mitigation {

/// Kernel hyperparameters, in the GP's normalised space: inputs in the unit box of the search
/// bounds, outputs standardised (zero mean, unit variance over the training set).
struct GpHyperparameters {
  Eigen::VectorXd length_scales;  ///< per input dimension, in unit-box units
  double signal_variance = 1.0;   ///< s^2 of the standardised output
  double noise_variance = 1e-6;   ///< sigma_n^2 of the standardised output
};

/// How the GP is fitted.
struct GpConfig {
  double initial_length_scale = 0.3;     ///< unit-box units, start of the fit
  double min_length_scale = 0.01;        ///< unit-box units
  double max_length_scale = 5.0;         ///< unit-box units
  double min_signal_variance = 0.05;     ///< of the standardised output
  double max_signal_variance = 20.0;     ///< of the standardised output
  double initial_noise_variance = 1e-6;  ///< of the standardised output
  double min_noise_variance = 1e-10;     ///< of the standardised output
  double max_noise_variance = 0.1;       ///< of the standardised output
  int restarts = 3;                      ///< random restarts of the fit besides the current values
  int max_fit_evaluations = 60;          ///< likelihood evaluations per restart
  std::uint64_t seed = 1;                ///< seed of the restarts' starting points
};

/// The posterior at one input, in the caller's output units.
struct GpPrediction {
  double mean = 0.0;
  double variance = 0.0;  ///< of the latent function (without the noise term), >= 0
};

/// GP regression over a box of inputs. fit() takes raw inputs and outputs; every query maps
/// inputs into the unit box and outputs back to the caller's units.
class GaussianProcess {
 public:
  /// `lower` and `upper` (same size, lower < upper) bound the inputs.
  GaussianProcess(Eigen::VectorXd lower, Eigen::VectorXd upper, const GpConfig& config = {});

  /// Sets the training data (rows of `X` are inputs in the bounds' units, `y` their values) and
  /// factorises with the current hyperparameters. Needs at least one row.
  void set_data(const Eigen::MatrixXd& X, const Eigen::VectorXd& y);

  /// Refits the hyperparameters by maximising the log marginal likelihood (L-BFGS from the
  /// current values and `config.restarts` random starts within the bounds), keeps the best and
  /// refactorises. Returns the log marginal likelihood reached (standardised outputs).
  double fit_hyperparameters();

  /// Log marginal likelihood of the standardised training outputs under `h`, and its gradient
  /// with respect to (log l_1..log l_d, log s^2, log sigma_n^2) when `gradient` is not null.
  double log_marginal_likelihood(const GpHyperparameters& h,
                                 Eigen::VectorXd* gradient = nullptr) const;

  /// Posterior of the latent function at `x` (bounds' units).
  GpPrediction predict(const Eigen::VectorXd& x) const;

  /// Expected Improvement over `best` (caller's units) for maximisation, with exploration
  /// margin `xi` (standardised units). Exactly 0 where the posterior variance is 0.
  double expected_improvement(const Eigen::VectorXd& x, double best, double xi = 0.01) const;

  /// Kernel value between two inputs in unit-box coordinates under `h`.
  static double kernel(const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                       const GpHyperparameters& h);

  const GpHyperparameters& hyperparameters() const { return hyper_; }
  void set_hyperparameters(const GpHyperparameters& h);
  /// The bounds' mapping: x in the caller's units to the unit box and back.
  Eigen::VectorXd to_unit(const Eigen::VectorXd& x) const;
  Eigen::VectorXd from_unit(const Eigen::VectorXd& u) const;
  int dimensions() const { return static_cast<int>(lower_.size()); }
  int size() const { return static_cast<int>(U_.rows()); }
  /// Jitter added to the diagonal by the last factorisation (0 if none was needed).
  double jitter() const { return jitter_; }

 private:
  void factorise();

  Eigen::VectorXd lower_, upper_;
  GpConfig config_;
  GpHyperparameters hyper_;
  Eigen::MatrixXd U_;  // training inputs in the unit box, one per row
  Eigen::VectorXd z_;  // standardised training outputs
  double y_mean_ = 0.0, y_scale_ = 1.0;
  Eigen::MatrixXd L_;      // Cholesky factor of K + (sigma_n^2 + jitter) I
  Eigen::VectorXd alpha_;  // (K + sigma_n^2 I)^-1 z
  double jitter_ = 0.0;
};

}  // namespace posetriage::core::mitigation
