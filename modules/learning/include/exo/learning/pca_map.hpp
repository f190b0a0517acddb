// Linear latent map: the L leading principal components of the z-scored parameters.
//   x = (θ − μ) ./ s,  z = Vᵀ x,  θ̃ = μ + s .* (V z)    (V: d×L, orthonormal columns)
#pragma once

#include "exo/learning/latent_map.hpp"

namespace exo::learning {

class PcaMap final : public LatentMap {
 public:
  PcaMap() = default;
  PcaMap(Eigen::VectorXd mean, Eigen::VectorXd scale, Eigen::MatrixXd components,
         Eigen::VectorXd lo, Eigen::VectorXd hi);
  // Fits on the rows of data (N×d); the sign of each component is fixed (largest |entry| > 0)
  // so that the result is deterministic.
  static PcaMap fit(const Eigen::MatrixXd& data, std::size_t latent, double margin);

  std::size_t latent_dim() const noexcept override { return static_cast<std::size_t>(V_.cols()); }
  std::size_t param_dim() const noexcept override { return static_cast<std::size_t>(V_.rows()); }
  void encode(std::span<const double> theta, std::span<double> z) const noexcept override;
  void decode(std::span<const double> z, std::span<double> theta) const noexcept override;
  std::span<const double> latent_lo() const noexcept override { return {lo_.data(), latent_dim()}; }
  std::span<const double> latent_hi() const noexcept override { return {hi_.data(), latent_dim()}; }

  const Eigen::VectorXd& mean() const noexcept { return mean_; }
  const Eigen::VectorXd& scale() const noexcept { return scale_; }
  const Eigen::MatrixXd& components() const noexcept { return V_; }

 private:
  Eigen::VectorXd mean_, scale_;
  Eigen::MatrixXd V_;
  Eigen::VectorXd lo_, hi_;
};

}  // namespace exo::learning
