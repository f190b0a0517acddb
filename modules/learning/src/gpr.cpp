#include "exo/learning/gpr.hpp"

#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "exo/learning/rng.hpp"
#include "lbfgs.hpp"

namespace exo::learning {

namespace {
// Per-column mean and population standard deviation (ddof = 0, as numpy); a zero scale becomes 1
// (sklearn's _handle_zeros_in_scale).
void column_stats(const Eigen::MatrixXd& A, Eigen::VectorXd& mean, Eigen::VectorXd& scale) {
  mean = A.colwise().mean().transpose();
  scale.resize(A.cols());
  for (Eigen::Index j = 0; j < A.cols(); ++j) {
    const double var = (A.col(j).array() - mean(j)).square().mean();
    const double s = std::sqrt(var);
    scale(j) = s < 10.0 * std::numeric_limits<double>::epsilon() ? 1.0 : s;
  }
}
}  // namespace

void Gpr::set_data(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y, const GprParams& params) {
  if (X.rows() != Y.rows() || X.rows() < 1)
    throw std::invalid_argument("Gpr: X and Y need the same, non-zero number of rows");
  if (static_cast<std::size_t>(X.rows()) > kMaxGprTrain)
    throw std::invalid_argument("Gpr: " + std::to_string(X.rows()) + " training points exceed " +
                                std::to_string(kMaxGprTrain));
  if (X.cols() < 1 || static_cast<std::size_t>(X.cols()) > kMaxGprInputs)
    throw std::invalid_argument("Gpr: input dimension must be 1.." + std::to_string(kMaxGprInputs));
  if (!X.allFinite() || !Y.allFinite()) throw std::invalid_argument("Gpr: non-finite data");
  params_ = params;
  n_ = static_cast<std::size_t>(X.rows());
  p_ = static_cast<std::size_t>(X.cols());
  m_ = static_cast<std::size_t>(Y.cols());
  X_raw_ = X;
  Y_raw_ = Y;
  if (params.normalize_inputs) {
    column_stats(X, x_mean_, x_scale_);
  } else {
    x_mean_ = Eigen::VectorXd::Zero(X.cols());
    x_scale_ = Eigen::VectorXd::Ones(X.cols());
  }
  X_ = (X.rowwise() - x_mean_.transpose()).array().rowwise() / x_scale_.transpose().array();
  if (params.normalize_y) {
    column_stats(Y, y_mean_, y_scale_);
  } else {
    y_mean_ = Eigen::VectorXd::Zero(Y.cols());
    y_scale_ = Eigen::VectorXd::Ones(Y.cols());
  }
  Yn_ = (Y.rowwise() - y_mean_.transpose()).array().rowwise() / y_scale_.transpose().array();
}

double Gpr::log_marginal_likelihood(const Eigen::VectorXd& th, Eigen::VectorXd* grad) const {
  const auto n = static_cast<Eigen::Index>(n_);
  const auto p = static_cast<Eigen::Index>(p_);
  const double sf2 = std::exp(th(0));
  const double sn2 = std::exp(th(p + 1));
  Eigen::ArrayXd inv_l2(p);
  for (Eigen::Index d = 0; d < p; ++d) inv_l2(d) = std::exp(-2.0 * th(1 + d));
  Eigen::MatrixXd Kf(n, n);
  for (Eigen::Index a = 0; a < n; ++a)
    for (Eigen::Index b = 0; b <= a; ++b) {
      const double r2 = ((X_.row(a) - X_.row(b)).array().square() * inv_l2.transpose()).sum();
      Kf(a, b) = Kf(b, a) = sf2 * std::exp(-0.5 * r2);
    }
  Eigen::MatrixXd Ky = Kf;
  Ky.diagonal().array() += sn2 + params_.jitter;
  Eigen::LLT<Eigen::MatrixXd> llt(Ky);
  if (llt.info() != Eigen::Success) {
    if (grad != nullptr) grad->setZero(th.size());
    return -std::numeric_limits<double>::infinity();
  }
  const Eigen::MatrixXd alpha = llt.solve(Yn_);
  const double m = static_cast<double>(m_);
  const double logdet = 2.0 * llt.matrixL().toDenseMatrix().diagonal().array().log().sum();
  const double lml = -0.5 * (Yn_.array() * alpha.array()).sum() - 0.5 * m * logdet -
                     0.5 * m * static_cast<double>(n) * std::log(2.0 * std::numbers::pi);
  if (grad != nullptr) {
    // d lml / dθ_j = ½ tr(W ∂K/∂θ_j), W = ααᵀ − m K_y⁻¹ (summed over the m output columns).
    const Eigen::MatrixXd Kinv = llt.solve(Eigen::MatrixXd::Identity(n, n));
    const Eigen::MatrixXd W = alpha * alpha.transpose() - m * Kinv;
    grad->resize(th.size());
    (*grad)(0) = 0.5 * (W.array() * Kf.array()).sum();
    for (Eigen::Index d = 0; d < p; ++d) {
      double s = 0.0;
      for (Eigen::Index a = 0; a < n; ++a)
        for (Eigen::Index b = 0; b < n; ++b) {
          const double dx = X_(a, d) - X_(b, d);
          s += W(a, b) * Kf(a, b) * dx * dx * inv_l2(d);
        }
      (*grad)(1 + d) = 0.5 * s;
    }
    (*grad)(p + 1) = 0.5 * sn2 * W.trace();
  }
  return lml;
}

void Gpr::factorize() {
  const auto n = static_cast<Eigen::Index>(n_);
  const auto p = static_cast<Eigen::Index>(p_);
  const double sf2 = std::exp(hyper_(0));
  Eigen::ArrayXd inv_l2(p);
  for (Eigen::Index d = 0; d < p; ++d) inv_l2(d) = std::exp(-2.0 * hyper_(1 + d));
  Eigen::MatrixXd Ky(n, n);
  for (Eigen::Index a = 0; a < n; ++a)
    for (Eigen::Index b = 0; b <= a; ++b) {
      const double r2 = ((X_.row(a) - X_.row(b)).array().square() * inv_l2.transpose()).sum();
      Ky(a, b) = Ky(b, a) = sf2 * std::exp(-0.5 * r2);
    }
  Ky.diagonal().array() += noise_variance() + params_.jitter;
  Eigen::LLT<Eigen::MatrixXd> llt(Ky);
  if (llt.info() != Eigen::Success)
    throw std::runtime_error("Gpr: kernel matrix is not positive definite (raise the noise term)");
  L_ = llt.matrixL();
  alpha_ = llt.solve(Yn_);
  lml_ = log_marginal_likelihood(hyper_, nullptr);
}

double Gpr::noise_variance() const noexcept {
  return hyper_.size() > 0 ? std::exp(hyper_(hyper_.size() - 1)) : 0.0;
}

void Gpr::set(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y, const Eigen::VectorXd& log_hyper,
              const GprParams& params) {
  set_data(X, Y, params);
  if (static_cast<std::size_t>(log_hyper.size()) != n_hyper())
    throw std::invalid_argument("Gpr::set: expected " + std::to_string(n_hyper()) +
                                " log-hyperparameters");
  hyper_ = log_hyper;
  factorize();
}

void Gpr::fit(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y, const GprParams& params) {
  set_data(X, Y, params);
  const auto nh = static_cast<Eigen::Index>(n_hyper());
  auto objective = [this](const Eigen::VectorXd& th, Eigen::VectorXd& g) {
    const double v = log_marginal_likelihood(th, &g);
    g = -g;
    return std::isfinite(v) ? -v : 1e300;
  };
  // First start: ℓ = 1 (normalised units), σ_f² = 1 (normalised outputs), σ_n² = 1e-3 σ_f².
  Eigen::VectorXd start = Eigen::VectorXd::Zero(nh);
  start(nh - 1) = std::log(1e-3);
  Eigen::VectorXd best = start;
  double best_f =
      detail::lbfgs_minimize(objective, best, params.log_lo, params.log_hi, params.max_iter);
  Rng rng(params.seed);
  for (int r = 0; r < params.restarts; ++r) {
    Eigen::VectorXd x(nh);
    // Restarts drawn log-uniformly over a plausible sub-box (the full 1e±5 box mostly lands on
    // flat plateaus of the likelihood).
    x(0) = rng.uniform(std::log(1e-2), std::log(1e2));
    for (Eigen::Index d = 1; d < nh - 1; ++d) x(d) = rng.uniform(std::log(1e-1), std::log(1e1));
    x(nh - 1) = rng.uniform(std::log(1e-6), std::log(1e-1));
    const double fx =
        detail::lbfgs_minimize(objective, x, params.log_lo, params.log_hi, params.max_iter);
    if (fx < best_f) best_f = fx, best = x;
  }
  hyper_ = best;
  factorize();
}

double Gpr::predict(std::span<const double> q, std::span<double> mean) const noexcept {
  std::array<double, kMaxGprTrain> k{};
  std::array<double, kMaxGprInputs> x{};
  const std::size_t n = n_, p = p_;
  for (std::size_t d = 0; d < p && d < q.size(); ++d)
    x[d] = (q[d] - x_mean_(static_cast<Eigen::Index>(d))) / x_scale_(static_cast<Eigen::Index>(d));
  const double sf2 = std::exp(hyper_(0));
  for (std::size_t a = 0; a < n; ++a) {
    double r2 = 0.0;
    for (std::size_t d = 0; d < p; ++d) {
      const double dx = x[d] - X_(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(d));
      const double l = std::exp(hyper_(static_cast<Eigen::Index>(1 + d)));
      r2 += dx * dx / (l * l);
    }
    k[a] = sf2 * std::exp(-0.5 * r2);
  }
  const std::size_t m = std::min(m_, mean.size());
  for (std::size_t j = 0; j < m; ++j) {
    double s = 0.0;
    for (std::size_t a = 0; a < n; ++a)
      s += k[a] * alpha_(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(j));
    const auto jj = static_cast<Eigen::Index>(j);
    mean[j] = y_mean_(jj) + y_scale_(jj) * s;
  }
  // v = L⁻¹ k by forward substitution, in place.
  double vv = 0.0;
  for (std::size_t a = 0; a < n; ++a) {
    double s = k[a];
    for (std::size_t b = 0; b < a; ++b)
      s -= L_(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b)) * k[b];
    k[a] = s / L_(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(a));
    vv += k[a] * k[a];
  }
  return std::max(sf2 - vv, 0.0);
}

}  // namespace exo::learning
