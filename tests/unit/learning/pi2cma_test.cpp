// PI²-CMA / PI^BB: convergence on standard functions within stated update counts, the
// per-time-step form reducing to the episodic one, Σ staying symmetric positive definite.
#include "exo/learning/pi2cma.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

namespace el = exo::learning;

namespace {

using Fn = std::function<double(const Eigen::VectorXd&)>;

// Runs `updates` updates; the cost is spread evenly over B bins (per-time-step form) so that
// Algorithm 1's cost-to-go machinery is exercised. Returns the cost of the final mean.
double optimise(const Fn& f, el::Pi2CmaParams p, Eigen::VectorXd x0, double lo, double hi,
                int updates, std::uint64_t seed, int bins = 10) {
  const auto d = x0.size();
  std::vector<double> vlo(static_cast<std::size_t>(d), lo), vhi(static_cast<std::size_t>(d), hi);
  el::Pi2Cma opt(p, {x0.data(), static_cast<std::size_t>(d)}, vlo, vhi);
  el::Rng rng(seed);
  const auto K = static_cast<Eigen::Index>(p.rollouts);
  Eigen::MatrixXd X(K, d), C(K, bins);
  Eigen::VectorXd th(d);
  for (int u = 0; u < updates; ++u) {
    for (Eigen::Index k = 0; k < K; ++k) {
      opt.sample(rng, {th.data(), static_cast<std::size_t>(d)});
      X.row(k) = th.transpose();
      C.row(k).setConstant(f(th) / bins);
    }
    opt.update(X, C);
  }
  return f(opt.mean());
}

el::Pi2CmaParams base(std::size_t K) {
  el::Pi2CmaParams p;
  p.rollouts = K;
  p.init_std = 0.2;
  p.min_std = 1e-6;
  p.max_std = 0.5;
  return p;
}

double quadratic(const Eigen::VectorXd& x) {
  double s = 0;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double di = static_cast<double>(i);
    s += (di + 1.0) * (x(i) - 0.3 * di) * (x(i) - 0.3 * di);
  }
  return s;
}

double rosenbrock(const Eigen::VectorXd& x) {
  double s = 0;
  for (Eigen::Index i = 0; i + 1 < x.size(); ++i)
    s += 100.0 * std::pow(x(i + 1) - x(i) * x(i), 2) + std::pow(1.0 - x(i), 2);
  return s;
}

}  // namespace

TEST(Pi2Cma, ConvergesOnQuadratic4dWithin60Updates) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const double c =
        optimise(quadratic, base(10), Eigen::VectorXd::Constant(4, -2.0), -5, 5, 60, seed);
    EXPECT_LT(c, 1e-4) << "seed " << seed;
  }
}

// The full DMP-space dimension (ill-conditioned 1:25): much slower than in 4-D, which is the
// paper's argument for the latent space. A relative eigenvalue floor of ~0.5/d keeps Σ stable.
TEST(Pi2Cma, Quadratic25dCostFalls100FoldWithin150Updates) {
  auto p = base(15);
  p.min_eig_ratio = 0.02;
  const double c0 = quadratic(Eigen::VectorXd::Zero(25));
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const double c = optimise(quadratic, p, Eigen::VectorXd::Zero(25), -5, 10, 150, seed);
    EXPECT_LT(c, 0.01 * c0) << "seed " << seed;
  }
}

TEST(Pi2Cma, ConvergesOnRosenbrock4dWithin1000Updates) {
  int ok = 0;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const double c = optimise(rosenbrock, base(10), Eigen::VectorXd::Zero(4), -5, 5, 1000, seed);
    ok += c < 0.1 ? 1 : 0;  // from f(0) = 3, along the curved valley
  }
  EXPECT_GE(ok, 4) << "Rosenbrock 4-D reached f < 0.1 in " << ok << "/5 seeds";
}

TEST(Pi2Cma, ConvergesOnNoisyQuadraticWithin80Updates) {
  el::Rng noise(99);
  const Fn noisy = [&](const Eigen::VectorXd& x) {
    return quadratic(x) + 0.01 * std::abs(noise.normal());
  };
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const double c = optimise(noisy, base(10), Eigen::VectorXd::Constant(4, 2.0), -5, 5, 80, seed);
    // The mean's true cost is below the noise scale.
    EXPECT_LT(c - 0.01, 0.05) << "seed " << seed;
  }
}

TEST(Pi2Cma, PiBBAlsoConverges) {
  auto p = base(10);
  p.variant = el::Pi2Variant::kPiBB;
  EXPECT_LT(optimise(quadratic, p, Eigen::VectorXd::Constant(4, -2.0), -5, 5, 60, 1), 1e-4);
}

TEST(Pi2Cma, PerTimeStepReducesToEpisodicWhenCostIsAtTheEnd) {
  el::Rng rng(4);
  const std::vector<double> x0{0.1, -0.2, 0.3}, lo(3, -1.0), hi(3, 1.0);
  auto p = base(6);
  el::Pi2Cma a(p, x0, lo, hi);
  p.variant = el::Pi2Variant::kPiBB;
  el::Pi2Cma b(p, x0, lo, hi);
  for (int u = 0; u < 5; ++u) {
    Eigen::MatrixXd X(6, 3), C = Eigen::MatrixXd::Zero(6, 25), Ce(6, 1);
    for (int k = 0; k < 6; ++k) {
      Eigen::VectorXd th(3);
      a.sample(rng, {th.data(), 3});
      X.row(k) = th.transpose();
      C(k, 24) = th.squaredNorm() + rng.uniform();
      Ce(k, 0) = C(k, 24);
    }
    a.update(X, C);
    b.update(X, Ce);
    EXPECT_LT((a.mean() - b.mean()).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LT((a.covariance() - b.covariance()).cwiseAbs().maxCoeff(), 1e-14);
  }
  // And with the cost in the last bin, the per-step probabilities equal the episodic ones at
  // every step, computed here independently: exp(−h (S − min)/(max − min)) normalised.
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(4, 8);
  C.col(7) << 3.0, 1.0, 2.0, 5.0;
  const Eigen::MatrixXd P = el::Pi2Cma::probabilities(C, 10.0);
  Eigen::VectorXd ref(4);
  for (int k = 0; k < 4; ++k) ref(k) = std::exp(-10.0 * (C(k, 7) - 1.0) / 4.0);
  ref /= ref.sum();
  for (int i = 0; i < 8; ++i) EXPECT_LT((P.col(i) - ref).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(Pi2Cma, CostToGoUsesOnlyLaterBins) {
  // Rollout 0 is cheap early and expensive late; rollout 1 the opposite. At the first bin both
  // totals are equal (uniform), at the last bin only the late cost counts.
  Eigen::MatrixXd C(2, 2);
  C << 0.0, 2.0, 2.0, 0.0;
  const Eigen::MatrixXd P = el::Pi2Cma::probabilities(C, 10.0);
  EXPECT_DOUBLE_EQ(P(0, 0), 0.5);
  EXPECT_NEAR(P(1, 1), 1.0 / (1.0 + std::exp(-10.0)), 1e-15);
}

TEST(Pi2Cma, TemporalAveragingWeightsFollowAlgorithm1) {
  // Two rollouts, B = 3. Independent computation of θ_new = Σ_i (B − i) θ_i / Σ (B − l).
  const std::vector<double> x0{0.0}, lo{-10.0}, hi{10.0};
  auto p = base(2);
  p.adapt_covariance = false;
  el::Pi2Cma a(p, x0, lo, hi);
  Eigen::MatrixXd X(2, 1), C(2, 3);
  X << 1.0, 3.0;
  C << 1.0, 0.0, 2.0, 0.0, 1.0, 1.0;  // S: [3,2,2] and [2,2,1]
  a.update(X, C);
  const double h = 10.0;
  auto w0 = [&](double s0, double s1) {  // P of rollout 0 at one step
    if (s0 == s1) return 0.5;
    const double mn = std::min(s0, s1), mx = std::max(s0, s1);
    const double e0 = std::exp(-h * (s0 - mn) / (mx - mn)),
                 e1 = std::exp(-h * (s1 - mn) / (mx - mn));
    return e0 / (e0 + e1);
  };
  const double p0[3] = {w0(3, 2), w0(2, 2), w0(2, 1)};
  double num = 0, den = 0;
  for (int i = 0; i < 3; ++i) {
    num += (3 - i) * (p0[i] * 1.0 + (1 - p0[i]) * 3.0);
    den += 3 - i;
  }
  EXPECT_NEAR(a.mean()(0), num / den, 1e-14);
}

TEST(Pi2Cma, CovarianceStaysSymmetricPositiveDefiniteAndBounded) {
  auto p = base(8);
  p.min_std = 0.01;
  p.max_std = 0.2;
  const std::vector<double> x0(4, 0.0), lo(4, -2.0), hi(4, 2.0);
  el::Pi2Cma o(p, x0, lo, hi);
  el::Rng rng(3);
  for (int u = 0; u < 100; ++u) {
    Eigen::MatrixXd X(8, 4), C(8, 5);
    for (int k = 0; k < 8; ++k) {
      Eigen::VectorXd th(4);
      o.sample(rng, {th.data(), 4});
      X.row(k) = th.transpose();
      for (int b = 0; b < 5; ++b) C(k, b) = rosenbrock(th) * (b + 1) + rng.uniform();
      for (int j = 0; j < 4; ++j) {
        EXPECT_GE(th(j), -2.0);
        EXPECT_LE(th(j), 2.0);
      }
    }
    o.update(X, C);
    const Eigen::MatrixXd& S = o.covariance();
    ASSERT_EQ(S, S.transpose()) << "update " << u;
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(S / 16.0);  // box-normalised (range 4)
    EXPECT_GE(es.eigenvalues().minCoeff(), 0.01 * 0.01 * (1 - 1e-9));
    EXPECT_LE(es.eigenvalues().maxCoeff(), 0.2 * 0.2 * (1 + 1e-9));
    EXPECT_EQ(Eigen::LLT<Eigen::MatrixXd>(S).info(), Eigen::Success);
  }
}

TEST(Pi2Cma, ReuseKeepsTheBestRolloutsOfThePreviousBatch) {
  const std::vector<double> x0{0.0}, lo{-10.0}, hi{10.0};
  auto p = base(3);
  p.reuse = 1;
  el::Pi2Cma a(p, x0, lo, hi);
  Eigen::MatrixXd X(3, 1), C(3, 1);
  X << 1.0, 2.0, 3.0;
  C << 0.0, 5.0, 9.0;
  a.update(X, C);
  X << 4.0, 5.0, 6.0;
  C << 1.0, 1.0, 1.0;  // worse than the kept rollout (cost 0 at θ = 1)
  a.update(X, C);
  ASSERT_EQ(a.last_weights().size(), 4);
  EXPECT_GT(a.last_weights()(3), 0.99);  // the reused rollout dominates
  EXPECT_LT(a.mean()(0), 1.1);
}

TEST(Pi2Cma, SamplingIsReproducibleForASeed) {
  const std::vector<double> x0{0.0, 0.0}, lo{-1.0, -1.0}, hi{1.0, 1.0};
  el::Pi2Cma a(base(4), x0, lo, hi);
  el::Rng r1(5), r2(5);
  double t1[2], t2[2];
  for (int i = 0; i < 10; ++i) {
    a.sample(r1, t1);
    a.sample(r2, t2);
    EXPECT_EQ(t1[0], t2[0]);
    EXPECT_EQ(t1[1], t2[1]);
  }
}
