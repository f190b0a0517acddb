// Grünwald–Letnikov operator against closed forms of the Riemann–Liouville derivative/integral
// (lower terminal 0), which GL approximates to first order in h:
//   D^α t   = t^{1−α}/Γ(2−α)         D^α t² = 2 t^{2−α}/Γ(3−α)
//   D^α e^t = Σ_k t^{k−α}/Γ(k+1−α)   (= t^{−α} E_{1,1−α}(t), Mittag-Leffler)
//   D^α sin t = Σ_k (−1)^k t^{2k+1−α}/Γ(2k+2−α)
//   I^p 1   = t^p/Γ(p+1)
#include "exo/control/gl_fractional.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <stdexcept>
#include <vector>

namespace {
using exo::control::GlFractional;
using exo::control::kGlMaxWindow;

// Runs GL on x(t_j), j = 0..k with t_j = j h and returns the value at t_k = t.
double gl_at(double order, double h, std::size_t window, const std::function<double(double)>& x,
             double t) {
  GlFractional d(order, h, window);
  const auto k = static_cast<long>(std::lround(t / h));
  double y = 0.0;
  for (long j = 0; j <= k; ++j) y = d.step(x(static_cast<double>(j) * h));
  return y;
}

double rl_exp(double a, double t) {
  double s = 0.0;
  for (int k = 0; k < 60; ++k) s += std::pow(t, k - a) / std::tgamma(k + 1 - a);
  return s;
}
double rl_sin(double a, double t) {
  double s = 0.0;
  for (int k = 0; k < 40; ++k) {
    s += (k % 2 == 0 ? 1.0 : -1.0) * std::pow(t, 2 * k + 1 - a) / std::tgamma(2 * k + 2 - a);
  }
  return s;
}

struct Case {
  const char* name;
  std::function<double(double)> x;
  std::function<double(double, double)> exact;  // (alpha, t)
};

const Case kCases[] = {
    {"t", [](double t) { return t; },
     [](double a, double t) { return std::pow(t, 1 - a) / std::tgamma(2 - a); }},
    {"t^2", [](double t) { return t * t; },
     [](double a, double t) { return 2 * std::pow(t, 2 - a) / std::tgamma(3 - a); }},
    {"exp", [](double t) { return std::exp(t); }, rl_exp},
    {"sin", [](double t) { return std::sin(t); }, rl_sin},
};
}  // namespace

// Tolerance: with the whole history inside the window (t = 2 s, h = 1 ms, W = 4096) only the
// O(h) GL discretisation error remains. Stated bound: |error| < 2e-3·max(1, |exact|), and the
// error halves (ratio 1.7–2.3) when h halves, i.e. first order as theory says.
TEST(GlFractional, DerivativeMatchesClosedFormsAndIsFirstOrder) {
  constexpr double t = 2.0;
  for (const auto& c : kCases) {
    for (double a : {0.3, 0.5, 0.8}) {
      const double ref = c.exact(a, t);
      const double e1 = gl_at(a, 1e-3, kGlMaxWindow, c.x, t) - ref;
      const double e2 = gl_at(a, 5e-4, kGlMaxWindow, c.x, t) - ref;
      std::printf("D^%.1f %-4s at t=2: exact %+.6f, GL error %.2e (h=1ms) %.2e (h=0.5ms)\n", a,
                  c.name, ref, e1, e2);
      EXPECT_LT(std::fabs(e1), 2e-3 * std::max(1.0, std::fabs(ref))) << c.name << " alpha=" << a;
      const double ratio = e1 / e2;
      EXPECT_GT(ratio, 1.7) << c.name << " alpha=" << a;
      EXPECT_LT(ratio, 2.3) << c.name << " alpha=" << a;
    }
  }
}

// O(h/t) relative error: stated bound 5e-3 relative for t >= 0.5 s at h = 1 ms.
TEST(GlFractional, IntegralOfConstantIsPowerLaw) {
  for (double p : {0.2, 0.3, 0.5, 0.8, 1.5}) {
    for (double t : {0.5, 1.0, 3.0}) {
      const double ref = std::pow(t, p) / std::tgamma(p + 1);
      const double got = gl_at(
          -p, 1e-3, kGlMaxWindow, [](double) { return 1.0; }, t);
      EXPECT_NEAR(got / ref, 1.0, 5e-3) << "p=" << p << " t=" << t;
    }
  }
}

TEST(GlFractional, IntegralOfSinMatchesClosedForm) {
  // I^p sin = D^{−p} sin: the same series with a = −p.
  for (double p : {0.2, 0.5}) {
    const double ref = rl_sin(-p, 2.0);
    EXPECT_NEAR(gl_at(
                    -p, 1e-3, kGlMaxWindow, [](double t) { return std::sin(t); }, 2.0),
                ref, 2e-3 * std::fabs(ref));
  }
}

TEST(GlFractional, CoefficientsAreSignedBinomials) {
  // c_j = (−1)^j C(p, j) = Γ(j − p) / (Γ(−p) Γ(j + 1)) for non-integer p.
  for (double p : {0.8, -0.2, 0.3, -1.5}) {
    GlFractional d(p, 1e-3, 64);
    for (std::size_t j = 0; j < 40; ++j) {
      const double jd = static_cast<double>(j);
      const double ref = std::tgamma(jd - p) / (std::tgamma(-p) * std::tgamma(jd + 1));
      EXPECT_NEAR(d.coefficient(j), ref, 1e-12 * std::max(1.0, std::fabs(ref))) << p << " " << j;
    }
  }
}

TEST(GlFractional, OrderOneIsTheFirstDifference) {
  // p = 1: c = (1, −1, 0, 0, ...), exactly the backward difference. p → 1: the deviation from the
  // difference shrinks in proportion to 1 − p (tail weights and h^{−p} are both 1 + O(1 − p)).
  auto x = [](int k) { return std::sin(0.004 * k) + 0.3 * std::cos(0.011 * k); };
  double max_dev[4] = {0, 0, 0, 0};
  const double orders[4] = {1.0, 0.9999, 0.999, 0.99};
  for (int i = 0; i < 4; ++i) {
    GlFractional d(orders[i], 1e-3, 1200);
    double prev = 0.0;
    for (int k = 0; k < 3000; ++k) {
      const double fd = (x(k) - prev) / 1e-3;
      const double y = d.step(x(k));
      if (k > 200) max_dev[i] = std::max(max_dev[i], std::fabs(y - fd));
      prev = x(k);
    }
  }
  std::printf("max |D^p x - diff|: p=1 %.3g, 0.9999 %.3g, 0.999 %.3g, 0.99 %.3g\n", max_dev[0],
              max_dev[1], max_dev[2], max_dev[3]);
  EXPECT_LT(max_dev[0], 1e-9);
  for (int i = 1; i < 3; ++i) {
    const double ratio = max_dev[i + 1] / max_dev[i];
    EXPECT_GT(ratio, 5.0) << orders[i];
    EXPECT_LT(ratio, 15.0) << orders[i];
  }
  EXPECT_LT(max_dev[1], 2e-3);
}

TEST(GlFractional, ShortMemoryErrorWithinPodlubnyBound) {
  // Truncating the derivative's memory to L seconds errs by at most M L^{−α}/|Γ(1−α)|
  // (Podlubny 1999, §7.3), M = sup|x|. Checked for sin t at t = 8 s with L = 1 s and 2 s.
  constexpr double t = 8.0, h = 1e-3;
  for (double a : {0.3, 0.5, 0.8}) {
    const double ref = rl_sin(a, t);
    for (std::size_t w : {1000u, 2000u}) {
      const double got = gl_at(
          a, h, w, [](double s) { return std::sin(s); }, t);
      const double bound = std::pow(static_cast<double>(w) * h, -a) / std::fabs(std::tgamma(1 - a));
      EXPECT_LT(std::fabs(got - ref), bound + 5e-3) << "alpha=" << a << " W=" << w;
    }
  }
}

TEST(GlFractional, IdentityDifferenceOfIntegralGivesDerivative) {
  // D^α x ≈ (I_k − I_{k−1})/h with I = D^{α−1}x over the same window: equal up to the single
  // tail term c^{(α−1)}_{W−1} x_{k−W}/h^α.
  constexpr double h = 1e-3;
  constexpr std::size_t w = 1200;
  GlFractional integ(-0.2, h, w), deriv(0.8, h, w);
  double i_prev = 0.0, x_old_tail = 0.0;
  std::vector<double> xs;
  for (int k = 0; k < 4000; ++k) {
    const double x = std::sin(1.3 * k * h) * std::exp(-0.1 * k * h);
    xs.push_back(x);
    const double i = integ.step(x);
    const double dd = deriv.step(x);
    x_old_tail = (k >= static_cast<int>(w)) ? xs[static_cast<std::size_t>(k) - w] : 0.0;
    const double tail = integ.coefficient(w - 1) * x_old_tail * std::pow(h, -0.8);
    EXPECT_NEAR((i - i_prev) / h - dd, -tail, 1e-9);
    i_prev = i;
  }
}

TEST(GlFractional, RejectsBadArguments) {
  EXPECT_THROW(GlFractional(2.0, 1e-3, 10), std::invalid_argument);
  EXPECT_THROW(GlFractional(-2.5, 1e-3, 10), std::invalid_argument);
  EXPECT_THROW(GlFractional(0.5, 0.0, 10), std::invalid_argument);
  EXPECT_THROW(GlFractional(0.5, 1e-3, 0), std::invalid_argument);
  EXPECT_THROW(GlFractional(0.5, 1e-3, kGlMaxWindow + 1), std::invalid_argument);
  EXPECT_NO_THROW(GlFractional(0.5, 1e-3, kGlMaxWindow));
}

TEST(GlFractional, ResetForgetsHistory) {
  GlFractional d(0.5, 1e-3, 100);
  for (int k = 0; k < 50; ++k) d.step(1.0);
  d.reset();
  GlFractional fresh(0.5, 1e-3, 100);
  for (int k = 0; k < 150; ++k) EXPECT_EQ(d.step(0.01 * k), fresh.step(0.01 * k));
}
