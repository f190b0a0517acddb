// Each limit trips with the right reason on the tick it is first violated (latency 0 ticks),
// values exactly at a limit do not trip, NaN/Inf in every field trips.
#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "safety_rig.hpp"

namespace exo::core::test {
namespace {

struct Case {
  std::string name;
  std::function<void(Rig&)> at_limit;  // exactly at the limit: must not trip
  std::function<void(Rig&)> beyond;    // just beyond: must trip
  FaultReason reason;
  double tau = 2.0;  // proposed command while testing
};

std::vector<Case> cases() {
  const SafetyLimits L{};
  const double eps = 1e-6;
  return {
      {"joint_max", [=](Rig& r) { r.f.joints[0].angle_rad = L.joint_max_rad; },
       [=](Rig& r) { r.f.joints[0].angle_rad = L.joint_max_rad + eps; }, FaultReason::kJointRange},
      {"joint_min", [=](Rig& r) { r.f.joints[0].angle_rad = L.joint_min_rad; },
       [=](Rig& r) { r.f.joints[0].angle_rad = L.joint_min_rad - eps; }, FaultReason::kJointRange},
      {"velocity+", [=](Rig& r) { r.f.joints[0].velocity_rad_s = L.velocity_max_rad_s; },
       [=](Rig& r) { r.f.joints[0].velocity_rad_s = L.velocity_max_rad_s + eps; },
       FaultReason::kVelocity},
      {"velocity-", [=](Rig& r) { r.f.joints[0].velocity_rad_s = -L.velocity_max_rad_s; },
       [=](Rig& r) { r.f.joints[0].velocity_rad_s = -L.velocity_max_rad_s - eps; },
       FaultReason::kVelocity},
      {"measured_torque", [=](Rig& r) { r.f.joints[0].torque_nm = -L.measured_torque_max_nm; },
       [=](Rig& r) { r.f.joints[0].torque_nm = -L.measured_torque_max_nm - eps; },
       FaultReason::kTorque},
      {"force+", [=](Rig& r) { r.f.cuffs[0].force_n = L.interaction_force_max_n; },
       [=](Rig& r) { r.f.cuffs[0].force_n = L.interaction_force_max_n + eps; },
       FaultReason::kInteractionForce},
      {"force-", [=](Rig& r) { r.f.cuffs[0].force_n = -L.interaction_force_max_n; },
       [=](Rig& r) { r.f.cuffs[0].force_n = -L.interaction_force_max_n - eps; },
       FaultReason::kInteractionForce},
      {"second_joint_range",
       [=](Rig& r) {
         r.f.n_joints = 2;
         r.f.joints[1].angle_rad = L.joint_max_rad;
       },
       [=](Rig& r) {
         r.f.n_joints = 2;
         r.f.joints[1].angle_rad = L.joint_max_rad + eps;
       },
       FaultReason::kJointRange},
      {"watchdog", [](Rig&) {}, [](Rig& r) { r.in.watchdog_ok = false; }, FaultReason::kWatchdog},
      {"overrun_flag", [](Rig&) {}, [](Rig& r) { r.in.overrun_limit_tripped = true; },
       FaultReason::kOverruns},
      {"drive_fault_channel", [](Rig&) {},
       [](Rig& r) { r.f.joints[0].status |= status::kDriveFault; }, FaultReason::kDriveFault},
      {"drive_fault_hal", [](Rig&) {}, [](Rig& r) { r.in.hal_status |= status::kDriveFault; },
       FaultReason::kDriveFault},
      {"bus_off", [](Rig&) {}, [](Rig& r) { r.in.hal_status |= status::kBusOff; },
       FaultReason::kHalFault},
      {"comm_timeout", [](Rig&) {}, [](Rig& r) { r.f.status |= status::kCommTimeout; },
       FaultReason::kHalFault},
      {"invalid_cuff", [](Rig&) {}, [](Rig& r) { r.f.cuffs[0].status |= status::kInvalid; },
       FaultReason::kHalFault},
      {"n_joints_0", [](Rig&) {}, [](Rig& r) { r.f.n_joints = 0; }, FaultReason::kHalFault},
      {"n_joints_5", [](Rig&) {}, [](Rig& r) { r.f.n_joints = kMaxJoints + 1; },
       FaultReason::kHalFault},
      {"estop_frame", [](Rig&) {}, [](Rig& r) { r.f.status |= status::kEstop; },
       FaultReason::kEstop},
      {"estop_hal", [](Rig&) {}, [](Rig& r) { r.in.hal_status |= status::kEstop; },
       FaultReason::kEstop},
  };
}

// Brings the rig to ASSIST with 2 N·m flowing, applies `mutate`, steps once.
SafetyState assist_then(Rig& r, const std::function<void(Rig&)>& mutate, double tau) {
  r.to_assist();
  r.ramp_up_to(2.0);
  mutate(r);
  return r.step(tau);
}

TEST(SafetyLimits, AtLimitPassesBeyondTripsOnThatTickWithReason) {
  for (const auto& c : cases()) {
    {
      Rig r;
      const auto s = assist_then(r, c.at_limit, c.tau);
      EXPECT_EQ(s, SafetyState::kAssist) << c.name << " at limit tripped: " << r.sup.reason_name();
    }
    Rig r;
    const auto s = assist_then(r, c.beyond, c.tau);
    EXPECT_TRUE(s == SafetyState::kFault || s == SafetyState::kSafeStop) << c.name;
    EXPECT_EQ(r.sup.reason(), c.reason) << c.name << " got " << r.sup.reason_name();
    EXPECT_EQ(r.sup.fault_tick(), r.tick) << c.name;          // detected on the violating tick
    EXPECT_LE(std::fabs(r.cmd.torque_nm[0]), 2.0) << c.name;  // never above the last output
  }
}

TEST(SafetyLimits, CommandTorqueLimitTrips) {
  const SafetyLimits L{};
  Rig ok;
  ok.to_assist();
  ok.ramp_up_to(L.torque_max_nm);  // 1 N·m per tick up to the limit exactly
  EXPECT_EQ(ok.sup.state(), SafetyState::kAssist);
  Rig r;
  r.to_assist();
  r.ramp_up_to(L.torque_max_nm);
  EXPECT_EQ(r.step(L.torque_max_nm + 1e-6), SafetyState::kFault);
  EXPECT_EQ(r.sup.reason(), FaultReason::kTorque);
  EXPECT_EQ(r.sup.fault_tick(), r.tick);
  EXPECT_LE(r.cmd.torque_nm[0], L.torque_max_nm);
}

TEST(SafetyLimits, TorqueRateLimitTripsOnTheJump) {
  const SafetyLimits L{};
  const double step_max = L.torque_rate_max_nm_s * kDt;  // 2 N·m per tick
  Rig ok;
  ok.to_assist();
  EXPECT_EQ(ok.step(step_max * 0.999), SafetyState::kAssist);
  EXPECT_EQ(ok.step(0.0), SafetyState::kAssist);  // falling at the same rate is fine too
  Rig r;
  r.to_assist();
  r.ramp_up_to(4.0);
  EXPECT_EQ(r.step(4.0 - step_max * 1.01), SafetyState::kFault);
  EXPECT_EQ(r.sup.reason(), FaultReason::kTorqueRate);
  EXPECT_EQ(r.sup.fault_tick(), r.tick);
}

TEST(SafetyLimits, CommandLimitsApplyToUnusedSlotsToo) {
  Rig r;
  r.to_assist();
  r.cmd = CommandFrame{};
  ++r.tick;
  r.f.tick = r.tick;
  for (auto& j : r.f.joints) j.t_ns = static_cast<std::int64_t>(r.tick) * 1000000;
  for (auto& c : r.f.cuffs) c.t_ns = static_cast<std::int64_t>(r.tick) * 1000000;
  r.in.tick = r.tick;
  r.cmd.mode = CommandMode::kTorque;
  r.cmd.torque_nm[3] = 1000.0;  // joint 3 is not active, a bug upstream all the same
  EXPECT_EQ(r.sup.process(r.in, r.cmd), SafetyState::kSafeStop);
  EXPECT_EQ(r.sup.reason(), FaultReason::kTorque);
  EXPECT_EQ(r.cmd.torque_nm[3], 0.0);
}

TEST(SafetyLimits, CorruptedCommandModeTrips) {
  Rig r;
  r.to_assist();
  EXPECT_EQ(r.step(0.0, static_cast<CommandMode>(7)), SafetyState::kSafeStop);
  EXPECT_EQ(r.sup.reason(), FaultReason::kBadCommand);
  EXPECT_EQ(r.cmd.mode, CommandMode::kDisabled);
}

TEST(SafetyLimits, NullFrameTripsAsHalFault) {
  Rig r;
  r.to_assist();
  SafetyInputs in{};
  in.tick = ++r.tick;
  CommandFrame cmd{};
  cmd.mode = CommandMode::kTorque;
  EXPECT_EQ(r.sup.process(in, cmd), SafetyState::kSafeStop);
  EXPECT_EQ(r.sup.reason(), FaultReason::kHalFault);
}

// NaN, +Inf, -Inf in every double field of the inputs and the command, in ASSIST and IDLE.
TEST(SafetyLimits, NonFiniteInEveryFieldTrips) {
  const double bad[] = {std::numeric_limits<double>::quiet_NaN(),
                        std::numeric_limits<double>::infinity(),
                        -std::numeric_limits<double>::infinity()};
  using Setter = std::function<void(Rig&, double)>;
  std::vector<std::pair<std::string, Setter>> fields;
  for (std::size_t j = 0; j < 2; ++j) {  // two active joints
    const auto js = std::to_string(j);
    fields.push_back({"angle" + js, [j](Rig& r, double v) { r.f.joints[j].angle_rad = v; }});
    fields.push_back({"vel" + js, [j](Rig& r, double v) { r.f.joints[j].velocity_rad_s = v; }});
    fields.push_back({"torque" + js, [j](Rig& r, double v) { r.f.joints[j].torque_nm = v; }});
    fields.push_back({"force" + js, [j](Rig& r, double v) { r.f.cuffs[j].force_n = v; }});
    fields.push_back({"h_angle" + js, [j](Rig& r, double v) { r.f.human[j].angle_rad = v; }});
    fields.push_back({"h_vel" + js, [j](Rig& r, double v) { r.f.human[j].velocity_rad_s = v; }});
  }
  for (std::size_t j = 0; j < kMaxJoints; ++j) {
    fields.push_back({"cmd" + std::to_string(j), [](Rig&, double) {}});
  }
  for (std::size_t fi = 0; fi < fields.size(); ++fi) {
    const bool is_cmd = fields[fi].first.rfind("cmd", 0) == 0;
    for (double v : bad) {
      Rig r;
      r.f.n_joints = 2;
      r.to_assist();
      r.ramp_up_to(2.0);
      fields[fi].second(r, v);
      SafetyState s{};
      if (is_cmd) {
        const std::size_t j = fi - 12;
        ++r.tick;
        r.f.tick = r.tick;
        for (auto& jj : r.f.joints) jj.t_ns = static_cast<std::int64_t>(r.tick) * 1000000;
        for (auto& c : r.f.cuffs) c.t_ns = static_cast<std::int64_t>(r.tick) * 1000000;
        r.in.tick = r.tick;
        r.in.learner_heartbeat = ++r.hb;
        r.cmd.torque_nm = {2.0, 0.0, 0.0, 0.0};
        r.cmd.torque_nm[j] = v;
        r.cmd.mode = CommandMode::kTorque;
        s = r.sup.process(r.in, r.cmd);
      } else {
        s = r.step(2.0);
      }
      EXPECT_EQ(s, SafetyState::kFault) << fields[fi].first << "=" << v;
      EXPECT_EQ(r.sup.reason(), FaultReason::kNonFinite) << fields[fi].first << "=" << v;
      EXPECT_EQ(r.sup.fault_tick(), r.tick);
      for (double t : r.cmd.torque_nm) EXPECT_TRUE(std::isfinite(t)) << fields[fi].first;
      // The ramp goes on from the last good output; no NaN ever reaches the drive.
      while (r.sup.state() == SafetyState::kFault) {
        r.step(v);
        for (double t : r.cmd.torque_nm) EXPECT_TRUE(std::isfinite(t)) << fields[fi].first;
      }
      EXPECT_EQ(r.cmd.mode, CommandMode::kDisabled);
    }
  }
}

TEST(SafetyLimits, NonFiniteSensorInIdleLatches) {
  Rig r;
  r.to_idle();
  r.f.cuffs[0].force_n = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(r.step(), SafetyState::kSafeStop);
  EXPECT_EQ(r.sup.reason(), FaultReason::kNonFinite);
}

TEST(SafetyLimits, StaleBitTripsOnTheTickAfterTheToleratedCount) {
  for (const bool cuff : {false, true}) {
    Rig r;
    r.to_assist();
    const std::uint32_t n = r.lim.stale_ticks_max;
    for (std::uint32_t i = 1; i <= n; ++i) {
      (cuff ? r.f.cuffs[0].status : r.f.joints[0].status) = status::kStale;
      EXPECT_EQ(r.step(), SafetyState::kAssist) << "stale tick " << i;
    }
    (cuff ? r.f.cuffs[0].status : r.f.joints[0].status) = status::kStale;
    EXPECT_NE(r.step(), SafetyState::kAssist);
    EXPECT_EQ(r.sup.reason(), FaultReason::kStaleSensor);
  }
}

TEST(SafetyLimits, IntermittentStalenessResetsTheCount) {
  Rig r;
  r.to_assist();
  for (int rep = 0; rep < 50; ++rep) {
    for (std::uint32_t i = 0; i < r.lim.stale_ticks_max; ++i) {
      r.f.joints[0].status = status::kStale;
      ASSERT_EQ(r.step(), SafetyState::kAssist);
    }
    r.f.joints[0].status = status::kOk;
    ASSERT_EQ(r.step(), SafetyState::kAssist);
  }
}

TEST(SafetyLimits, RepeatedTimestampCountsAsStale) {
  Rig r;
  r.to_assist();
  r.advance_time = false;  // the HAL keeps delivering the same sample
  for (std::uint32_t i = 1; i <= r.lim.stale_ticks_max; ++i)
    EXPECT_EQ(r.step(), SafetyState::kAssist);
  EXPECT_NE(r.step(), SafetyState::kAssist);
  EXPECT_EQ(r.sup.reason(), FaultReason::kStaleSensor);
}

TEST(SafetyLimits, HumanChannelStalenessIsNotAFault) {
  Rig r;
  r.to_assist();
  for (int i = 0; i < 100; ++i) {
    r.f.human[0].status = status::kStale;  // optional IMU absent
    ASSERT_EQ(r.step(), SafetyState::kAssist);
  }
}

// Independent reference: brute-force count of overrun ticks in the trailing window.
TEST(SafetyLimits, OverrunWindowMatchesBruteForceSlidingCount) {
  std::mt19937_64 rng(42);
  for (const std::uint32_t W : {1u, 10u, 100u, 1000u}) {
    for (const std::uint32_t M : {0u, 1u, 5u, 63u}) {
      for (const double p : {0.01, 0.05, 0.3}) {
        OverrunWindow ow(W, M);
        std::vector<std::uint64_t> hits;
        std::bernoulli_distribution d(p);
        for (std::uint64_t t = 1; t < 5000; ++t) {
          if (!d(rng)) continue;
          hits.push_back(t);
          std::size_t in_window = 0;
          for (auto h : hits) in_window += (t - h < W) ? 1 : 0;
          const bool want = in_window > M;
          ASSERT_EQ(ow.record(t), want) << "W=" << W << " M=" << M << " t=" << t;
          if (want) {
            ow.clear();
            hits.clear();
          }
        }
      }
    }
  }
}

TEST(SafetyLimits, OverrunBitsTripOnTheFirstOverBudgetTick) {
  Rig r;
  r.to_assist();
  const std::uint32_t M = r.lim.overruns_max_per_window;
  for (std::uint32_t i = 0; i < M; ++i) {
    r.in.hal_status = status::kOverrun;
    ASSERT_EQ(r.step(), SafetyState::kAssist);
    r.in.hal_status = 0;
    ASSERT_EQ(r.step(), SafetyState::kAssist);
  }
  r.f.status = status::kOverrun;  // frame-level bit counts as well
  EXPECT_NE(r.step(), SafetyState::kAssist);
  EXPECT_EQ(r.sup.reason(), FaultReason::kOverruns);
  EXPECT_EQ(r.sup.fault_tick(), r.tick);
}

TEST(SafetyLimits, SpreadOutOverrunsNeverTrip) {
  Rig r;
  r.to_assist();
  const std::uint32_t gap = r.lim.overrun_window_ticks / r.lim.overruns_max_per_window;
  for (std::uint32_t t = 0; t < 10 * r.lim.overrun_window_ticks; ++t) {
    r.in.hal_status = (t % gap == 0) ? status::kOverrun : 0;
    ASSERT_EQ(r.step(), SafetyState::kAssist) << t;
  }
}

TEST(SafetyLimits, EstopSourceSelectsTheBitRead) {
  SafetyLimits l;
  l.estop_source = EstopSource::kFrame;
  {
    Rig r(l);
    r.to_assist();
    r.in.hal_status = status::kEstop;  // not the configured source
    EXPECT_EQ(r.step(), SafetyState::kAssist);
    r.f.status = status::kEstop;
    EXPECT_EQ(r.step(), SafetyState::kSafeStop);
    EXPECT_EQ(r.sup.reason(), FaultReason::kEstop);
  }
  l.estop_source = EstopSource::kHal;
  {
    Rig r(l);
    r.to_assist();
    r.f.status = status::kEstop;
    EXPECT_EQ(r.step(), SafetyState::kAssist);
    r.in.hal_status = status::kEstop;
    EXPECT_EQ(r.step(), SafetyState::kSafeStop);
  }
}

TEST(SafetyLimits, EstopCutsTorqueOnTheSameTick) {
  Rig r;
  r.to_assist();
  r.ramp_up_to(10.0);
  r.f.status = status::kEstop;
  EXPECT_EQ(r.step(10.0), SafetyState::kSafeStop);
  EXPECT_EQ(r.cmd.mode, CommandMode::kDisabled);
  for (double t : r.cmd.torque_nm) EXPECT_EQ(t, 0.0);
}

TEST(SafetyLimits, EstopDuringARampCutsItShort) {
  Rig r;
  r.to_assist();
  r.ramp_up_to(10.0);
  ASSERT_TRUE(r.sup.trip(FaultReason::kExternal));
  ASSERT_EQ(r.step(10.0), SafetyState::kFault);
  r.f.status = status::kEstop;
  EXPECT_EQ(r.step(10.0), SafetyState::kSafeStop);
  EXPECT_EQ(r.cmd.torque_nm[0], 0.0);
  EXPECT_EQ(r.sup.reason(), FaultReason::kExternal);  // the first reason stays latched
}

TEST(SafetyLimits, FirstReasonByPriorityWhenSeveralAtOnce) {
  Rig r;
  r.to_assist();
  r.f.joints[0].velocity_rad_s = 100.0;
  r.f.cuffs[0].force_n = 1000.0;
  r.f.status = status::kEstop;
  r.step();
  EXPECT_EQ(r.sup.reason(), FaultReason::kEstop);
}

TEST(SafetyLimits, TripFromStrategyAppliesOnTheNextTick) {
  Rig r;
  r.to_assist();
  ASSERT_TRUE(r.sup.trip(FaultReason::kPolicyRejected));
  EXPECT_EQ(r.sup.state(), SafetyState::kAssist);
  r.step();
  EXPECT_EQ(r.sup.reason(), FaultReason::kPolicyRejected);
  EXPECT_EQ(r.sup.fault_tick(), r.tick);
}

// ---- pure envelope helpers used by rollout screening --------------------------------------
TEST(SafetyEnvelope, HelpersAgreeWithTheSupervisor) {
  const SafetyLimits L{};
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> ang(-0.5, 2.5), vel(-8, 8), frc(-60, 60);
  for (int i = 0; i < 2000; ++i) {
    const double a = ang(rng), v = vel(rng), fo = frc(rng);
    Rig r;
    r.to_assist();
    r.f.joints[0].angle_rad = a;
    r.f.joints[0].velocity_rad_s = v;
    r.f.cuffs[0].force_n = fo;
    r.step();
    const FaultReason want = envelope_violation(L, a, v, fo);
    EXPECT_EQ(r.sup.reason(), want) << a << " " << v << " " << fo;
    EXPECT_EQ(within_envelope(L, a, v, fo), want == FaultReason::kNone);
  }
}

TEST(SafetyEnvelope, MarginShrinksAboutTheCentre) {
  SafetyLimits L{};
  L.joint_min_rad = 0.0;
  L.joint_max_rad = 2.0;
  EXPECT_TRUE(within_joint_range(L, 1.9));
  EXPECT_FALSE(within_joint_range(L, 1.9, 0.8));  // [0.2, 1.8]
  EXPECT_TRUE(within_joint_range(L, 0.2, 0.8));
  EXPECT_FALSE(within_joint_range(L, 0.19, 0.8));
  EXPECT_TRUE(within_velocity(L, 0.9 * L.velocity_max_rad_s, 0.9));
  EXPECT_FALSE(within_velocity(L, 0.91 * L.velocity_max_rad_s, 0.9));
  EXPECT_FALSE(within_force(L, std::numeric_limits<double>::quiet_NaN()));
  EXPECT_FALSE(within_torque(L, std::numeric_limits<double>::infinity()));
  EXPECT_TRUE(within_torque_rate(L, L.torque_rate_max_nm_s * kDt, kDt));
  EXPECT_FALSE(within_torque_rate(L, L.torque_rate_max_nm_s * kDt * 1.01, kDt));
  EXPECT_EQ(envelope_violation(L, 1.0, std::nan(""), 0.0), FaultReason::kNonFinite);
}

}  // namespace
}  // namespace exo::core::test
