// Test rig: a supervisor fed with a nominal 1-DOF frame at 1 kHz; tests mutate the frame.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>

#include "exo/core/safety_supervisor.hpp"

namespace exo::core::test {

inline constexpr double kDt = 0.001;

struct Rig {
  SafetyLimits lim;
  SafetySupervisor sup;
  SensorFrame f{};
  CommandFrame cmd{};
  SafetyInputs in{};
  std::uint64_t tick = 0;
  std::uint64_t hb = 0;
  bool beating = true;       // learner heartbeat increments each tick
  bool advance_time = true;  // sample timestamps advance each tick

  explicit Rig(const SafetyLimits& l = SafetyLimits{}) : lim(l), sup(l, kDt) { nominal(); }

  // A frame well inside every limit.
  void nominal() {
    f = SensorFrame{};
    f.n_joints = 1;
    f.joints[0].angle_rad = 0.5;
    f.joints[0].velocity_rad_s = 0.2;
    f.joints[0].torque_nm = 1.0;
    f.cuffs[0].force_n = 0.5;
    in = SafetyInputs{};
  }

  // One tick with proposed torque `tau` on joint 0 (mode kTorque unless `mode` says otherwise).
  SafetyState step(double tau = 0.0, CommandMode mode = CommandMode::kTorque) {
    ++tick;
    f.tick = tick;
    if (advance_time) {
      const auto t = static_cast<std::int64_t>(tick) * 1000000;
      f.t_ns = t;
      for (auto& j : f.joints) j.t_ns = t;
      for (auto& c : f.cuffs) c.t_ns = t;
    }
    if (beating) ++hb;
    in.sensors = &f;
    in.tick = tick;
    in.learner_heartbeat = hb;
    cmd.torque_nm = {};
    cmd.torque_nm[0] = tau;
    cmd.mode = mode;
    cmd.tick = tick;
    return sup.process(in, cmd);
  }

  void to_idle() { ASSERT_EQ(step(), SafetyState::kIdle); }
  void to_zero_force() {
    to_idle();
    ASSERT_TRUE(sup.request(SafetyState::kZeroForce));
    ASSERT_EQ(step(), SafetyState::kZeroForce);
  }
  void to_assist() {
    to_zero_force();
    ASSERT_TRUE(sup.request(SafetyState::kAssist));
    ASSERT_EQ(step(), SafetyState::kAssist);
  }
  // Moves torque from 0 to `tau` (either sign) at 1 N·m per tick, inside the default rate limit.
  void ramp_up_to(double tau) {
    const double dir = tau < 0.0 ? -1.0 : 1.0;
    double t = 0.0;
    while (t * dir < tau * dir) {
      t = ((t + dir) * dir < tau * dir) ? t + dir : tau;
      ASSERT_TRUE(torque_allowed(step(t)));
    }
  }
};

}  // namespace exo::core::test
