// Real-time properties of the controller step: no allocation, bumpless start, input faults.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>

#include "closed_loop.hpp"
#include "exo/control/sensitivity_amplification.hpp"
#include "exo/core/alloc_guard.hpp"

namespace {
using namespace exo::control;
using namespace exo::control::test;
}  // namespace

TEST(TdeCfontsmRt, StepDoesNotAllocate) {
  ASSERT_TRUE(exo::alloc_guard::installed()) << "exo_alloc_guard hooks not linked";
  auto ctl = std::make_unique<TdeCfontsm>(TdeCfontsmParams{});
  VelocityEstimator vel(VelocityFilterParams{});
  SensitivityAmplification sac(SacParams{});
  KneeModel m;
  KneeTrajectory tr;
  KneeState x;
  ctl->reset(0.0, 0.0);
  vel.reset(0.0, 0.0);
  double sink = 0.0;
  exo::alloc_guard::reset();
  {
    exo::alloc_guard::Scope armed;
    for (int k = 0; k < 20000; ++k) {  // 20 s: the GL ring wraps many times
      const double t = k * 1e-3;
      const double q = quantize(x.q);
      const double qd = vel.step(q);
      const double tau = ctl->step({tr.q(t), tr.qd(t), tr.qdd(t), q, qd});
      sink += sac.step(q, qd, 0.0) + ctl->sliding_variable() + ctl->tde_estimate();
      rk4_hold(m, x, tau, 1e-3, 2);
    }
  }
  EXPECT_EQ(exo::alloc_guard::count(), 0u)
      << "first allocation size " << exo::alloc_guard::first_size();
  EXPECT_TRUE(std::isfinite(sink));
}

TEST(TdeCfontsmRt, StepIsNoexcept) {
  TdeCfontsm* c = nullptr;
  static_assert(noexcept(c->step(ControlInput{})));
  static_assert(noexcept(c->reset(0.0, 0.0)));
  (void)c;
}

TEST(TdeCfontsmRt, BumplessStartHoldingTorque) {
  // Start at rest at 40 deg while the exo already holds the gravity torque: the first command
  // must continue that torque (within the small reaching-law contribution), not jump to 0.
  KneeModel m;
  const double q0 = 40.0 / kRad2Deg, hold = m.mgl * std::sin(q0);
  auto ctl = std::make_unique<TdeCfontsm>(TdeCfontsmParams{});
  ctl->reset(q0, 0.0, hold);
  KneeState x{q0, 0.0};
  double max_jump = 0.0, prev = hold, max_err = 0.0;
  for (int k = 0; k < 2000; ++k) {
    const double tau = ctl->step({q0, 0.0, 0.0, x.q, x.qd});
    max_jump = std::max(max_jump, std::fabs(tau - prev));
    prev = tau;
    rk4_hold(m, x, tau, 1e-3, 10);
    max_err = std::max(max_err, std::fabs(x.q - q0) * kRad2Deg);
  }
  EXPECT_LT(max_jump, 0.05);  // N·m per tick
  EXPECT_LT(max_err, 0.05);   // deg
}

TEST(TdeCfontsmRt, NonFiniteInputGivesZeroTorqueAndKeepsState) {
  auto ctl = std::make_unique<TdeCfontsm>(TdeCfontsmParams{});
  ctl->reset(0.1, 0.0, 1.0);
  const double before = ctl->tde_estimate();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(ctl->step({0.1, 0.0, 0.0, nan, 0.0}), 0.0);
  EXPECT_TRUE(ctl->input_fault());
  EXPECT_EQ(ctl->tde_estimate(), before);
  const double tau = ctl->step({0.1, 0.0, 0.0, 0.1, 0.0});
  EXPECT_FALSE(ctl->input_fault());
  EXPECT_TRUE(std::isfinite(tau));
}

TEST(TdeCfontsmRt, SaturationFlagAndLimit) {
  TdeCfontsmParams p;
  p.torque_limit_nm = 2.0;
  auto ctl = std::make_unique<TdeCfontsm>(p);
  ctl->reset(0.0, 0.0);
  const double tau = ctl->step({0.5, 0.0, 50.0, 0.0, 0.0});  // demands ≈ 40 N·m
  EXPECT_DOUBLE_EQ(tau, 2.0);
  EXPECT_TRUE(ctl->saturated());
}
