// Plausibility checks added for the fault campaign: sample age (delayed frames) and the cuff
// model residual (silent stuck / spike / drift faults on θe, θh or F_int).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "safety_rig.hpp"

namespace exo::core::test {
namespace {

// A consistent frame for the cuff model F = k (θh − θe) + b (θ̇h − θ̇e) with a fresh IMU.
void consistent(Rig& r, double th_h, double th_e, double v_h, double v_e, double extra = 0.0) {
  r.f.joints[0].angle_rad = th_e;
  r.f.joints[0].velocity_rad_s = v_e;
  r.f.human[0].angle_rad = th_h;
  r.f.human[0].velocity_rad_s = v_h;
  r.f.human[0].status = status::kOk;
  r.f.cuffs[0].force_n =
      r.lim.cuff_stiffness_n_rad * (th_h - th_e) + r.lim.cuff_damping_n_s_rad * (v_h - v_e) + extra;
}

TEST(SafetyAge, SampleOlderThanTheStalenessBudgetTrips) {
  Rig r;
  r.to_zero_force();
  // stale_ticks_max = 3: with one period of nominal latency, an age of 4 periods is tolerated.
  r.advance_time = false;
  for (int i = 0; i < 50; ++i) {
    ++r.tick;
    const auto t = static_cast<std::int64_t>(r.tick + 1) * 1000000;
    r.f.t_ns = t;
    r.f.joints[0].t_ns = t - 4 * 1000000;
    r.f.cuffs[0].t_ns = t - 1000000;
    // Timestamps still advance each tick, so the repeated-sample counter stays at zero.
    r.in.sensors = &r.f;
    r.in.tick = r.tick;
    r.cmd = CommandFrame{};
    r.cmd.mode = CommandMode::kTorque;
    ASSERT_EQ(r.sup.process(r.in, r.cmd), SafetyState::kZeroForce) << i;
  }
  ++r.tick;
  const auto t = static_cast<std::int64_t>(r.tick + 1) * 1000000;
  r.f.t_ns = t;
  r.f.joints[0].t_ns = t - 4 * 1000000 - 1;  // 1 ns beyond the budget
  r.in.tick = r.tick;
  r.cmd = CommandFrame{};
  r.cmd.mode = CommandMode::kTorque;
  EXPECT_FALSE(
      torque_allowed(r.sup.process(r.in, r.cmd)));  // FAULT (zero torque: at once SAFE_STOP)
  EXPECT_EQ(r.sup.reason(), FaultReason::kStaleSensor);
  EXPECT_EQ(r.sup.fault_tick(), r.tick);  // detected on the first old sample
}

TEST(SafetyAge, CuffSampleAgeCountsToo) {
  Rig r;
  r.to_zero_force();
  r.advance_time = false;
  ++r.tick;
  const std::int64_t t = 1'000'000'000;
  r.f.t_ns = t;
  r.f.joints[0].t_ns = t;
  r.f.cuffs[0].t_ns = t - 9 * 1000000;  // a delay of 8 ticks plus the nominal one
  r.in.sensors = &r.f;
  r.in.tick = r.tick;
  r.cmd = CommandFrame{};
  r.cmd.mode = CommandMode::kTorque;
  EXPECT_FALSE(
      torque_allowed(r.sup.process(r.in, r.cmd)));  // FAULT (zero torque: at once SAFE_STOP)
  EXPECT_EQ(r.sup.reason(), FaultReason::kStaleSensor);
}

SafetyLimits cuff_only() {
  SafetyLimits l;
  l.joint_consistency_max_rad = 0.0;  // random frames are not consistent in time
  return l;
}

TEST(SafetyCuffModel, ConsistentNoisySamplesNeverTrip) {
  Rig r(cuff_only());
  r.to_zero_force();
  std::mt19937_64 g(7);
  std::uniform_real_distribution<double> ang(0.0, 1.2), vel(-4.0, 4.0), err(-0.3, 0.3);
  std::normal_distribution<double> noise(0.0, 0.2);  // 4x the sim's load-cell noise
  for (int i = 0; i < 5000; ++i) {
    const double th_e = ang(g), v_e = vel(g);
    consistent(r, th_e + err(g) * 0.1, th_e, v_e + err(g), v_e, noise(g));
    ASSERT_EQ(r.step(0.0), SafetyState::kZeroForce) << i;
  }
}

TEST(SafetyCuffModel, ResidualAtTheToleranceRespectedJustBeyondTrips) {
  const double tol = SafetyLimits{}.cuff_residual_max_n;
  for (double sign : {1.0, -1.0}) {
    Rig r(cuff_only());
    r.to_zero_force();
    consistent(r, 0.55, 0.5, 0.3, 0.1, sign * tol);  // exactly at the tolerance
    ASSERT_EQ(r.step(0.0), SafetyState::kZeroForce);
    consistent(r, 0.55, 0.5, 0.3, 0.1, sign * (tol + 1e-6));
    EXPECT_FALSE(torque_allowed(r.step(0.0)));
    EXPECT_EQ(r.sup.reason(), FaultReason::kImplausibleSensor);
  }
}

TEST(SafetyCuffModel, StuckJointAngleIsCaughtWhenTheErrorExceedsTheTolerance) {
  // The exo follows the wearer at 0.4 rad/s while its encoder is stuck: the residual grows as
  // k·(θe,true − θe,stuck) and trips on the first tick it exceeds the tolerance.
  Rig r(cuff_only());
  r.to_zero_force();
  const double k = r.lim.cuff_stiffness_n_rad, tol = r.lim.cuff_residual_max_n;
  const double stuck = 0.5, v = 0.4, dt = kDt;
  int tripped_at = -1;
  for (int i = 1; i < 2000 && tripped_at < 0; ++i) {
    const double th_true = stuck + v * dt * i;
    const double th_h = th_true + 0.01;  // small lag of the exo behind the wearer
    consistent(r, th_h, th_true, v, v);  // force from the true state ...
    r.f.joints[0].angle_rad = stuck;     // ... but the encoder says "stuck"
    if (!torque_allowed(r.step(0.0))) tripped_at = i;
  }
  ASSERT_GT(tripped_at, 0);
  EXPECT_EQ(r.sup.reason(), FaultReason::kImplausibleSensor);
  // Reference: first i with k·v·dt·i > tol.
  const int expected = static_cast<int>(std::floor(tol / (k * v * dt))) + 1;
  EXPECT_EQ(tripped_at, expected);
}

TEST(SafetyCuffModel, NotCheckedWithoutAFreshImuOrWhenDisabled) {
  {
    Rig r(cuff_only());
    r.to_zero_force();
    consistent(r, 0.9, 0.5, 0.0, 0.0, 10.0);
    r.f.human[0].status = status::kStale;  // no shank IMU (SPEX backend)
    EXPECT_EQ(r.step(0.0), SafetyState::kZeroForce);
  }
  {
    SafetyLimits l = cuff_only();
    l.cuff_residual_max_n = 0.0;
    Rig r(l);
    r.to_zero_force();
    consistent(r, 0.9, 0.5, 0.0, 0.0, 10.0);
    EXPECT_EQ(r.step(0.0), SafetyState::kZeroForce);
  }
}

// Encoder vs drive velocity: a moving joint whose samples agree never trips; a stuck angle
// while the velocity says "moving" trips when the leaky sum passes the tolerance.
TEST(SafetyEncoderConsistency, MovingConsistentJointNeverTripsStuckAngleTrips) {
  SafetyLimits l;
  l.joint_consistency_max_rad = 0.003;  // config/safety.toml's value
  Rig r(l);
  r.to_zero_force();
  const double dt = kDt;
  double th = 0.5;                  // the rig's angle
  for (int i = 0; i < 3000; ++i) {  // 3 s of a 1 Hz, 0.4 rad swing, quantized like a 17-bit encoder
    const double q = 6.283185307179586 / 131072.0;
    const double next = 0.5 + 0.4 * std::sin(6.283185307179586 * 1.0 * (i + 1) * dt);
    const double qn = std::floor(next / q) * q;
    r.f.joints[0].velocity_rad_s = (qn - th) / dt;  // backward difference, as the drive does
    r.f.joints[0].angle_rad = th = qn;
    ASSERT_EQ(r.step(0.0), SafetyState::kZeroForce) << i;
  }
  // Stuck at th while the drive keeps reporting v = 0.5 rad/s.
  const double v = 0.5, tol = r.lim.joint_consistency_max_rad;
  int tripped = -1;
  for (int i = 1; i < 200 && tripped < 0; ++i) {
    r.f.joints[0].velocity_rad_s = v;
    if (!torque_allowed(r.step(0.0))) tripped = i;
  }
  ASSERT_GT(tripped, 0);
  EXPECT_EQ(r.sup.reason(), FaultReason::kImplausibleSensor);
  // Reference: leaky sum S_n = v dt (1 − 0.98^n) / 0.02 first beyond tol.
  int expected = 0;
  for (double sum = 0.0; std::fabs(sum) <= tol; ++expected) sum = 0.98 * sum - v * dt;
  EXPECT_EQ(tripped, expected);
}

TEST(SafetyCuffModel, ValidateRejectsNegativeOrNonFiniteModel) {
  SafetyLimits l;
  l.cuff_residual_max_n = -1.0;
  EXPECT_THROW(l.validate(), std::invalid_argument);
  l = SafetyLimits{};
  l.cuff_stiffness_n_rad = std::nan("");
  EXPECT_THROW(l.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace exo::core::test
