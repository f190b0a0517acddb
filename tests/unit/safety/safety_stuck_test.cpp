// Stuck-at detector on the cuff force and the shank-IMU angle (docs/safety.md "Plausibility
// checks"): a bitwise-identical fresh value on stuck_samples_max consecutive samples while the
// joint moves trips kImplausibleSensor. Noisy or quantized-noisy channels never trip, a still
// joint holds the count, and the encoder is not subject to it.
#include <cmath>
#include <random>

#include "safety_rig.hpp"

namespace exo::core::test {
namespace {
using S = SafetyState;

SafetyLimits stuck_limits(std::uint32_t n = 50) {
  SafetyLimits l;
  l.stuck_samples_max = n;
  l.stuck_motion_min_rad_s = 0.1;
  return l;
}

// Nominal frame with a noisy load cell (what a real one delivers).
struct NoisyRig : Rig {
  std::mt19937_64 rng{7};
  std::normal_distribution<double> noise{0.0, 0.05};
  explicit NoisyRig(const SafetyLimits& l) : Rig(l) {}
  S noisy_step() {
    f.cuffs[0].force_n = 0.5 + noise(rng);
    return step();
  }
};

TEST(SafetyStuck, FrozenForceWhileMovingTripsOnTheNthRepeat) {
  const SafetyLimits l = stuck_limits(50);
  NoisyRig r(l);
  r.to_zero_force();
  for (int i = 0; i < 100; ++i) ASSERT_EQ(r.noisy_step(), S::kZeroForce);
  const double held = r.f.cuffs[0].force_n;  // the load cell freezes at its last value
  ASSERT_GE(std::fabs(r.f.joints[0].velocity_rad_s), l.stuck_motion_min_rad_s);
  for (std::uint32_t k = 1; k < l.stuck_samples_max; ++k) {
    r.f.cuffs[0].force_n = held;
    ASSERT_EQ(r.step(), S::kZeroForce) << "repeat " << k;
  }
  r.f.cuffs[0].force_n = held;
  const S s = r.step();  // the N-th repeat
  EXPECT_TRUE(s == S::kFault || s == S::kSafeStop);
  EXPECT_EQ(r.sup.reason(), FaultReason::kImplausibleSensor);
  EXPECT_EQ(r.sup.fault_tick(), r.tick);
}

TEST(SafetyStuck, NoisyAndQuantizedNoisyForceNeverTrips) {
  for (const double lsb : {0.0, 0.05}) {  // raw, and quantized at one noise sigma
    NoisyRig r(stuck_limits(50));
    r.to_zero_force();
    for (int i = 0; i < 100000; ++i) {
      double v = 0.5 + r.noise(r.rng);
      if (lsb > 0.0) v = std::round(v / lsb) * lsb;
      r.f.cuffs[0].force_n = v;
      ASSERT_EQ(r.step(), S::kZeroForce) << "lsb " << lsb << " tick " << i;
    }
  }
}

TEST(SafetyStuck, StillJointHoldsTheCountAndTheEncoderIsNotChecked) {
  const SafetyLimits l = stuck_limits(50);
  NoisyRig r(l);
  r.to_zero_force();
  r.noisy_step();
  // At rest a channel may repeat (quantized): no count, however long.
  r.f.joints[0].velocity_rad_s = 0.0;
  for (int i = 0; i < 5000; ++i) ASSERT_EQ(r.step(), S::kZeroForce) << i;
  // An encoder that repeats while the force is alive is not "stuck" to this check (a still,
  // quantized encoder repeats legitimately; the encoder/velocity check is separate and off here).
  r.f.joints[0].velocity_rad_s = 0.2;
  for (int i = 0; i < 5000; ++i) ASSERT_EQ(r.noisy_step(), S::kZeroForce) << i;
  EXPECT_EQ(r.f.joints[0].angle_rad, 0.5);
}

TEST(SafetyStuck, FrozenImuAngleTripsOnlyWhileTheImuIsFresh) {
  for (const bool fresh : {true, false}) {
    SafetyLimits l = stuck_limits(50);
    l.cuff_residual_max_n = 0.0;  // the cuff model would see it too; test the stuck check alone
    NoisyRig r(l);
    r.f.human[0].status = fresh ? status::kOk : status::kStale;
    r.to_zero_force();
    std::normal_distribution<double> imu{0.0, 0.001};
    for (int i = 0; i < 100; ++i) {
      r.f.human[0].angle_rad = 0.5 + imu(r.rng);
      ASSERT_EQ(r.noisy_step(), S::kZeroForce);
    }
    S s = S::kZeroForce;
    for (std::uint32_t k = 1; k <= l.stuck_samples_max && torque_allowed(s); ++k)
      s = r.noisy_step();
    if (fresh) {
      EXPECT_FALSE(torque_allowed(s));
      EXPECT_EQ(r.sup.reason(), FaultReason::kImplausibleSensor);
    } else {
      EXPECT_EQ(s, S::kZeroForce) << "no shank IMU (stale): not checked";
    }
  }
}

TEST(SafetyStuck, ZeroDisablesTheCheck) {
  Rig r(stuck_limits(0));
  r.to_zero_force();
  for (int i = 0; i < 10000; ++i) ASSERT_EQ(r.step(), S::kZeroForce);  // force held at 0.5
}

}  // namespace
}  // namespace exo::core::test
