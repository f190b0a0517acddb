// Query designs and the augmentation step.
#include "exo/learning/dataset.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "exo/learning/rng.hpp"

namespace el = exo::learning;

TEST(Dataset, LatinHypercubeHasOneSamplePerStratumInEachDimension) {
  const Eigen::Vector2d lo(0.2, 0.1), hi(0.9, 0.3);
  const std::size_t M = 97;
  const Eigen::MatrixXd Q = el::design_queries(lo, hi, M, "lhs", 3);
  ASSERT_EQ(Q.rows(), 97);
  for (int d = 0; d < 2; ++d) {
    std::vector<int> hits(M, 0);
    for (Eigen::Index i = 0; i < Q.rows(); ++i) {
      const double u = (Q(i, d) - lo(d)) / (hi(d) - lo(d));
      ASSERT_GE(u, 0.0);
      ASSERT_LT(u, 1.0);
      ++hits[static_cast<std::size_t>(u * static_cast<double>(M))];
    }
    for (int h : hits) EXPECT_EQ(h, 1);
  }
  EXPECT_EQ(Q, el::design_queries(lo, hi, M, "lhs", 3));
  EXPECT_NE(Q, el::design_queries(lo, hi, M, "lhs", 4));
}

TEST(Dataset, GridCoversTheBoxCorners) {
  const Eigen::MatrixXd Q = el::design_queries({0, 0}, {1, 2}, 10, "grid", 0);
  ASSERT_EQ(Q.rows(), 16);
  EXPECT_EQ(Q.col(0).minCoeff(), 0.0);
  EXPECT_EQ(Q.col(1).maxCoeff(), 2.0);
  EXPECT_THROW(el::design_queries({0, 0}, {1, 1}, 10, "sobol", 0), std::invalid_argument);
}

TEST(Dataset, AugmentReproducesTheGprAtTrainingQueriesAndSplitsTheGoal) {
  el::Rng rng(2);
  el::Dataset D;
  D.query.resize(10, 2);
  D.theta.resize(10, 3);
  D.goal.resize(10);
  for (int i = 0; i < 10; ++i) {
    D.query(i, 0) = rng.uniform(0.3, 0.8);
    D.query(i, 1) = rng.uniform(0.1, 0.3);
    for (int j = 0; j < 3; ++j) D.theta(i, j) = (j + 1) * D.query(i, 0) + D.query(i, 1);
    D.goal(i) = 0.5 * D.query(i, 0);
  }
  el::Gpr g;
  Eigen::VectorXd h(4);
  h << 0.0, 0.0, 0.0, std::log(1e-8);
  g.set(D.query, D.outputs(), h, {});
  const el::Dataset S = el::augment(g, D.query);
  EXPECT_LT((S.theta - D.theta).cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_LT((S.goal - D.goal).cwiseAbs().maxCoeff(), 1e-5);
  Eigen::Vector2d lo, hi;
  el::query_box(D, 0.1, lo, hi);
  EXPECT_NEAR(
      lo(0),
      D.query.col(0).minCoeff() - 0.1 * (D.query.col(0).maxCoeff() - D.query.col(0).minCoeff()),
      1e-15);
}
