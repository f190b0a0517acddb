#include "exo/control/low_pass.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>

#include "exo/control/velocity_estimator.hpp"

namespace {
using exo::control::LowPass2;

// Steady-state gain of the filter at f, measured by simulation (sinusoid, skip the transient).
double measured_gain(double fc, double f, double dt) {
  LowPass2 lp(fc, dt);
  const int n = static_cast<int>(20.0 / (f * dt));
  double peak = 0.0;
  for (int k = 0; k < n; ++k) {
    const double y = lp.step(std::sin(2 * std::numbers::pi * f * k * dt));
    if (k > n / 2) peak = std::max(peak, std::fabs(y));
  }
  return peak;
}
}  // namespace

TEST(LowPass2, MatchesButterworthMagnitude) {
  // Analog Butterworth |H| = 1/sqrt(1 + (f/fc)^4); bilinear warping is small well below Nyquist.
  constexpr double dt = 1e-3, fc = 20.0;
  for (double f : {2.0, 10.0, 20.0, 40.0}) {
    const double ref = 1.0 / std::sqrt(1.0 + std::pow(f / fc, 4));
    EXPECT_NEAR(measured_gain(fc, f, dt), ref, 0.02) << f;
  }
  EXPECT_NEAR(measured_gain(fc, fc, dt), std::sqrt(0.5), 0.005);  // pre-warped: exact at fc
}

TEST(LowPass2, NyquistIsRejectedAndResetIsSteadyState) {
  LowPass2 lp(20.0, 1e-3);
  double y = 0.0;
  for (int k = 0; k < 2000; ++k) y = lp.step(k % 2 == 0 ? 1.0 : -1.0);
  EXPECT_LT(std::fabs(y), 1e-6);
  lp.reset(3.5);
  for (int k = 0; k < 10; ++k) EXPECT_NEAR(lp.step(3.5), 3.5, 1e-12);
  EXPECT_THROW(LowPass2(600.0, 1e-3), std::invalid_argument);
  EXPECT_THROW(LowPass2(0.0, 1e-3), std::invalid_argument);
}

TEST(VelocityEstimator, TracksSineWithSmallLagAndRejectsQuantization) {
  exo::control::VelocityFilterParams p;
  exo::control::VelocityEstimator est(p);
  constexpr double dt = 1e-3, w = 2 * std::numbers::pi * 0.2, a = 0.5236;
  constexpr double step = 2 * std::numbers::pi / (2048.0 * 4.0 * 100.0);
  est.reset(0.0, 0.0);
  double err2 = 0.0;
  int n = 0;
  for (int k = 1; k < 10000; ++k) {
    const double t = k * dt;
    const double q = std::round(a * (1 - std::cos(w * t)) / step) * step;
    const double v = est.step(q);
    if (k > 1000) {
      err2 += std::pow(v - a * w * std::sin(w * t), 2);
      ++n;
    }
  }
  // Lag ≈ 2.6 ms (filter group delay + half sample) × q̈ ≤ 0.83 rad/s² → ≈ 2 mrad/s, plus noise.
  EXPECT_LT(std::sqrt(err2 / n), 3e-3);
}
