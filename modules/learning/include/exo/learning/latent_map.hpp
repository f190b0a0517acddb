// One interface for every parameter space PI²-CMA can search: the deep autoencoder's latent
// space (paper eqs. 1–2), a PCA subspace of the same size (ablation, as in ref. [7]) and the
// identity (the full DMP weight space). encode/decode are noexcept and allocation-free, so the
// decoder can run at a gait-cycle boundary on the RT side.
#pragma once

#include <Eigen/Dense>
#include <cstddef>
#include <span>

namespace exo::learning {

inline constexpr std::size_t kMaxParamDim = 64;  // = exo::primitives::kMaxBasis

class LatentMap {
 public:
  virtual ~LatentMap();
  virtual std::size_t latent_dim() const noexcept = 0;
  virtual std::size_t param_dim() const noexcept = 0;
  // θ (param_dim) -> z (latent_dim), and back.
  virtual void encode(std::span<const double> theta, std::span<double> z) const noexcept = 0;
  virtual void decode(std::span<const double> z, std::span<double> theta) const noexcept = 0;
  // Box of latent values seen in training (plus the margin chosen at training time): the safe
  // search region handed to PI²-CMA.
  virtual std::span<const double> latent_lo() const noexcept = 0;
  virtual std::span<const double> latent_hi() const noexcept = 0;
};

// Per-dimension min/max of the rows of Z widened by margin·(max − min) on each side (a
// dimension with no spread gets ±margin·max(1, |value|)).
void latent_box(const Eigen::MatrixXd& Z, double margin, Eigen::VectorXd& lo, Eigen::VectorXd& hi);

// θ = z: PI²-CMA directly on the DMP weights. The box is that of the training data.
class IdentityMap final : public LatentMap {
 public:
  IdentityMap() = default;
  IdentityMap(Eigen::VectorXd lo, Eigen::VectorXd hi);
  // Box of the rows of `data` (N×d) with the margin.
  static IdentityMap fit(const Eigen::MatrixXd& data, double margin);

  std::size_t latent_dim() const noexcept override { return static_cast<std::size_t>(lo_.size()); }
  std::size_t param_dim() const noexcept override { return static_cast<std::size_t>(lo_.size()); }
  void encode(std::span<const double> theta, std::span<double> z) const noexcept override;
  void decode(std::span<const double> z, std::span<double> theta) const noexcept override;
  std::span<const double> latent_lo() const noexcept override { return {lo_.data(), latent_dim()}; }
  std::span<const double> latent_hi() const noexcept override { return {hi_.data(), latent_dim()}; }

 private:
  Eigen::VectorXd lo_, hi_;
};

}  // namespace exo::learning
