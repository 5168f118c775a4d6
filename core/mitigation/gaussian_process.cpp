#include "core/mitigation/gaussian_process.hpp"

#include <Eigen/Cholesky>
#include <cassert>
#include <cmath>
#include <limits>
#include <nlopt.hpp>
#include <random>

namespace posetriage::core::mitigation {

namespace {

const double kSqrt5 = std::sqrt(5.0);
constexpr double kLog2Pi = 1.8378770664093453;

// Hyperparameters as the optimiser's vector (log l_1..log l_d, log s^2, log sigma_n^2) and back.
std::vector<double> to_vector(const GpHyperparameters& h) {
  std::vector<double> v;
  for (int k = 0; k < h.length_scales.size(); ++k) v.push_back(std::log(h.length_scales[k]));
  v.push_back(std::log(h.signal_variance));
  v.push_back(std::log(h.noise_variance));
  return v;
}

GpHyperparameters from_vector(const std::vector<double>& v) {
  GpHyperparameters h;
  const int d = static_cast<int>(v.size()) - 2;
  h.length_scales.resize(d);
  for (int k = 0; k < d; ++k) h.length_scales[k] = std::exp(v[static_cast<std::size_t>(k)]);
  h.signal_variance = std::exp(v[static_cast<std::size_t>(d)]);
  h.noise_variance = std::exp(v[static_cast<std::size_t>(d) + 1]);
  return h;
}

// Scaled distance r = || (a - b) / l || of the ARD kernel.
double scaled_distance(const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                       const Eigen::VectorXd& l) {
  return ((a - b).array() / l.array()).matrix().norm();
}

// The kernel matrix of the unit-box inputs U (rows) under h, without the noise term.
Eigen::MatrixXd kernel_matrix(const Eigen::MatrixXd& U, const GpHyperparameters& h) {
  const Eigen::Index n = U.rows();
  Eigen::MatrixXd K(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    K(i, i) = h.signal_variance;
    for (Eigen::Index j = 0; j < i; ++j) {
      K(i, j) = K(j, i) = GaussianProcess::kernel(U.row(i).transpose(), U.row(j).transpose(), h);
    }
  }
  return K;
}

// Cholesky of K + noise I, adding growing jitter until it succeeds; false if even the largest
// jitter fails. `jitter` receives what was added beyond the noise.
bool cholesky(const Eigen::MatrixXd& K, double noise, double signal, Eigen::MatrixXd& L,
              double& jitter) {
  const Eigen::Index n = K.rows();
  jitter = 0.0;
  for (int attempt = 0; attempt < 8; ++attempt) {
    Eigen::MatrixXd A = K;
    A.diagonal().array() += noise + jitter;
    Eigen::LLT<Eigen::MatrixXd> llt(A);
    if (llt.info() == Eigen::Success) {
      L = llt.matrixL();
      return true;
    }
    jitter = jitter == 0.0 ? 1e-10 * signal : jitter * 10.0;
  }
  L = Eigen::MatrixXd::Identity(n, n);
  return false;
}

// Standard normal density and distribution function.
double normal_pdf(double z) { return std::exp(-0.5 * z * z) / std::sqrt(2.0 * M_PI); }
double normal_cdf(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }

}  // namespace

GaussianProcess::GaussianProcess(Eigen::VectorXd lower, Eigen::VectorXd upper,
                                 const GpConfig& config)
    : lower_(std::move(lower)), upper_(std::move(upper)), config_(config) {
  assert(lower_.size() == upper_.size() && lower_.size() > 0 && "GP bounds must have one size");
  assert(((upper_ - lower_).array() > 0.0).all() && "GP bounds must satisfy lower < upper");
  hyper_.length_scales = Eigen::VectorXd::Constant(lower_.size(), config_.initial_length_scale);
  hyper_.signal_variance = 1.0;
  hyper_.noise_variance = config_.initial_noise_variance;
}

double GaussianProcess::kernel(const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                               const GpHyperparameters& h) {
  // Matérn 5/2: s^2 (1 + sqrt5 r + 5/3 r^2) exp(-sqrt5 r).
  const double r = scaled_distance(a, b, h.length_scales);
  return h.signal_variance * (1.0 + kSqrt5 * r + 5.0 / 3.0 * r * r) * std::exp(-kSqrt5 * r);
}

Eigen::VectorXd GaussianProcess::to_unit(const Eigen::VectorXd& x) const {
  return ((x - lower_).array() / (upper_ - lower_).array()).matrix();
}

Eigen::VectorXd GaussianProcess::from_unit(const Eigen::VectorXd& u) const {
  return (lower_.array() + u.array() * (upper_ - lower_).array()).matrix();
}

void GaussianProcess::set_hyperparameters(const GpHyperparameters& h) {
  assert(h.length_scales.size() == lower_.size() && "one length scale per input dimension");
  hyper_ = h;
  if (U_.rows() > 0) factorise();
}

void GaussianProcess::set_data(const Eigen::MatrixXd& X, const Eigen::VectorXd& y) {
  assert(X.rows() > 0 && X.rows() == y.size() && X.cols() == lower_.size() && "GP data shape");
  // Inputs into the unit box of the bounds.
  U_.resize(X.rows(), X.cols());
  for (Eigen::Index i = 0; i < X.rows(); ++i) U_.row(i) = to_unit(X.row(i).transpose()).transpose();
  // Outputs standardised; a constant set keeps unit scale.
  y_mean_ = y.mean();
  const double var = (y.array() - y_mean_).square().mean();
  y_scale_ = var > 1e-24 ? std::sqrt(var) : 1.0;
  z_ = ((y.array() - y_mean_) / y_scale_).matrix();
  factorise();
}

void GaussianProcess::factorise() {
  const Eigen::MatrixXd K = kernel_matrix(U_, hyper_);
  cholesky(K, hyper_.noise_variance, hyper_.signal_variance, L_, jitter_);
  alpha_ = L_.transpose().triangularView<Eigen::Upper>().solve(
      L_.triangularView<Eigen::Lower>().solve(z_));
}

double GaussianProcess::log_marginal_likelihood(const GpHyperparameters& h,
                                                Eigen::VectorXd* gradient) const {
  const Eigen::Index n = U_.rows();
  const Eigen::Index d = U_.cols();
  const Eigen::MatrixXd K = kernel_matrix(U_, h);
  Eigen::MatrixXd L;
  double jitter = 0.0;
  if (!cholesky(K, h.noise_variance, h.signal_variance, L, jitter)) {
    if (gradient) *gradient = Eigen::VectorXd::Zero(d + 2);
    return -1e10;
  }
  const Eigen::VectorXd alpha = L.transpose().triangularView<Eigen::Upper>().solve(
      L.triangularView<Eigen::Lower>().solve(z_));
  // log p(z) = -1/2 z^T alpha - sum log L_ii - n/2 log 2 pi (Rasmussen & Williams, Eq. 2.30).
  const double lml = -0.5 * z_.dot(alpha) - L.diagonal().array().log().sum() - 0.5 * n * kLog2Pi;
  if (!gradient) return lml;

  // dlog p / dtheta = 1/2 tr((alpha alpha^T - K^-1) dK/dtheta) (R&W Eq. 5.9).
  const Eigen::MatrixXd Linv =
      L.triangularView<Eigen::Lower>().solve(Eigen::MatrixXd::Identity(n, n));
  const Eigen::MatrixXd W = alpha * alpha.transpose() - Linv.transpose() * Linv;
  gradient->setZero(d + 2);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < i; ++j) {
      const Eigen::VectorXd diff = U_.row(i) - U_.row(j);
      const Eigen::VectorXd scaled_sq = (diff.array() / h.length_scales.array()).square().matrix();
      const double r = std::sqrt(scaled_sq.sum());
      // dk/dlog l_k = s^2 5/3 (1 + sqrt5 r) exp(-sqrt5 r) (d_k / l_k)^2; pairs count twice.
      const double common =
          h.signal_variance * 5.0 / 3.0 * (1.0 + kSqrt5 * r) * std::exp(-kSqrt5 * r);
      for (Eigen::Index k = 0; k < d; ++k) (*gradient)[k] += W(i, j) * common * scaled_sq[k];
    }
  }
  // dK/dlog s^2 = K, dK/dlog sigma_n^2 = sigma_n^2 I.
  (*gradient)[d] = 0.5 * (W.cwiseProduct(K)).sum();
  (*gradient)[d + 1] = 0.5 * h.noise_variance * W.trace();
  return lml;
}

double GaussianProcess::fit_hyperparameters() {
  assert(U_.rows() > 0 && "fit_hyperparameters needs data");
  const int d = dimensions();
  // Bounds on the log-hyperparameters.
  std::vector<double> lo(static_cast<std::size_t>(d), std::log(config_.min_length_scale));
  std::vector<double> hi(static_cast<std::size_t>(d), std::log(config_.max_length_scale));
  lo.push_back(std::log(config_.min_signal_variance));
  hi.push_back(std::log(config_.max_signal_variance));
  lo.push_back(std::log(config_.min_noise_variance));
  hi.push_back(std::log(config_.max_noise_variance));

  // The objective keeps the best point it saw, so an optimiser that stops on round-off loses
  // nothing.
  struct State {
    const GaussianProcess* gp;
    double best;
    std::vector<double> best_x;
  } state{this, -std::numeric_limits<double>::infinity(), {}};
  const auto objective = [](const std::vector<double>& x, std::vector<double>& grad, void* data) {
    State& s = *static_cast<State*>(data);
    Eigen::VectorXd g;
    const double value = s.gp->log_marginal_likelihood(from_vector(x), grad.empty() ? nullptr : &g);
    for (std::size_t k = 0; k < grad.size(); ++k) grad[k] = g[static_cast<Eigen::Index>(k)];
    if (value > s.best) {
      s.best = value;
      s.best_x = x;
    }
    return value;
  };

  // Starts: the current values (clamped into the bounds), then random points in the bounds.
  std::mt19937_64 rng(config_.seed + static_cast<std::uint64_t>(U_.rows()));
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int start = 0; start <= config_.restarts; ++start) {
    std::vector<double> x = to_vector(hyper_);
    for (std::size_t k = 0; k < x.size(); ++k) {
      x[k] =
          start == 0 ? std::min(hi[k], std::max(lo[k], x[k])) : lo[k] + unit(rng) * (hi[k] - lo[k]);
    }
    nlopt::opt opt(nlopt::LD_LBFGS, static_cast<unsigned>(x.size()));
    opt.set_lower_bounds(lo);
    opt.set_upper_bounds(hi);
    opt.set_max_objective(objective, &state);
    opt.set_maxeval(config_.max_fit_evaluations);
    opt.set_ftol_rel(1e-6);
    double value = 0.0;
    try {
      opt.optimize(x, value);
    } catch (const std::exception&) {
      // Round-off or a failed line search: the best point seen is kept by the objective.
    }
  }
  if (!state.best_x.empty()) hyper_ = from_vector(state.best_x);
  factorise();
  return state.best;
}

GpPrediction GaussianProcess::predict(const Eigen::VectorXd& x) const {
  assert(U_.rows() > 0 && "predict needs data");
  const Eigen::VectorXd u = to_unit(x);
  Eigen::VectorXd k(U_.rows());
  for (Eigen::Index i = 0; i < U_.rows(); ++i) k[i] = kernel(u, U_.row(i).transpose(), hyper_);
  // mean = k^T alpha, variance = s^2 - |L^-1 k|^2 (standardised), then back to the caller's units.
  const Eigen::VectorXd v = L_.triangularView<Eigen::Lower>().solve(k);
  GpPrediction p;
  p.mean = y_mean_ + y_scale_ * k.dot(alpha_);
  p.variance = std::max(0.0, hyper_.signal_variance - v.squaredNorm()) * y_scale_ * y_scale_;
  return p;
}

double GaussianProcess::expected_improvement(const Eigen::VectorXd& x, double best,
                                             double xi) const {
  const GpPrediction p = predict(x);
  if (!(p.variance > 0.0)) return 0.0;
  // EI = (mu - f* - xi) Phi(z) + sigma phi(z), z = (mu - f* - xi) / sigma, standardised units.
  const double sigma = std::sqrt(p.variance) / y_scale_;
  const double gain = (p.mean - best) / y_scale_ - xi;
  const double z = gain / sigma;
  const double ei = gain * normal_cdf(z) + sigma * normal_pdf(z);
  return std::max(0.0, ei) * y_scale_;
}

}  // namespace posetriage::core::mitigation
