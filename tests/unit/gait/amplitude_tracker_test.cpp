#include "exo/gait/amplitude_tracker.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "exo/core/alloc_guard.hpp"

namespace amplitude_tracker_test {
using exo::gait::AmplitudeTracker;
using exo::gait::AmplitudeTrackerParams;
constexpr double kCycle = 2.0 * std::numbers::pi;
constexpr double kDt = 1e-3;

// The closed form the recursion must equal: weighted least squares with weights
// (1 − λ) λ^(n−1−s) and the prior κ on r = 1, summed directly over the whole history.
double batch_estimate(const std::vector<double>& x, const std::vector<double>& m, double f,
                      const AmplitudeTrackerParams& p) {
  const double lam = std::exp(-kDt * f / p.tau_cycles);
  double sxx = 0.0, sxm = 0.0;
  const std::size_t n = x.size();
  for (std::size_t s = 0; s < n; ++s) {
    const double w = (1.0 - lam) * std::pow(lam, static_cast<double>(n - 1 - s));
    sxx += w * x[s] * x[s];
    sxm += w * x[s] * m[s];
  }
  return (sxm + p.prior_rad2) / (sxx + p.prior_rad2);
}
}  // namespace amplitude_tracker_test

using namespace amplitude_tracker_test;

TEST(AmplitudeTracker, EqualsTheDirectWeightedLeastSquares) {
  AmplitudeTrackerParams p;
  p.scale_min = 0.3;
  p.scale_max = 2.0;  // no clamping here
  AmplitudeTracker t(p);
  const double f = 0.2;
  std::vector<double> x, m;
  for (int k = 0; k < 3000; ++k) {
    const double ph = kCycle * f * kDt * k;
    x.push_back(0.45 * std::sin(ph) + 0.1 * std::sin(2.0 * ph));
    // The wearer's scale drifts from 1.0 to 1.15, plus a shape the scale cannot explain.
    const double r = 1.0 + 0.15 * k / 3000.0;
    m.push_back(r * x.back() + 0.01 * std::cos(3.0 * ph));
    t.update(x.back(), m.back(), f, kDt);
  }
  EXPECT_NEAR(t.scale(), batch_estimate(x, m, f, p), 1e-9);
}

TEST(AmplitudeTracker, StepInScaleSettlesWithTheForgettingTimeConstant) {
  // Constant x: the exponential means are first-order lags, so the exact discrete answer is
  // sxx = x², sxm = x² (1 + Δ (1 − λ^n)) after n ticks of m = (1 + Δ) x.
  AmplitudeTrackerParams p;
  AmplitudeTracker t(p);
  const double f = 0.1, x = 0.3, step = 0.1;
  for (int k = 0; k < 100000; ++k) t.update(x, x, f, kDt);  // primed at r = 1
  EXPECT_NEAR(t.scale(), 1.0, 1e-12);
  const double lam = std::exp(-kDt * f / p.tau_cycles);
  const int n_tau = static_cast<int>(std::lround(p.tau_cycles / f / kDt));  // one time constant
  for (int k = 0; k < n_tau; ++k) t.update(x, (1.0 + step) * x, f, kDt);
  const double sxm = x * x * (1.0 + step * (1.0 - std::pow(lam, n_tau)));
  EXPECT_NEAR(t.scale(), (sxm + p.prior_rad2) / (x * x + p.prior_rad2), 1e-12);
  // One time constant: 1 − 1/e of the step, less the prior's share.
  EXPECT_NEAR(t.scale() - 1.0, step * (1.0 - std::exp(-1.0)) * x * x / (x * x + p.prior_rad2),
              1e-6);
  for (int k = 0; k < 10 * n_tau; ++k) t.update(x, (1.0 + step) * x, f, kDt);
  EXPECT_NEAR(t.scale(), 1.0 + step * x * x / (x * x + p.prior_rad2), 1e-5);
}

TEST(AmplitudeTracker, WindowIsCountedInCyclesSoEveryCadenceSettlesAlike) {
  // The same number of cycles at 0.1 and 1 Hz (10× the ticks at the slower cadence) gives the
  // same estimate, to the discretisation of the slower one.
  auto run = [](double f) {
    AmplitudeTracker t(AmplitudeTrackerParams{});
    const int n = static_cast<int>(std::lround(0.35 / (f * kDt)));  // 0.35 cycle
    for (int k = 0; k < n; ++k) {
      const double x = 0.4 * std::sin(kCycle * f * kDt * k + 0.3);
      t.update(x, 1.12 * x, f, kDt);
    }
    return t.scale();
  };
  EXPECT_GT(run(0.1), 1.05);
  EXPECT_NEAR(run(0.1), run(1.0), 2e-3);
}

TEST(AmplitudeTracker, PriorHoldsOneWithoutInformationAndClampsBoundTheScale) {
  AmplitudeTrackerParams p;
  {
    AmplitudeTracker t(p);
    for (int k = 0; k < 5000; ++k) t.update(0.0, 0.2, 0.2, kDt);  // x = 0 says nothing about r
    EXPECT_DOUBLE_EQ(t.scale(), 1.0);
  }
  {
    AmplitudeTracker t(p);
    for (int k = 0; k < 5000; ++k) t.update(0.4, 1.2, 0.2, kDt);  // wearer at 3× the cycle
    EXPECT_DOUBLE_EQ(t.scale(), p.scale_max);
    for (int k = 0; k < 5000; ++k) t.update(0.4, 0.0, 0.2, kDt);  // wearer still
    EXPECT_DOUBLE_EQ(t.scale(), p.scale_min);
  }
}

TEST(AmplitudeTracker, NonFiniteInputsLeaveTheEstimateAndDisabledIsOne) {
  AmplitudeTrackerParams p;
  AmplitudeTracker t(p);
  for (int k = 0; k < 3000; ++k) t.update(0.4, 0.44, 0.2, kDt);
  const double r = t.scale();
  ASSERT_GT(r, 1.05);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(t.update(nan, 0.4, 0.2, kDt), r);
  EXPECT_EQ(t.update(0.4, std::numeric_limits<double>::infinity(), 0.2, kDt), r);
  EXPECT_EQ(t.update(0.4, 0.4, 0.0, kDt), r);
  EXPECT_TRUE(std::isfinite(t.update(0.4, 0.44, 0.2, kDt)));
  t.reset();
  EXPECT_EQ(t.scale(), 1.0);
  p.enabled = false;
  AmplitudeTracker off(p);
  for (int k = 0; k < 3000; ++k) off.update(0.4, 0.44, 0.2, kDt);
  EXPECT_EQ(off.scale(), 1.0);
}

TEST(AmplitudeTracker, UpdateAllocatesNothing) {
  ASSERT_TRUE(exo::alloc_guard::installed());
  AmplitudeTracker t(AmplitudeTrackerParams{});
  exo::alloc_guard::reset();
  exo::alloc_guard::arm();
  for (int k = 0; k < 100000; ++k) {
    const double x = 0.4 * std::sin(kCycle * 0.2 * kDt * k);
    t.update(x, 1.05 * x, 0.2, kDt);
  }
  exo::alloc_guard::disarm();
  EXPECT_EQ(exo::alloc_guard::count(), 0u);
}
