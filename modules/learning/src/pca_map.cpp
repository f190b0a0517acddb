#include "exo/learning/pca_map.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "symmetric_eigen.hpp"

namespace exo::learning {

PcaMap::PcaMap(Eigen::VectorXd mean, Eigen::VectorXd scale, Eigen::MatrixXd components,
               Eigen::VectorXd lo, Eigen::VectorXd hi)
    : mean_(std::move(mean)),
      scale_(std::move(scale)),
      V_(std::move(components)),
      lo_(std::move(lo)),
      hi_(std::move(hi)) {
  const auto d = V_.rows(), L = V_.cols();
  if (d == 0 || L == 0 || L > d || static_cast<std::size_t>(d) > kMaxParamDim ||
      mean_.size() != d || scale_.size() != d || lo_.size() != L || hi_.size() != L)
    throw std::invalid_argument("PcaMap: inconsistent shapes");
}

PcaMap PcaMap::fit(const Eigen::MatrixXd& data, std::size_t latent, double margin) {
  const auto d = data.cols();
  if (latent == 0 || static_cast<Eigen::Index>(latent) > d || data.rows() < 2)
    throw std::invalid_argument("PcaMap::fit: need 2+ rows and 1 <= L <= d");
  Eigen::VectorXd mu = data.colwise().mean().transpose();
  Eigen::VectorXd s(d);
  for (Eigen::Index j = 0; j < d; ++j) {
    const double sd = std::sqrt((data.col(j).array() - mu(j)).square().mean());
    s(j) = sd > 1e-12 ? sd : 1.0;
  }
  const Eigen::MatrixXd X =
      (data.rowwise() - mu.transpose()).array().rowwise() / s.transpose().array();
  const Eigen::MatrixXd C = X.transpose() * X / static_cast<double>(X.rows());
  const detail::SymmetricEigen es = detail::symmetric_eigen(C);
  const auto L = static_cast<Eigen::Index>(latent);
  Eigen::MatrixXd V(d, L);
  for (Eigen::Index k = 0; k < L; ++k) {  // eigenvalues ascend: take from the end
    Eigen::VectorXd v = es.vectors.col(d - 1 - k);
    Eigen::Index imax = 0;
    v.cwiseAbs().maxCoeff(&imax);
    if (v(imax) < 0) v = -v;
    V.col(k) = v;
  }
  const Eigen::MatrixXd Z = X * V;
  Eigen::VectorXd lo, hi;
  latent_box(Z, margin, lo, hi);
  return PcaMap(mu, s, V, lo, hi);
}

void PcaMap::encode(std::span<const double> theta, std::span<double> z) const noexcept {
  const auto d = V_.rows(), L = V_.cols();
  if (theta.size() < static_cast<std::size_t>(d) || z.size() < static_cast<std::size_t>(L)) return;
  for (Eigen::Index k = 0; k < L; ++k) {
    double acc = 0.0;
    for (Eigen::Index j = 0; j < d; ++j)
      acc += V_(j, k) * (theta[static_cast<std::size_t>(j)] - mean_(j)) / scale_(j);
    z[static_cast<std::size_t>(k)] = acc;
  }
}

void PcaMap::decode(std::span<const double> z, std::span<double> theta) const noexcept {
  const auto d = V_.rows(), L = V_.cols();
  if (theta.size() < static_cast<std::size_t>(d) || z.size() < static_cast<std::size_t>(L)) return;
  for (Eigen::Index j = 0; j < d; ++j) {
    double acc = 0.0;
    for (Eigen::Index k = 0; k < L; ++k) acc += V_(j, k) * z[static_cast<std::size_t>(k)];
    theta[static_cast<std::size_t>(j)] = mean_(j) + scale_(j) * acc;
  }
}

}  // namespace exo::learning
