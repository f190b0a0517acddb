// TDE-CFONTSM in closed loop on the 1-DOF knee (knee_plant.hpp), Table II gains throughout
// (TdeCfontsmParams defaults == config/control.toml, checked in tde_cfontsm_params_test.cpp).
// Measurement: encoder-quantized position (7.7 µrad), velocity from VelocityEstimator (60 Hz).
#include <gtest/gtest.h>

#include <cstdio>

#include "closed_loop.hpp"

namespace {
using namespace exo::control;
using namespace exo::control::test;

constexpr double kCycle = 5.0;  // 0.2 Hz
}  // namespace

TEST(TdeCfontsmClosedLoop, TracksKneeTrajectoryNominal) {
  const auto r = run_loop(TdeCfontsmParams{}, LoopOptions{});
  const double rms = r.rms_after(kCycle);
  std::printf("nominal: RMS after first cycle = %.4f deg, max = %.4f deg\n", rms,
              r.max_abs_between(kCycle, 20.0));
  EXPECT_LT(rms, 0.5);
  EXPECT_EQ(r.saturated_ticks, 0);
}

TEST(TdeCfontsmClosedLoop, RobustToInertiaAndFrictionChange) {
  // The point of TDE: same gains, plant inertia ±30 %, viscous and Coulomb friction doubled.
  for (double scale : {0.7, 1.3}) {
    LoopOptions o;
    o.plant.inertia *= scale;
    o.plant.viscous *= 2.0;
    o.plant.coulomb *= 2.0;
    const auto r = run_loop(TdeCfontsmParams{}, o);
    const double rms = r.rms_after(kCycle);
    std::printf("inertia x%.1f, friction x2: RMS = %.4f deg, TV = %.1f N·m/s\n", scale, rms,
                r.tv_per_s(kCycle, 20.0));
    EXPECT_LT(rms, 1.0) << "inertia scale " << scale;
  }
}

TEST(TdeCfontsmClosedLoop, RejectsStepDisturbance) {
  // 5 N·m step (43 % of the peak gravity torque) at t = 7.5 s, the fastest point of the swing.
  // d(t) = e_disturbed(t) − e_undisturbed(t) isolates the disturbance response.
  // Stated bounds: the TDE cancels the torque (Δτ within 10 % of −5 N·m) within 100 ms; peak
  // |d| < 0.5 deg; |d| < 0.1 deg for good within 1.0 s and < 0.05 deg within 1.5 s. The slow tail
  // is the Table II manifold itself (λ = k = 1: e decays on s = 0 with a ~1 s time scale).
  LoopOptions o;
  const auto base = run_loop(TdeCfontsmParams{}, o);
  o.dist_on_s = 7.5;
  o.dist_nm = 5.0;
  const auto r = run_loop(TdeCfontsmParams{}, o);
  double peak = 0.0, last_out = 7.5, last_out2 = 7.5, tde_settled = 7.5;
  for (std::size_t i = 0; i < r.t.size(); ++i) {
    if (r.t[i] < 7.5) continue;
    if (std::fabs(r.tau[i] - base.tau[i] + 5.0) >= 0.5) tde_settled = r.t[i];
    const double d = std::fabs(r.e_deg[i] - base.e_deg[i]);
    peak = std::max(peak, d);
    if (d >= 0.1) last_out = r.t[i];
    if (d >= 0.05) last_out2 = r.t[i];
  }
  std::printf(
      "disturbance 5 N·m: torque compensated after %.0f ms; peak deviation %.3f deg, "
      "< 0.1 deg after %.0f ms, < 0.05 deg after %.0f ms\n",
      (tde_settled - 7.5) * 1e3, peak, (last_out - 7.5) * 1e3, (last_out2 - 7.5) * 1e3);
  EXPECT_LT(tde_settled - 7.5, 0.1);
  EXPECT_LT(peak, 0.5);
  EXPECT_LT(last_out - 7.5, 1.0);
  EXPECT_LT(last_out2 - 7.5, 1.5);
  EXPECT_LT(r.rms_after(kCycle), 0.5);
}

TEST(TdeCfontsmClosedLoop, NoChattering) {
  // Total variation of τ per second (Σ|Δτ|/T over cycles 2–4) against TV(τ*) of the model-exact
  // inverse-dynamics torque along the reference, the least any perfect tracker must vary τ
  // (≈ 4.1 N·m/s here). A sign-function sliding mode switching ±1 N·m would add ~2000 N·m/s.
  // Stated bounds:
  //  - exact position measurement: TV(τ) <= 1.1·TV(τ*) + 0.5 N·m/s (the law itself is smooth);
  //  - 7.7 µrad encoder quantization: TV(τ) <= 4·TV(τ*) (residual sensor-noise ripple through
  //    the 20 Hz TDE filter; observed ≈ 3.1×, i.e. ≈ 0.009 N·m mean |Δτ| per tick).
  for (double scale : {0.7, 1.0, 1.3}) {
    for (bool quantized : {false, true}) {
      LoopOptions o;
      o.plant.inertia *= scale;
      o.quantize = quantized;
      const auto r = run_loop(TdeCfontsmParams{}, o);
      const double tv = r.tv_per_s(kCycle, 20.0);
      const double tv_ideal = ideal_tv_per_s(o.plant, o.traj, kCycle, 20.0, 1e-3);
      std::printf("inertia x%.1f, %s: TV(tau) = %.2f N·m/s, TV(tau*) = %.2f N·m/s\n", scale,
                  quantized ? "quantized" : "exact q", tv, tv_ideal);
      if (quantized) {
        EXPECT_LT(tv, 4.0 * tv_ideal) << scale;
      } else {
        EXPECT_LT(tv, 1.1 * tv_ideal + 0.5) << scale;
      }
    }
  }
}

TEST(TdeCfontsmClosedLoop, SaturationDoesNotWindUp) {
  // Limit 9 N·m < peak gravity demand 11.7·sin 60° = 10.1 N·m: the exo cannot follow around the
  // top of the swing. Applied |τ| never exceeds the limit, and once the demand is feasible again
  // the error returns below 0.5 deg within 0.5 s (the TDE subtracts the applied torque).
  TdeCfontsmParams p;
  p.torque_limit_nm = 9.0;
  const auto r = run_loop(p, LoopOptions{});
  EXPECT_GT(r.saturated_ticks, 100);
  for (double tau : r.tau) ASSERT_LE(std::fabs(tau), 9.0);
  // q_d = A(1 − cos ωt) is highest at t = 2.5 + 5n s; demand drops below the limit by t ≈ 3.3+5n.
  for (double top : {7.5, 12.5, 17.5}) {
    const double late = r.max_abs_between(top + 1.5, top + 2.5);
    std::printf("after saturation near t=%.1f s: max error %.3f deg\n", top, late);
    EXPECT_LT(late, 0.5) << top;
  }
}

TEST(TdeCfontsmClosedLoop, OptionalTermsKeepTrackingSmooth) {
  // ρ·sat(s/δ0) (ρ = 4, δ0 = 0.2) and adaptive K2 are off by default; turned on they must not
  // hurt: the same RMS bound, and K2 adapts only while |s| > δ0 and never above k2_max.
  TdeCfontsmParams p;
  p.boundary_layer_term = true;
  p.adaptive_k2 = true;
  const auto r = run_loop(p, LoopOptions{});
  EXPECT_LT(r.rms_after(kCycle), 0.5);
  LoopOptions o;
  o.quantize = false;
  const auto smooth = run_loop(p, o);
  EXPECT_LT(smooth.tv_per_s(kCycle, 20.0),
            1.1 * ideal_tv_per_s(o.plant, o.traj, kCycle, 20.0, 1e-3) + 0.5);

  // Start moving at 1 rad/s through the (resting) reference: s(0) = ė(0) = −1 rad/s, |s| > δ0,
  // so K2 grows, bounded by k2_max. (From rest, s(0) = 0: TDE keeps s near 0, no reaching phase.)
  p.k2_max = 0.6;
  auto ctl = std::make_unique<TdeCfontsm>(p);
  KneeModel m;
  KneeState x{0.0, 1.0};
  ctl->reset(x.q, x.qd);
  for (int k = 0; k < 3000; ++k) {
    const double tau = ctl->step({0.0, 0.0, 0.0, x.q, x.qd});
    rk4_hold(m, x, tau, 1e-3, 10);
  }
  EXPECT_GT(ctl->k2_current(), p.k2);
  EXPECT_LE(ctl->k2_current(), p.k2_max);
  EXPECT_LT(std::fabs(x.q) * kRad2Deg, 1.0);
}
