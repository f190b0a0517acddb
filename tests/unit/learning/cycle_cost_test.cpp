// Eq. (5) cost: binning by phase fraction, integration J = Σ r dt against the analytic
// integral, robustness, allocation-free accumulation.
#include "exo/learning/cycle_cost.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "exo/core/alloc_guard.hpp"

namespace el = exo::learning;

TEST(CycleCost, IntegratesEq5OverACycleAgainstTheAnalyticIntegral) {
  el::CostParams p;
  p.beta1 = 2.0;
  p.beta2 = 0.5;
  p.beta3 = 0.1;
  p.bins = 4;
  p.dt_s = 1e-3;
  el::CycleCost c(p);
  // T = 5 s cycle: θh − θe = a sin(ωt), θ̇ difference = aω cos(ωt), F = F0 (constant).
  const double T = 5.0, w = 2 * std::numbers::pi / T, a = 0.05, F0 = 1.5;
  const int n = 5000;
  for (int k = 0; k < n; ++k) {
    const double t = (k + 0.5) * p.dt_s;  // midpoint rule: exact enough for smooth integrands
    c.add(t / T, a * std::sin(w * t), 0.0, a * w * std::cos(w * t), 0.0, F0);
  }
  EXPECT_EQ(c.ticks(), static_cast<std::size_t>(n));
  // ∫0^T: β1 a² T/2 + β2 a² ω² T/2 + β3 F0² T.
  const double R =
      p.beta1 * a * a * T / 2 + p.beta2 * a * a * w * w * T / 2 + p.beta3 * F0 * F0 * T;
  EXPECT_NEAR(c.total(), R, 1e-9 * R);
  // Quarter-cycle bins: sin² and cos² integrate to T/8 over every quarter.
  for (std::size_t b = 0; b < 4; ++b) EXPECT_NEAR(c.bins()[b], R / 4, 1e-9 * R) << "bin " << b;
}

TEST(CycleCost, BinsByPhaseFractionAndWraps) {
  el::CostParams p;
  p.beta1 = 1.0;
  p.beta2 = 0.0;
  p.beta3 = 0.0;
  p.bins = 10;
  p.dt_s = 1.0;
  el::CycleCost c(p);
  c.add(0.05, 1.0, 0.0, 0, 0, 0);   // bin 0
  c.add(0.999, 2.0, 0.0, 0, 0, 0);  // bin 9
  c.add(1.25, 3.0, 0.0, 0, 0, 0);   // wraps to 0.25: bin 2
  c.add(-0.05, 1.0, 0.0, 0, 0, 0);  // wraps to 0.95: bin 9
  c.add(std::nan(""), 1.0, 0.0, 0, 0, 0);
  c.add(0.5, INFINITY, 0.0, 0, 0, 0);
  EXPECT_DOUBLE_EQ(c.bins()[0], 1.0);
  EXPECT_DOUBLE_EQ(c.bins()[9], 5.0);
  EXPECT_DOUBLE_EQ(c.bins()[2], 9.0);
  EXPECT_EQ(c.ticks(), 4u);
  EXPECT_EQ(c.rejected(), 2u);
  c.reset();
  EXPECT_EQ(c.total(), 0.0);
}

TEST(CycleCost, ConvergenceThresholdEta) {
  el::CostParams p;
  p.eta = 1.0;
  p.dt_s = 1.0;
  p.beta3 = 0.0;
  el::CycleCost c(p);
  EXPECT_FALSE(c.converged());  // no tick yet
  c.add(0.1, 0.01, 0.0, 0, 0, 0);
  EXPECT_TRUE(c.converged());
  c.add(0.2, 1.0, 0.0, 0, 0, 0);
  EXPECT_FALSE(c.converged());
}

TEST(CycleCost, RejectsBadParameters) {
  el::CostParams p;
  p.bins = 0;
  EXPECT_THROW(el::CycleCost{p}, std::invalid_argument);
  p.bins = el::kMaxCostBins + 1;
  EXPECT_THROW(el::CycleCost{p}, std::invalid_argument);
  p.bins = 10;
  p.beta2 = -1;
  EXPECT_THROW(el::CycleCost{p}, std::invalid_argument);
}

TEST(CycleCost, AddDoesNotAllocate) {
  ASSERT_TRUE(exo::alloc_guard::installed());
  el::CycleCost c(el::CostParams{});
  exo::alloc_guard::reset();
  {
    exo::alloc_guard::Scope s;
    for (int k = 0; k < 10000; ++k) c.add(k / 10000.0, 0.1, 0.05, 0.2, 0.1, 1.0);
    c.reset();
  }
  EXPECT_EQ(exo::alloc_guard::count(), 0u);
}
