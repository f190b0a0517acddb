// Safe state: the torque ramps to zero within the stated time and never grows, then the drive is
// disabled; the fault stays latched until reset() under sane inputs. Learner heartbeat advisory.
#include <cmath>

#include "safety_rig.hpp"

namespace exo::core::test {
namespace {

// Reference: the number of whole ticks that fit into the ramp time (computed independently).
std::uint32_t expected_ramp_ticks(double ramp_s, double dt) {
  std::uint32_t n = 0;
  while ((n + 1) * dt <= ramp_s + 1e-12) ++n;
  return n;
}

struct RampRun {
  std::vector<double> tau;  // output torque on joint 0 from the detection tick on
  std::vector<CommandMode> mode;
  std::vector<SafetyState> state;
};

RampRun run_fault(const SafetyLimits& l, double tau0, double proposed_after) {
  Rig r(l);
  r.to_assist();
  r.ramp_up_to(tau0);
  EXPECT_TRUE(r.sup.trip(FaultReason::kExternal));
  RampRun out;
  for (int i = 0; i < 30; ++i) {
    out.state.push_back(r.step(proposed_after));
    out.tau.push_back(r.cmd.torque_nm[0]);
    out.mode.push_back(r.cmd.mode);
  }
  return out;
}

TEST(SafetyRamp, ReachesZeroWithinStatedTimeMonotonicallyThenDisabled) {
  for (const double ramp_s : {0.0, 0.001, 0.002, 0.005, 0.0075, 0.010}) {
    for (const double tau0 : {10.0, -10.0, 30.0}) {
      SafetyLimits l;
      l.ramp_time_s = ramp_s;
      const std::uint32_t n = expected_ramp_ticks(ramp_s, kDt);
      Rig probe(l);
      EXPECT_EQ(probe.sup.ramp_ticks(), n);
      EXPECT_LE(probe.sup.stated_ramp_time_s(), ramp_s + 1e-12);
      EXPECT_LE(probe.sup.stated_ramp_time_s(), 0.010 + 1e-12);
      // The strategy keeps proposing a larger torque: it must be ignored.
      const RampRun run = run_fault(l, tau0, 2.0 * tau0);
      double prev = std::fabs(tau0);
      // Zero (and disabled) is reached on the n-th tick counted from detection (index n-1), i.e.
      // after n*dt <= ramp_time_s; with n = 0 on the detection tick itself.
      const std::size_t zero_at = n == 0 ? 0 : n - 1;
      for (std::size_t i = 0; i < run.tau.size(); ++i) {
        const double a = std::fabs(run.tau[i]);
        EXPECT_LE(a, prev + 1e-12) << "ramp_s=" << ramp_s << " i=" << i;  // never grows
        prev = a;
        EXPECT_EQ(std::signbit(run.tau[i]) && a > 0, std::signbit(tau0) && a > 0);  // no reversal
        if (i >= zero_at) {
          EXPECT_EQ(run.tau[i], 0.0) << "ramp_s=" << ramp_s << " i=" << i;
          EXPECT_EQ(run.mode[i], CommandMode::kDisabled) << "ramp_s=" << ramp_s << " i=" << i;
          EXPECT_EQ(run.state[i], SafetyState::kSafeStop);
        } else {
          EXPECT_GT(a, 0.0);
          EXPECT_EQ(run.mode[i], CommandMode::kTorque);
          EXPECT_EQ(run.state[i], SafetyState::kFault);
          // Linear: |τ_i| = |τ0| (n - 1 - i) / n.
          EXPECT_NEAR(a, std::fabs(tau0) * static_cast<double>(n - 1 - i) / n, 1e-9);
        }
      }
    }
  }
}

TEST(SafetyRamp, AllJointsRampTogether) {
  Rig r;
  r.f.n_joints = 2;
  r.to_assist();
  for (int i = 1; i <= 4; ++i) {
    ++r.tick;
    r.f.tick = r.tick;
    for (auto& j : r.f.joints) j.t_ns = static_cast<std::int64_t>(r.tick) * 1000000;
    for (auto& c : r.f.cuffs) c.t_ns = static_cast<std::int64_t>(r.tick) * 1000000;
    r.in.tick = r.tick;
    r.cmd.torque_nm = {1.0 * i, -1.0 * i, 0.0, 0.0};
    r.cmd.mode = CommandMode::kTorque;
    ASSERT_EQ(r.sup.process(r.in, r.cmd), SafetyState::kAssist);
  }
  r.f.joints[1].velocity_rad_s = 50.0;
  r.step(4.0);
  EXPECT_EQ(r.sup.reason(), FaultReason::kVelocity);
  const std::uint32_t n = r.sup.ramp_ticks();
  EXPECT_NEAR(r.cmd.torque_nm[0], 4.0 * (n - 1) / n, 1e-12);
  EXPECT_NEAR(r.cmd.torque_nm[1], -4.0 * (n - 1) / n, 1e-12);
}

TEST(SafetyRamp, RequestIdleRampsDownGracefully) {
  Rig r;
  r.to_assist();
  r.ramp_up_to(8.0);
  ASSERT_TRUE(r.sup.request(SafetyState::kIdle));
  const std::uint32_t n = r.sup.ramp_ticks();
  double prev = 8.0;
  for (std::uint32_t i = 0; i < n; ++i) {
    EXPECT_EQ(r.step(8.0), SafetyState::kIdle);
    EXPECT_LE(std::fabs(r.cmd.torque_nm[0]), prev);
    prev = std::fabs(r.cmd.torque_nm[0]);
  }
  EXPECT_EQ(r.cmd.torque_nm[0], 0.0);
  EXPECT_EQ(r.cmd.mode, CommandMode::kDisabled);
  EXPECT_EQ(r.sup.reason(), FaultReason::kNone);  // not a fault
}

TEST(SafetyRamp, IdleAndSafeStopOverrideTheStrategyCommand) {
  Rig r;
  r.to_idle();
  EXPECT_EQ(r.step(5.0), SafetyState::kIdle);
  EXPECT_EQ(r.cmd.mode, CommandMode::kDisabled);
  EXPECT_EQ(r.cmd.torque_nm[0], 0.0);
}

TEST(SafetyRamp, FaultLatchesUntilResetUnderSaneInputs) {
  Rig r;
  r.to_assist();
  r.f.cuffs[0].force_n = 100.0;
  r.step();
  const std::uint64_t t_fault = r.tick;
  EXPECT_EQ(r.sup.reason(), FaultReason::kInteractionForce);
  for (int i = 0; i < 20; ++i) r.step();
  EXPECT_EQ(r.sup.state(), SafetyState::kSafeStop);
  EXPECT_FALSE(r.sup.reset());  // the force is still too high
  EXPECT_EQ(r.sup.state(), SafetyState::kSafeStop);
  r.nominal();
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(r.step(3.0), SafetyState::kSafeStop);  // no self-heal
  EXPECT_EQ(r.cmd.mode, CommandMode::kDisabled);
  EXPECT_EQ(r.sup.reason(), FaultReason::kInteractionForce);
  EXPECT_EQ(r.sup.fault_tick(), t_fault);
  EXPECT_EQ(r.sup.reason_name(), "interaction_force");
  EXPECT_FALSE(r.sup.request(SafetyState::kZeroForce));
  EXPECT_TRUE(r.sup.reset());
  EXPECT_EQ(r.sup.state(), SafetyState::kIdle);
  EXPECT_TRUE(r.sup.request(SafetyState::kZeroForce));
  EXPECT_EQ(r.step(1.0), SafetyState::kZeroForce);
}

TEST(SafetyRamp, EstopHeldBlocksReset) {
  Rig r;
  r.to_assist();
  r.in.hal_status = status::kEstop;
  r.step();
  EXPECT_FALSE(r.sup.reset());
  r.in.hal_status = 0;
  r.step();
  EXPECT_TRUE(r.sup.reset());
}

TEST(SafetyRamp, LaterFaultsDoNotOverwriteTheFirstReason) {
  Rig r;
  r.to_assist();
  r.ramp_up_to(5.0);
  r.f.joints[0].velocity_rad_s = 10.0;
  r.step();
  const auto t0 = r.tick;
  r.f.cuffs[0].force_n = 500.0;
  r.step();
  r.step();
  EXPECT_EQ(r.sup.reason(), FaultReason::kVelocity);
  EXPECT_EQ(r.sup.fault_tick(), t0);
}

// ---- learner heartbeat: an advisory, not a fault ------------------------------------------
TEST(SafetyHeartbeat, StallInZeroForceRaisesTheAdvisoryAtTimeoutPlusOne) {
  Rig r;
  r.to_zero_force();
  r.beating = false;
  const std::uint64_t last_beat = r.tick;
  const std::uint32_t to = r.lim.learner_heartbeat_timeout_ticks;
  while (r.tick < last_beat + to) {
    ASSERT_EQ(r.step(), SafetyState::kZeroForce);
    ASSERT_FALSE(r.sup.learner_stalled()) << r.tick;
  }
  EXPECT_EQ(r.step(), SafetyState::kZeroForce);  // the RT task keeps running
  EXPECT_TRUE(r.sup.learner_stalled());
  EXPECT_EQ(r.sup.learner_stalled_tick(), last_beat + to + 1);
  EXPECT_EQ(r.sup.reason(), FaultReason::kNone);
  // The strategy reacts by going back to the last accepted policy.
  EXPECT_TRUE(r.sup.request(SafetyState::kAssist));
  EXPECT_EQ(r.step(), SafetyState::kAssist);
  r.beating = true;
  r.step();
  EXPECT_FALSE(r.sup.learner_stalled());
}

TEST(SafetyHeartbeat, SilenceOutsideLearningIsNotAStall) {
  Rig r;
  r.to_assist();
  r.beating = false;
  for (std::uint32_t i = 0; i < 3 * r.lim.learner_heartbeat_timeout_ticks; ++i) {
    ASSERT_EQ(r.step(), SafetyState::kAssist);
  }
  EXPECT_FALSE(r.sup.learner_stalled());
  // Entering ZERO_FORCE starts the timeout afresh.
  ASSERT_TRUE(r.sup.request(SafetyState::kZeroForce));
  for (std::uint32_t i = 0; i < r.lim.learner_heartbeat_timeout_ticks; ++i) {
    ASSERT_EQ(r.step(), SafetyState::kZeroForce);
    ASSERT_FALSE(r.sup.learner_stalled()) << i;
  }
  r.step();
  EXPECT_TRUE(r.sup.learner_stalled());
}

TEST(SafetyConstruct, InvalidLimitsOrDtThrow) {
  SafetyLimits l;
  EXPECT_THROW(SafetySupervisor(l, 0.0), std::invalid_argument);
  EXPECT_THROW(SafetySupervisor(l, std::nan("")), std::invalid_argument);
  l.ramp_time_s = 0.011;
  EXPECT_THROW(SafetySupervisor(l, kDt), std::invalid_argument);
  l = SafetyLimits{};
  l.joint_min_rad = 1.0;
  l.joint_max_rad = 0.5;
  EXPECT_THROW(SafetySupervisor(l, kDt), std::invalid_argument);
  l = SafetyLimits{};
  l.overruns_max_per_window = kMaxOverrunsPerWindow + 1;
  EXPECT_THROW(SafetySupervisor(l, kDt), std::invalid_argument);
  l = SafetyLimits{};
  l.velocity_max_rad_s = std::nan("");
  EXPECT_THROW(SafetySupervisor(l, kDt), std::invalid_argument);
}

}  // namespace
}  // namespace exo::core::test
