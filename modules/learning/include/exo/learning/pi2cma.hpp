// PI²-CMA (Stulp & Sigaud, ICML 2012) exactly as the paper's Algorithm 1, and its episodic
// special case PI^BB (Stulp & Sigaud, Paladyn 2013), behind one class.
//
// One update takes K rollouts θ_k ~ N(θ, Σ) (held constant over a rollout = one gait cycle)
// and their per-time-step costs J_{k,j}, j = 0..B−1 (B time bins of the cycle):
//   S_{k,i}  = Σ_{j>=i} J_{k,j}                                             (cost-to-go)
//   P_{k,i}  = exp(−h (S_{k,i} − min_k S_{k,i}) / (max_k S_{k,i} − min_k S_{k,i})) / Σ_k (…)
//   θ_i^new  = Σ_k P_{k,i} θ_k,   Σ_i^new = Σ_k P_{k,i} (θ_k − θ)(θ_k − θ)ᵀ
//   θ^new    = Σ_i (B−i) θ_i^new / Σ_l (B−l),   Σ^new likewise              (temporal averaging)
// The paper writes exp(−S/λ); the min–max normalisation above is λ_i = (max_i − min_i)/h per
// time step, which makes the update invariant to the scale of the cost (h = "eliteness").
// Then Σ is symmetrised and its eigenvalues are clipped to [σ_min², σ_max²] in coordinates
// normalised by the search box (hi − lo), and raised to at least min_eig_ratio × the largest. PI^BB
// uses only the total cost S_{k,0}. The learner runs off the RT thread: it allocates freely.
#pragma once

#include <Eigen/Dense>
#include <cstddef>
#include <span>

#include "exo/learning/rng.hpp"

namespace exo::learning {

enum class Pi2Variant { kPi2Cma, kPiBB };

struct Pi2CmaParams {
  Pi2Variant variant = Pi2Variant::kPi2Cma;
  std::size_t rollouts = 5;      // K
  double eliteness = 10.0;       // h
  double init_std = 0.1;         // σ_0 as a fraction of (hi − lo) per dimension
  double min_std = 0.01;         // eigenvalue floor, same units
  double max_std = 0.3;          // eigenvalue ceiling, same units
  bool adapt_covariance = true;  // false: Σ stays Σ_0 (plain PI² with fixed exploration)
  // Floor on every eigenvalue relative to the largest one (dmpbbo's relative covariance
  // bound): keeps Σ from degenerating to the rank-1 outer product of one elite rollout.
  double min_eig_ratio = 0.1;
  double covariance_rate = 1.0;  // Σ ← (1−a) Σ + a Σ^new (1 = Algorithm 1 as written)
  std::size_t reuse = 0;         // best rollouts of the previous update reused in the next one
  void validate() const;
};

class Pi2Cma {
 public:
  Pi2Cma(const Pi2CmaParams& p, std::span<const double> theta0, std::span<const double> lo,
         std::span<const double> hi);

  std::size_t dim() const noexcept { return static_cast<std::size_t>(mean_.size()); }
  const Pi2CmaParams& params() const noexcept { return p_; }

  // One rollout sample θ_k ~ N(θ, Σ), clipped to [lo, hi].
  void sample(Rng& rng, std::span<double> theta_k) const;
  // rollouts: K×d (the parameters actually run), costs: K×B per-time-step costs J_{k,j}.
  void update(const Eigen::MatrixXd& rollouts, const Eigen::MatrixXd& costs);

  const Eigen::VectorXd& mean() const noexcept { return mean_; }
  const Eigen::MatrixXd& covariance() const noexcept { return cov_; }
  // Weights P̄_k of the last update (including reused rollouts, which come last).
  const Eigen::VectorXd& last_weights() const noexcept { return last_w_; }
  std::size_t updates() const noexcept { return updates_; }

  // Per-time-step probabilities P_{k,i} (K×B) for a cost matrix, as in Algorithm 1.
  static Eigen::MatrixXd probabilities(const Eigen::MatrixXd& costs, double h);

 private:
  void bound_covariance();

  Pi2CmaParams p_;
  Eigen::VectorXd mean_, lo_, hi_;
  Eigen::MatrixXd cov_;
  Eigen::MatrixXd chol_;  // lower Cholesky factor of cov_, for sampling
  Eigen::MatrixXd kept_theta_, kept_cost_;
  Eigen::VectorXd last_w_;
  std::size_t updates_ = 0;
};

}  // namespace exo::learning
