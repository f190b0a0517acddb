// Plant model: integration accuracy against RK4, energy, equilibrium, cuff force, human intent.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "exo/sim/cvode_integrator.hpp"
#include "exo/sim/plant.hpp"
#include "rk4_reference.hpp"

namespace exo::sim {
namespace {

constexpr double kTick = 1e-3;

ShankDynamics shank_of(const PlantParams& p) {
  return {p.shank.inertia(), p.shank.viscous_nms_rad,
          p.shank.mass() * p.gravity_m_s2 * p.shank.com()};
}

KneePlant make_plant(const PlantParams& p, const HumanParams& h, std::uint64_t seed = 7) {
  return KneePlant(p, HumanModel(h, FourierShape::cosine(), shank_of(p), seed));
}

// Exo PD toward the human's angle: a trivial controller, enough to load the cuff.
double pd_torque(const PlantState& y) { return 30.0 * (y[2] - y[0]) + 1.5 * (y[3] - y[1]); }

struct RunResult {
  double max_err = 0.0;
  long steps = 0;
};

// Runs CVODE and RK4 side by side for `seconds`, each with its own closed-loop PD command and
// the same exact motor lag, and returns the max angle difference.
// `noise_nm` adds the same seeded uniform torque noise to both commands, as a PD on noisy,
// quantized measurements does (the command then changes at random every tick).
RunResult compare_to_rk4(const PlantParams& pp, const HumanParams& hp, const IntegratorParams& ip,
                         double seconds, bool reinit_each_tick, double noise_nm = 0.0) {
  const KneePlant plant = make_plant(pp, hp);
  PlantState y0{0.3, 0.0, 0.35, 0.0};
  CvodeIntegrator cv(plant, ip, y0, 0.0);
  test::Rk4Reference rk(plant, y0, 0.0);
  TickInput in_cv{0.0, 0.0, 0.0, pp.actuator.lag_s};
  TickInput in_rk = in_cv;
  RunResult r;
  const long n = std::lround(seconds / kTick);
  std::uint64_t rng = 0x9e3779b97f4a7c15ull;
  for (long k = 0; k < n; ++k) {
    rng ^= rng << 13;  // xorshift64: test-local, identical for both integrators
    rng ^= rng >> 7;
    rng ^= rng << 17;
    const double noise = noise_nm * (2.0 * static_cast<double>(rng >> 11) * 0x1.0p-53 - 1.0);
    const double t0 = static_cast<double>(k) * kTick;
    const double t1 = static_cast<double>(k + 1) * kTick;
    const double tau_cv = in_cv.motor_torque(t0);
    in_cv = TickInput{t0, tau_cv, std::clamp(pd_torque(cv.state()) + noise, -40.0, 40.0),
                      pp.actuator.lag_s};
    const double tau_rk = in_rk.motor_torque(t0);
    in_rk = TickInput{t0, tau_rk, std::clamp(pd_torque(rk.state()) + noise, -40.0, 40.0),
                      pp.actuator.lag_s};
    if (reinit_each_tick) cv.reinit(t0, cv.state());
    cv.set_input(in_cv);
    rk.set_input(in_rk);
    EXPECT_TRUE(cv.advance_to(t1));
    rk.advance_to(t1);
    r.max_err = std::max({r.max_err, std::abs(cv.state()[0] - rk.state()[0]),
                          std::abs(cv.state()[2] - rk.state()[2])});
  }
  r.steps = cv.stats().steps;
  return r;
}

IntegratorParams plain_coordinates(IntegratorParams ip) {
  ip.input_filter_rate_s = 0.0;  // CVODE integrates θe, θ̇e themselves
  return ip;
}

IntegratorParams tight(const char* method) {
  IntegratorParams ip;
  ip.method = method;
  ip.rtol = 1e-10;
  ip.atol = 1e-12;
  return ip;
}

TEST(PlantIntegration, CvodeAdamsMatchesRk4Within1e6RadOver10s) {
  const RunResult r = compare_to_rk4(PlantParams{}, HumanParams{}, tight("adams"), 10.0, false);
  std::printf("adams tstop: max |Δθ| = %.3g rad, %ld steps / 10000 ticks\n", r.max_err, r.steps);
  EXPECT_LT(r.max_err, 1e-6);
}

TEST(PlantIntegration, CvodeBdfMatchesRk4Within1e6RadOver10s) {
  const RunResult r = compare_to_rk4(PlantParams{}, HumanParams{}, tight("bdf"), 10.0, false);
  std::printf("bdf tstop: max |Δθ| = %.3g rad, %ld steps\n", r.max_err, r.steps);
  EXPECT_LT(r.max_err, 1e-6);
}

TEST(PlantIntegration, DefaultScenarioToleranceStaysWithin1e4RadOver10s) {
  // The scenarios' speed setting (rtol 1e-6, ~1 internal step per tick): docs/sim.md §3.
  const RunResult r = compare_to_rk4(PlantParams{}, HumanParams{}, IntegratorParams{}, 10.0, false);
  std::printf("default (rtol %g): max |Δθ| = %.3g rad, %ld steps / 10000 ticks\n",
              IntegratorParams{}.rtol, r.max_err, r.steps);
  EXPECT_LT(r.max_err, 1e-4);
}

TEST(PlantIntegration, KeepingHistoryAcrossTicksCostsFewerStepsThanReinitEveryTick) {
  // The ZOH torque changes every tick but enters through the exact lag (τm continuous, only its
  // slope jumps), so the solver may keep its history; a restart per tick is measured here for
  // the record (docs/sim.md §3) and must cost more steps.
  const RunResult keep = compare_to_rk4(PlantParams{}, HumanParams{}, tight("adams"), 2.0, false);
  const RunResult re = compare_to_rk4(PlantParams{}, HumanParams{}, tight("adams"), 2.0, true);
  std::printf("2 s: keep history %.3g rad (%ld steps), reinit each tick %.3g rad (%ld steps)\n",
              keep.max_err, keep.steps, re.max_err, re.steps);
  EXPECT_LT(keep.max_err, 1e-6);
  EXPECT_LT(re.max_err, 1e-6);
  EXPECT_LT(keep.steps, re.steps);
}

TEST(PlantIntegration, ZeroLagActuatorStillMatchesRk4) {
  PlantParams pp;
  pp.actuator.lag_s = 0.0;  // torque is a true step each tick: the RHS jumps at every boundary
  const RunResult r = compare_to_rk4(pp, HumanParams{}, tight("adams"), 10.0, false);
  std::printf("zero lag, tstop only: max |Δθ| = %.3g rad\n", r.max_err);
  EXPECT_LT(r.max_err, 1e-6);
}

TEST(PlantIntegration, PlainCoordinatesStillMatchRk4Within1e6RadOver10s) {
  // The input-deviation transform can be switched off; that path must stay exact too.
  const RunResult r =
      compare_to_rk4(PlantParams{}, HumanParams{}, plain_coordinates(tight("adams")), 10.0, false);
  std::printf("adams, plain coordinates: max |Δθ| = %.3g rad, %ld steps\n", r.max_err, r.steps);
  EXPECT_LT(r.max_err, 1e-6);
}

TEST(PlantIntegration, NoisyCommandDeviationCoordinatesKeepOneStepPerTickAndAccuracy) {
  // A command that jumps at random every tick (±0.1 N·m, like a PD on quantized, noisy
  // measurements) kinks τm's slope at every tick boundary. In plain coordinates the Adams
  // history straddles those kinks and CVODE rejects steps; with the filter response p(t)
  // subtracted the kink leaves the ODE (docs/sim.md §3). Both against RK4 at 10 µs.
  const IntegratorParams def{};
  const RunResult dev = compare_to_rk4(PlantParams{}, HumanParams{}, def, 10.0, false, 0.1);
  const RunResult plain =
      compare_to_rk4(PlantParams{}, HumanParams{}, plain_coordinates(def), 10.0, false, 0.1);
  IntegratorParams old = plain_coordinates(def);
  old.rtol = 1e-6;  // the previous default
  const RunResult prev = compare_to_rk4(PlantParams{}, HumanParams{}, old, 10.0, false, 0.1);
  std::printf(
      "noisy command, 10 s: deviation coords %.3g rad %ld steps; plain %.3g rad %ld steps; "
      "plain rtol 1e-6 %.3g rad %ld steps\n",
      dev.max_err, dev.steps, plain.max_err, plain.steps, prev.max_err, prev.steps);
  EXPECT_LT(dev.max_err, 1e-5);
  EXPECT_LE(dev.max_err, prev.max_err);  // at least as accurate as the old default
  EXPECT_LT(dev.steps, 12000);           // ≈ one internal step per 1 ms tick
  EXPECT_GT(plain.steps, 2 * dev.steps);
}

TEST(PlantIntegration, DeviationCoordinatesExactWithZeroLagAndAfterReinit) {
  // Zero lag: τm itself steps each tick (no exponential term in p); a restart every tick
  // re-anchors z = y − p(t) at a point where p is continuous.
  PlantParams pp;
  pp.actuator.lag_s = 0.0;
  const RunResult zl = compare_to_rk4(pp, HumanParams{}, tight("adams"), 5.0, false, 0.1);
  const RunResult re = compare_to_rk4(PlantParams{}, HumanParams{}, tight("adams"), 2.0, true, 0.1);
  std::printf("deviation coords: zero lag %.3g rad, reinit each tick %.3g rad\n", zl.max_err,
              re.max_err);
  EXPECT_LT(zl.max_err, 1e-6);
  EXPECT_LT(re.max_err, 1e-6);
}

TEST(PlantEnergy, UnforcedDampedSystemNeverGainsEnergy) {
  PlantParams pp;
  HumanParams hp;
  hp.muscle = false;
  const KneePlant plant = make_plant(pp, hp);
  PlantState y0{0.8, 1.0, -0.4, -2.0};
  CvodeIntegrator cv(plant, IntegratorParams{}, y0, 0.0);
  cv.set_input(TickInput{0.0, 0.0, 0.0, pp.actuator.lag_s});
  double e_prev = plant.energy(y0.data());
  const double e0 = e_prev;
  int increases = 0;
  for (long k = 1; k <= 20000; ++k) {
    ASSERT_TRUE(cv.advance_to(static_cast<double>(k) * kTick));
    const double e = plant.energy(cv.state().data());
    if (e > e_prev + 1e-9 * e0) ++increases;
    e_prev = e;
  }
  EXPECT_EQ(increases, 0);
  EXPECT_LT(e_prev, 0.05 * e0);  // and it really dissipates
}

TEST(PlantStatics, EquilibriumUnderGravityMatchesAnalyticAngles) {
  PlantParams pp;
  HumanParams hp;
  hp.muscle = false;
  const KneePlant plant = make_plant(pp, hp);
  const double tau0 = 3.0;
  // Analytic equilibrium: mgl_e sin θe = τ0 + K(θh − θe), mgl_h sin θh = −K(θh − θe).
  const double ge = pp.exo.mass_kg * pp.gravity_m_s2 * pp.exo.com_m;
  const double gh = pp.shank.mass() * pp.gravity_m_s2 * pp.shank.com();
  const double kk = pp.cuff.stiffness_n_m * pp.cuff.lever_m * pp.cuff.lever_m;
  double e = 0.1, h = 0.0;
  for (int it = 0; it < 50; ++it) {  // Newton on the 2x2 system
    const double f1 = ge * std::sin(e) - tau0 - kk * (h - e);
    const double f2 = gh * std::sin(h) + kk * (h - e);
    const double a = ge * std::cos(e) + kk, b = -kk, c = -kk, d = gh * std::cos(h) + kk;
    const double det = a * d - b * c;
    e -= (d * f1 - b * f2) / det;
    h -= (-c * f1 + a * f2) / det;
  }
  CvodeIntegrator cv(plant, IntegratorParams{}, PlantState{0.0, 0.0, 0.0, 0.0}, 0.0);
  cv.set_input(TickInput{0.0, 0.0, tau0, pp.actuator.lag_s});
  for (long k = 1; k <= 120000; ++k) ASSERT_TRUE(cv.advance_to(static_cast<double>(k) * kTick));
  EXPECT_NEAR(cv.state()[0], e, 1e-6);
  EXPECT_NEAR(cv.state()[2], h, 1e-6);
  EXPECT_GT(e, 0.0);  // torque flexes the exo, the cuff drags the shank along
  EXPECT_GT(h, 0.0);
}

TEST(PlantCuff, ForceSignAndUnits) {
  PlantParams pp;
  pp.gravity_m_s2 = 9.81;
  HumanParams hp;
  hp.muscle = false;
  const KneePlant plant = make_plant(pp, hp);
  // Human 0.1 rad more flexed than the exo, at rest: F = K_c r Δθ (N), pulling the exo toward
  // flexion (+) and the human back (−).
  const double y[4] = {0.0, 0.0, 0.1, 0.0};
  const double f = plant.interaction_force(y);
  EXPECT_NEAR(f, 212.5 * 0.2 * 0.1, 1e-12);  // 4.25 N
  double dy[4];
  plant.rhs(0.0, y, dy, TickInput{});
  EXPECT_NEAR(dy[1], 0.2 * f / plant.exo_inertia(), 1e-12);
  const double gh = plant.human_gravity_torque_max();
  EXPECT_NEAR(dy[3], (-gh * std::sin(0.1) - 0.2 * f) / plant.human_inertia(), 1e-12);
  // Relative velocity term: B_c r (θ̇h − θ̇e) in N.
  const double y2[4] = {0.0, -1.0, 0.0, 1.0};
  EXPECT_NEAR(plant.interaction_force(y2), 5.0 * 0.2 * 2.0, 1e-12);
}

}  // namespace
}  // namespace exo::sim
