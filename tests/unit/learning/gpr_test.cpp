// GPR against scikit-learn (fixed hyperparameters), analytic LML gradient against finite
// differences, ML-II fit improves the likelihood, predict() allocates nothing.
#include "exo/learning/gpr.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "exo/core/alloc_guard.hpp"
#include "exo/learning/rng.hpp"
#include "test_util.hpp"

namespace el = exo::learning;

namespace {

struct Data {
  Eigen::MatrixXd X, Y, Q;
};

// A smooth 2-D → 5-D map with noise, on an (A, f)-like box with very different input scales.
Data make_data(int n, int nq, std::uint64_t seed) {
  el::Rng rng(seed);
  Data d;
  d.X.resize(n, 2);
  d.Y.resize(n, 5);
  d.Q.resize(nq, 2);
  for (int i = 0; i < n; ++i) {
    d.X(i, 0) = rng.uniform(0.3, 0.9);  // amplitude [rad]
    d.X(i, 1) = rng.uniform(0.1, 0.3);  // frequency [Hz]
  }
  for (int i = 0; i < nq; ++i) {
    d.Q(i, 0) = rng.uniform(0.25, 0.95);
    d.Q(i, 1) = rng.uniform(0.08, 0.32);
  }
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < 5; ++j)
      d.Y(i, j) = (j + 1) * std::sin(3.0 * d.X(i, 0) + 10.0 * j * d.X(i, 1)) + 0.3 * j +
                  0.01 * rng.normal();
  return d;
}

// Writes the data for sklearn_gpr_ref.py, runs it, returns its output (status 3: no sklearn).
std::string run_reference(const Data& d, const Eigen::VectorXd& hyp, bool normalize_inputs,
                          const char* mode, int& status) {
  const auto file = std::filesystem::temp_directory_path() /
                    ("exo_gpr_ref_" + std::to_string(::getpid()) + ".txt");
  {
    std::ofstream f(file);
    f.precision(17);
    f << d.X.rows() << ' ' << 2 << ' ' << d.Y.cols() << ' ' << d.Q.rows() << '\n';
    for (int i = 0; i < 4; ++i) f << hyp(i) << ' ';
    f << '\n';
    for (int i = 0; i < d.X.rows(); ++i) f << d.X(i, 0) << ' ' << d.X(i, 1) << '\n';
    for (int i = 0; i < d.Y.rows(); ++i) {
      for (int j = 0; j < d.Y.cols(); ++j) f << d.Y(i, j) << ' ';
      f << '\n';
    }
    for (int i = 0; i < d.Q.rows(); ++i) f << d.Q(i, 0) << ' ' << d.Q(i, 1) << '\n';
    f << (normalize_inputs ? 1 : 0) << '\n';
  }
  const std::string out =
      el::test::run(std::string(EXO_SYSTEM_PYTHON) + " " + EXO_LEARNING_TEST_DIR +
                        "/sklearn_gpr_ref.py " + file.string() + " " + mode + " 2>&1",
                    status);
  std::filesystem::remove(file);
  if (status == 127 || status == -1) status = 3;
  return out;
}

void compare_with_sklearn(bool normalize_inputs) {
  const Data d = make_data(18, 7, 42);
  Eigen::VectorXd hyp(4);
  hyp << std::log(1.7), std::log(normalize_inputs ? 0.9 : 0.2),
      std::log(normalize_inputs ? 1.3 : 0.07), std::log(2e-3);
  el::GprParams gp;
  gp.normalize_inputs = normalize_inputs;
  el::Gpr gpr;
  gpr.set(d.X, d.Y, hyp, gp);

  int status = 0;
  const std::string out = run_reference(d, hyp, normalize_inputs, "fixed", status);
  if (status == 3)
    GTEST_SKIP() << "no independent reference: " << EXO_SYSTEM_PYTHON
                 << " with scikit-learn is not available (" << out << ")";
  ASSERT_EQ(status, 0) << out;
  std::istringstream in(out);
  double lml_ref = 0.0;
  in >> lml_ref;
  EXPECT_NEAR(gpr.log_marginal_likelihood(), lml_ref, 1e-8 * std::max(1.0, std::abs(lml_ref)));
  std::vector<double> mean(5);
  for (int i = 0; i < d.Q.rows(); ++i) {
    const double q[2] = {d.Q(i, 0), d.Q(i, 1)};
    const double var = gpr.predict(q, mean);
    std::vector<double> m_ref(5), s_ref(5);
    for (auto& v : m_ref) in >> v;
    for (auto& v : s_ref) in >> v;
    ASSERT_TRUE(in) << "short reference output:\n" << out;
    for (int j = 0; j < 5; ++j) {
      EXPECT_NEAR(mean[static_cast<std::size_t>(j)], m_ref[static_cast<std::size_t>(j)], 1e-8)
          << "query " << i << " output " << j;
      // sklearn's std includes the white-noise term and is in output units.
      const double s = std::sqrt((var + gpr.noise_variance())) * gpr.output_scale()(j);
      EXPECT_NEAR(s, s_ref[static_cast<std::size_t>(j)], 1e-8) << "query " << i << " output " << j;
    }
  }
}

}  // namespace

TEST(Gpr, MatchesSklearnRawInputs) { compare_with_sklearn(false); }
TEST(Gpr, MatchesSklearnNormalisedInputs) { compare_with_sklearn(true); }

TEST(Gpr, LmlGradientMatchesFiniteDifferences) {
  const Data d = make_data(15, 1, 7);
  el::Gpr gpr;
  Eigen::VectorXd h(4);
  h << std::log(0.8), std::log(0.6), std::log(1.9), std::log(5e-3);
  gpr.set(d.X, d.Y, h, {});
  Eigen::VectorXd g;
  gpr.log_marginal_likelihood(h, &g);
  for (int j = 0; j < 4; ++j) {
    const double e = 1e-6;
    Eigen::VectorXd hp = h, hm = h;
    hp(j) += e;
    hm(j) -= e;
    const double fd = (gpr.log_marginal_likelihood(hp) - gpr.log_marginal_likelihood(hm)) / (2 * e);
    EXPECT_NEAR(g(j), fd, 1e-5 * std::max(1.0, std::abs(fd))) << "hyperparameter " << j;
  }
}

TEST(Gpr, FitMaximisesLikelihoodAndInterpolates) {
  const Data d = make_data(30, 1, 11);
  el::Gpr gpr;
  Eigen::VectorXd h0(4);
  h0 << 0.0, 0.0, 0.0, std::log(1e-3);
  gpr.set(d.X, d.Y, h0, {});
  const double lml0 = gpr.log_marginal_likelihood();
  gpr.fit(d.X, d.Y, {});
  EXPECT_GT(gpr.log_marginal_likelihood(), lml0);
  // At the optimum the gradient vanishes (interior optimum expected for this data).
  Eigen::VectorXd g;
  gpr.log_marginal_likelihood(gpr.log_hyper(), &g);
  EXPECT_LT(g.lpNorm<Eigen::Infinity>(), 1e-3 * std::abs(gpr.log_marginal_likelihood()));
  // Our optimum is at least as good as sklearn's L-BFGS-B with 10 restarts on the same data.
  int status = 0;
  const std::string out = run_reference(d, h0, true, "fit", status);
  if (status == 3) GTEST_SKIP() << "no sklearn reference for the ML-II optimum: " << out;
  ASSERT_EQ(status, 0) << out;
  const double lml_ref = std::stod(out);
  EXPECT_GE(gpr.log_marginal_likelihood(), lml_ref - 1e-6 * std::abs(lml_ref));
}

TEST(Gpr, PredictDoesNotAllocate) {
  ASSERT_TRUE(exo::alloc_guard::installed());
  const Data d = make_data(40, 3, 3);
  el::Gpr gpr;
  gpr.fit(d.X, d.Y, {});
  std::array<double, 5> mean{};
  const double q[2] = {0.5, 0.2};
  exo::alloc_guard::reset();
  double v = 0.0;
  {
    exo::alloc_guard::Scope s;
    for (int i = 0; i < 100; ++i) v += gpr.predict(q, mean);
  }
  EXPECT_EQ(exo::alloc_guard::count(), 0u);
  EXPECT_TRUE(std::isfinite(v));
}
