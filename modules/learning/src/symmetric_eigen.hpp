// The eigendecomposition of a symmetric matrix, compiled once for the whole library. Internal to
// exo_learning.
//
// Why a wrapper: Eigen::SelfAdjointEigenSolver<MatrixXd> costs ~12 s of compile time in every
// translation unit that instantiates it (GCC 12, -O2 -g), and the dataset residuals, PCA and
// PI²-CMA's covariance bound each need it. Behind one out-of-line function it is compiled once per
// build instead of once per unity batch, in each of the five CI builds (docs/ci.md).
#pragma once

#include <Eigen/Core>

namespace exo::learning::detail {

struct SymmetricEigen {
  Eigen::VectorXd values;   // ascending
  Eigen::MatrixXd vectors;  // column k belongs to values(k)
};

// A must be square and symmetric (only its lower triangle is read, as by Eigen's solver).
SymmetricEigen symmetric_eigen(const Eigen::MatrixXd& A);

}  // namespace exo::learning::detail
