#include "exo/learning/latent_map.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace exo::learning {

LatentMap::~LatentMap() = default;

void latent_box(const Eigen::MatrixXd& Z, double margin, Eigen::VectorXd& lo, Eigen::VectorXd& hi) {
  if (Z.rows() == 0) throw std::invalid_argument("latent_box: no data");
  lo = Z.colwise().minCoeff().transpose();
  hi = Z.colwise().maxCoeff().transpose();
  for (Eigen::Index j = 0; j < lo.size(); ++j) {
    double w = hi(j) - lo(j);
    if (w <= 0.0) w = std::max(1.0, std::abs(hi(j)));
    lo(j) -= margin * w;
    hi(j) += margin * w;
  }
}

IdentityMap::IdentityMap(Eigen::VectorXd lo, Eigen::VectorXd hi)
    : lo_(std::move(lo)), hi_(std::move(hi)) {
  if (lo_.size() != hi_.size() || lo_.size() == 0 ||
      static_cast<std::size_t>(lo_.size()) > kMaxParamDim)
    throw std::invalid_argument("IdentityMap: bad bounds");
}

IdentityMap IdentityMap::fit(const Eigen::MatrixXd& data, double margin) {
  Eigen::VectorXd lo, hi;
  latent_box(data, margin, lo, hi);
  return IdentityMap(lo, hi);
}

void IdentityMap::encode(std::span<const double> theta, std::span<double> z) const noexcept {
  const std::size_t n = std::min({theta.size(), z.size(), param_dim()});
  std::copy_n(theta.begin(), n, z.begin());
}

void IdentityMap::decode(std::span<const double> z, std::span<double> theta) const noexcept {
  const std::size_t n = std::min({theta.size(), z.size(), param_dim()});
  std::copy_n(z.begin(), n, theta.begin());
}

}  // namespace exo::learning
