// Multi-output Gaussian process regression with shared hyperparameters (Rasmussen & Williams
// 2006, ch. 2 and 5): the task query q = (A, f) -> DMP weight vector θ.
//
//   k(x, x') = σ_f² exp(−½ Σ_d (x_d − x'_d)² / ℓ_d²) + σ_n² δ(x, x')      (SE-ARD + white noise)
//   K_y = K + σ_n² I = L Lᵀ,  α = K_y⁻¹ Ỹ   (Ỹ: outputs centred and scaled per column)
//   mean_j(x*) = μ_j + s_j k*ᵀ α_j,  var(x*) = σ_f² − vᵀv,  v = L⁻¹ k*  (shared by all outputs)
//
// Every output column is an independent GP with the same kernel, so one Cholesky serves all,
// and the log marginal likelihood is the sum over columns. This matches scikit-learn's
// GaussianProcessRegressor(ConstantKernel*RBF(ARD) + WhiteKernel, normalize_y=True) exactly.
// Fitting allocates; predict() after fit is allocation-free (fixed stack buffers, n <=
// kMaxGprTrain).
#pragma once

#include <Eigen/Dense>
#include <cstddef>
#include <cstdint>
#include <span>

namespace exo::learning {

inline constexpr std::size_t kMaxGprTrain = 512;
inline constexpr std::size_t kMaxGprInputs = 4;

struct GprParams {
  bool normalize_inputs = true;  // z-score each input column (ℓ are then in z-units)
  bool normalize_y = true;       // centre and scale each output column (sklearn normalize_y)
  int restarts = 8;    // random restarts of the ML-II optimiser (besides the default init)
  int max_iter = 200;  // L-BFGS iterations per start
  std::uint64_t seed = 1;
  double log_lo = -11.512925464970229;  // log(1e-5): bounds on every log-hyperparameter,
  double log_hi = 11.512925464970229;   // log(1e5) (sklearn's default bounds)
  double jitter = 0.0;                  // added to the diagonal (sklearn's alpha)
};

class Gpr {
 public:
  // Hyperparameter vector (log space): [log σ_f², log ℓ_1 .. log ℓ_p, log σ_n²].
  std::size_t n_hyper() const noexcept { return p_ + 2; }

  // Sets data and fixed hyperparameters (no optimisation). X: n×p, Y: n×m.
  void set(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y, const Eigen::VectorXd& log_hyper,
           const GprParams& params);
  // Sets data and maximises the log marginal likelihood (multiple restarts, analytic gradient).
  void fit(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y, const GprParams& params);

  // Log marginal likelihood (in normalised-output units, as sklearn) and its gradient with
  // respect to the log-hyperparameters, for the data given to set()/fit().
  double log_marginal_likelihood(const Eigen::VectorXd& log_hyper,
                                 Eigen::VectorXd* grad = nullptr) const;
  double log_marginal_likelihood() const noexcept { return lml_; }

  // Predictive mean of every output (size m) for one query (size p). Returns the latent
  // variance σ_f² − vᵀv in normalised-output units (add noise_variance() for a noisy
  // observation, multiply by output_scale()[j]² for output j's units). noexcept, no allocation.
  double predict(std::span<const double> q, std::span<double> mean) const noexcept;

  std::size_t n_train() const noexcept { return n_; }
  std::size_t n_inputs() const noexcept { return p_; }
  std::size_t n_outputs() const noexcept { return m_; }
  const Eigen::VectorXd& log_hyper() const noexcept { return hyper_; }
  double noise_variance() const noexcept;
  const Eigen::MatrixXd& inputs() const noexcept { return X_raw_; }
  const Eigen::MatrixXd& outputs() const noexcept { return Y_raw_; }
  const Eigen::VectorXd& output_scale() const noexcept { return y_scale_; }
  const GprParams& params() const noexcept { return params_; }

 private:
  void set_data(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y, const GprParams& params);
  void factorize();  // Cholesky and α for hyper_

  GprParams params_{};
  std::size_t n_ = 0, p_ = 0, m_ = 0;
  Eigen::MatrixXd X_raw_, Y_raw_;
  Eigen::MatrixXd X_;   // normalised inputs
  Eigen::MatrixXd Yn_;  // normalised outputs
  Eigen::VectorXd x_mean_, x_scale_, y_mean_, y_scale_;
  Eigen::VectorXd hyper_;
  Eigen::MatrixXd L_;      // lower Cholesky factor of K_y
  Eigen::MatrixXd alpha_;  // n×m
  double lml_ = 0.0;
};

}  // namespace exo::learning
