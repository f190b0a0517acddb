#include "symmetric_eigen.hpp"

#include <Eigen/Eigenvalues>

namespace exo::learning::detail {

SymmetricEigen symmetric_eigen(const Eigen::MatrixXd& A) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(A);
  return {es.eigenvalues(), es.eigenvectors()};
}

}  // namespace exo::learning::detail
