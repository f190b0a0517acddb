#include "exo/learning/dataset.hpp"

#include <cmath>
#include <numeric>
#include <stdexcept>

#include "exo/learning/rng.hpp"
#include "symmetric_eigen.hpp"

namespace exo::learning {

Eigen::MatrixXd Dataset::outputs() const {
  Eigen::MatrixXd Y(theta.rows(), theta.cols() + 1);
  Y.leftCols(theta.cols()) = theta;
  Y.col(theta.cols()) = goal;
  return Y;
}

Eigen::MatrixXd design_queries(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, std::size_t M,
                               const std::string& design, std::uint64_t seed) {
  if (M == 0) throw std::invalid_argument("design_queries: M must be > 0");
  if (design == "grid") {
    const auto g = static_cast<std::size_t>(std::ceil(std::sqrt(static_cast<double>(M))));
    Eigen::MatrixXd Q(static_cast<Eigen::Index>(g * g), 2);
    for (std::size_t i = 0; i < g; ++i)
      for (std::size_t j = 0; j < g; ++j) {
        const double u = g > 1 ? static_cast<double>(i) / static_cast<double>(g - 1) : 0.5;
        const double v = g > 1 ? static_cast<double>(j) / static_cast<double>(g - 1) : 0.5;
        const auto r = static_cast<Eigen::Index>(i * g + j);
        Q(r, 0) = lo(0) + u * (hi(0) - lo(0));
        Q(r, 1) = lo(1) + v * (hi(1) - lo(1));
      }
    return Q;
  }
  if (design != "lhs") throw std::invalid_argument("design_queries: design must be lhs or grid");
  Rng rng(seed);
  Eigen::MatrixXd Q(static_cast<Eigen::Index>(M), 2);
  for (Eigen::Index dim = 0; dim < 2; ++dim) {
    std::vector<std::size_t> perm(M);
    std::iota(perm.begin(), perm.end(), std::size_t{0});
    for (std::size_t i = M - 1; i > 0; --i)
      std::swap(perm[i], perm[static_cast<std::size_t>(rng.below(i + 1))]);
    for (std::size_t i = 0; i < M; ++i) {
      const double u = (static_cast<double>(perm[i]) + rng.uniform()) / static_cast<double>(M);
      Q(static_cast<Eigen::Index>(i), dim) = lo(dim) + u * (hi(dim) - lo(dim));
    }
  }
  return Q;
}

void query_box(const Dataset& d, double margin, Eigen::Vector2d& lo, Eigen::Vector2d& hi) {
  if (d.size() == 0) throw std::invalid_argument("query_box: empty data set");
  lo = d.query.colwise().minCoeff().transpose();
  hi = d.query.colwise().maxCoeff().transpose();
  const Eigen::Vector2d w = hi - lo;
  lo -= margin * w;
  hi += margin * w;
}

Dataset augment(const Gpr& gpr, const Eigen::MatrixXd& Q) {
  const auto m = static_cast<Eigen::Index>(gpr.n_outputs());
  if (m < 2 || Q.cols() != static_cast<Eigen::Index>(gpr.n_inputs()))
    throw std::invalid_argument("augment: GPR must map the query to [θ | goal]");
  Dataset s;
  s.query = Q;
  s.theta.resize(Q.rows(), m - 1);
  s.goal.resize(Q.rows());
  Eigen::VectorXd out(m);
  for (Eigen::Index i = 0; i < Q.rows(); ++i) {
    const Eigen::VectorXd q = Q.row(i).transpose();
    gpr.predict({q.data(), static_cast<std::size_t>(q.size())},
                {out.data(), static_cast<std::size_t>(m)});
    s.theta.row(i) = out.head(m - 1).transpose();
    s.goal(i) = out(m - 1);
  }
  s.labels.assign(static_cast<std::size_t>(Q.rows()), "gpr");
  return s;
}

Dataset augment(const Gpr& gpr, const Eigen::MatrixXd& Q, const Dataset& demos, double scale,
                std::uint64_t seed) {
  Dataset s = augment(gpr, Q);
  if (scale <= 0.0 || demos.size() < 2) return s;
  const Eigen::MatrixXd Y = demos.outputs();
  const auto n = Y.rows(), m = Y.cols();
  Eigen::MatrixXd R(n, m);
  Eigen::VectorXd out(m);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::VectorXd q = demos.query.row(i).transpose();
    gpr.predict({q.data(), 2}, {out.data(), static_cast<std::size_t>(m)});
    R.row(i) = Y.row(i) - out.transpose();
  }
  const Eigen::MatrixXd C = R.transpose() * R / static_cast<double>(n - 1);
  const detail::SymmetricEigen es = detail::symmetric_eigen(C);
  const Eigen::MatrixXd A = es.vectors * es.values.cwiseMax(0.0).cwiseSqrt().asDiagonal();
  Rng rng(seed);
  Eigen::VectorXd e(m);
  for (Eigen::Index i = 0; i < Q.rows(); ++i) {
    for (Eigen::Index j = 0; j < m; ++j) e(j) = rng.normal();
    const Eigen::VectorXd dv = scale * (A * e);
    s.theta.row(i) += dv.head(m - 1).transpose();
    s.goal(i) += dv(m - 1);
  }
  s.labels.assign(static_cast<std::size_t>(Q.rows()), "gpr+residual");
  return s;
}

}  // namespace exo::learning
