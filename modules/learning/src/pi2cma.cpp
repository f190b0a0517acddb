#include "exo/learning/pi2cma.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

#include "symmetric_eigen.hpp"

namespace exo::learning {

void Pi2CmaParams::validate() const {
  if (rollouts < 2) throw std::invalid_argument("pi2cma: need at least 2 rollouts per update");
  if (!(eliteness > 0.0)) throw std::invalid_argument("pi2cma: eliteness h must be > 0");
  if (!(min_std > 0.0) || !(max_std >= min_std) || !(init_std > 0.0))
    throw std::invalid_argument("pi2cma: need 0 < min_std <= max_std and init_std > 0");
  if (reuse >= rollouts) throw std::invalid_argument("pi2cma: reuse must be < rollouts");
  if (!(min_eig_ratio >= 0.0 && min_eig_ratio <= 1.0))
    throw std::invalid_argument("pi2cma: min_eig_ratio must be in [0, 1]");
  if (!(covariance_rate > 0.0 && covariance_rate <= 1.0))
    throw std::invalid_argument("pi2cma: covariance_rate must be in (0, 1]");
}

Pi2Cma::Pi2Cma(const Pi2CmaParams& p, std::span<const double> theta0, std::span<const double> lo,
               std::span<const double> hi)
    : p_(p) {
  p_.validate();
  const std::size_t d = theta0.size();
  if (d == 0 || lo.size() != d || hi.size() != d)
    throw std::invalid_argument("Pi2Cma: θ0, lo and hi must have the same non-zero size");
  const auto n = static_cast<Eigen::Index>(d);
  mean_.resize(n), lo_.resize(n), hi_.resize(n);
  for (std::size_t j = 0; j < d; ++j) {
    const auto jj = static_cast<Eigen::Index>(j);
    if (!(hi[j] > lo[j]))
      throw std::invalid_argument("Pi2Cma: need lo < hi in dimension " + std::to_string(j));
    lo_(jj) = lo[j], hi_(jj) = hi[j];
    mean_(jj) = std::clamp(theta0[j], lo[j], hi[j]);
  }
  const Eigen::VectorXd range = hi_ - lo_;
  cov_ = (p_.init_std * range).array().square().matrix().asDiagonal();
  bound_covariance();
}

void Pi2Cma::bound_covariance() {
  const Eigen::VectorXd range = hi_ - lo_;
  const Eigen::VectorXd inv = range.cwiseInverse();
  // S = D⁻¹ Σ D⁻¹ is Σ in box-normalised coordinates; clip its spectrum.
  Eigen::MatrixXd S = inv.asDiagonal() * cov_ * inv.asDiagonal();
  S = (0.5 * (S + S.transpose())).eval();
  const detail::SymmetricEigen es = detail::symmetric_eigen(S);
  Eigen::VectorXd ev =
      es.values.cwiseMax(p_.min_std * p_.min_std).cwiseMin(p_.max_std * p_.max_std);
  ev = ev.cwiseMax(p_.min_eig_ratio * ev.maxCoeff());
  S = es.vectors * ev.asDiagonal() * es.vectors.transpose();
  S = (0.5 * (S + S.transpose())).eval();
  const Eigen::MatrixXd c = range.asDiagonal() * S * range.asDiagonal();
  cov_ = 0.5 * (c + c.transpose());  // exactly symmetric (no aliasing with cov_)
  Eigen::LLT<Eigen::MatrixXd> llt(cov_);
  chol_ = llt.matrixL();
}

void Pi2Cma::sample(Rng& rng, std::span<double> theta_k) const {
  const auto n = mean_.size();
  Eigen::VectorXd e(n);
  for (Eigen::Index j = 0; j < n; ++j) e(j) = rng.normal();
  const Eigen::VectorXd x = mean_ + chol_ * e;
  for (Eigen::Index j = 0; j < n && static_cast<std::size_t>(j) < theta_k.size(); ++j)
    theta_k[static_cast<std::size_t>(j)] = std::clamp(x(j), lo_(j), hi_(j));
}

Eigen::MatrixXd Pi2Cma::probabilities(const Eigen::MatrixXd& costs, double h) {
  const Eigen::Index K = costs.rows(), B = costs.cols();
  // Cost-to-go S_{k,i} = Σ_{j>=i} J_{k,j} by a reverse cumulative sum.
  Eigen::MatrixXd S(K, B);
  for (Eigen::Index k = 0; k < K; ++k) {
    double acc = 0.0;
    for (Eigen::Index i = B; i-- > 0;) S(k, i) = (acc += costs(k, i));
  }
  Eigen::MatrixXd P(K, B);
  for (Eigen::Index i = 0; i < B; ++i) {
    const double mn = S.col(i).minCoeff(), mx = S.col(i).maxCoeff();
    if (!(mx - mn > 1e-300)) {
      P.col(i).setConstant(1.0 / static_cast<double>(K));  // all equal: uniform weights
      continue;
    }
    for (Eigen::Index k = 0; k < K; ++k) P(k, i) = std::exp(-h * (S(k, i) - mn) / (mx - mn));
    P.col(i) /= P.col(i).sum();
  }
  return P;
}

void Pi2Cma::update(const Eigen::MatrixXd& rollouts, const Eigen::MatrixXd& costs) {
  const Eigen::Index d = mean_.size();
  if (rollouts.cols() != d || costs.rows() != rollouts.rows() || rollouts.rows() < 2 ||
      costs.cols() < 1)
    throw std::invalid_argument("Pi2Cma::update: need rollouts K×d and costs K×B with K >= 2");
  if (!rollouts.allFinite() || !costs.allFinite())
    throw std::invalid_argument("Pi2Cma::update: non-finite rollout or cost");
  // Append the rollouts kept from the previous update (same number of time bins only).
  Eigen::MatrixXd R = rollouts, C = costs;
  if (kept_theta_.rows() > 0 && kept_cost_.cols() == costs.cols()) {
    R.conservativeResize(rollouts.rows() + kept_theta_.rows(), d);
    C.conservativeResize(costs.rows() + kept_cost_.rows(), costs.cols());
    R.bottomRows(kept_theta_.rows()) = kept_theta_;
    C.bottomRows(kept_cost_.rows()) = kept_cost_;
  }
  const Eigen::Index K = R.rows();
  Eigen::MatrixXd Ce = C;
  if (p_.variant == Pi2Variant::kPiBB) {  // episodic: only the total cost counts
    Ce = Eigen::MatrixXd::Zero(K, 1);
    Ce.col(0) = C.rowwise().sum();
  }
  const Eigen::MatrixXd P = probabilities(Ce, p_.eliteness);
  const Eigen::Index B = P.cols();
  // Per-time-step updates, then temporal averaging with weights (B − i), i = 0..B−1.
  // Σ_i P_{k,i} θ_k averaged over i equals Σ_k P̄_k θ_k with P̄_k = Σ_i (B−i) P_{k,i} / Σ (B−l),
  // since θ_k is constant over the rollout; the same holds for the covariance.
  Eigen::VectorXd tw(B);
  for (Eigen::Index i = 0; i < B; ++i) tw(i) = static_cast<double>(B - i);
  tw /= tw.sum();
  Eigen::VectorXd theta_new = Eigen::VectorXd::Zero(d);
  Eigen::MatrixXd cov_new = Eigen::MatrixXd::Zero(d, d);
  for (Eigen::Index i = 0; i < B; ++i) {
    Eigen::VectorXd th_i = Eigen::VectorXd::Zero(d);
    Eigen::MatrixXd cov_i = Eigen::MatrixXd::Zero(d, d);
    for (Eigen::Index k = 0; k < K; ++k) {
      const Eigen::VectorXd dev = R.row(k).transpose() - mean_;  // from the old mean
      th_i += P(k, i) * R.row(k).transpose();
      cov_i += P(k, i) * dev * dev.transpose();
    }
    theta_new += tw(i) * th_i;
    cov_new += tw(i) * cov_i;
  }
  last_w_ = P * tw;
  mean_ = theta_new.cwiseMax(lo_).cwiseMin(hi_);
  if (p_.adapt_covariance) {
    cov_ = (1.0 - p_.covariance_rate) * cov_ + p_.covariance_rate * cov_new;
    bound_covariance();
  }
  // Keep the best `reuse` rollouts (lowest total cost) for the next update.
  if (p_.reuse > 0) {
    std::vector<Eigen::Index> order(static_cast<std::size_t>(K));
    std::iota(order.begin(), order.end(), Eigen::Index{0});
    const Eigen::VectorXd total = C.rowwise().sum();
    std::stable_sort(order.begin(), order.end(),
                     [&](Eigen::Index a, Eigen::Index b) { return total(a) < total(b); });
    const auto nk = static_cast<Eigen::Index>(std::min<std::size_t>(p_.reuse, order.size()));
    kept_theta_.resize(nk, d);
    kept_cost_.resize(nk, C.cols());
    for (Eigen::Index r = 0; r < nk; ++r) {
      kept_theta_.row(r) = R.row(order[static_cast<std::size_t>(r)]);
      kept_cost_.row(r) = C.row(order[static_cast<std::size_t>(r)]);
    }
  }
  ++updates_;
}

}  // namespace exo::learning
