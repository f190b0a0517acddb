// The RT side of the learner exchange (AssistTick): a policy never overrides the supervisor's
// IDLE/SAFE_STOP, a stalled learner is acted on (docs/safety.md "Learner heartbeat"), and every
// policy that does not run is reported back so the learner never waits for its cost.
#include <limits>

#include "exo/core/alloc_guard.hpp"
#include "strategy_rig.hpp"

namespace exo::strategy::test {
namespace {
using exo::core::SafetyState;

// Torque granted, features settled: ZERO_FORCE, transparent, a few cycles done.
void to_zero_force(TickRig& r) {
  ASSERT_TRUE(r.run_until(
      [&] { return r.at.supervisor().state() == SafetyState::kZeroForce && r.at.cycles() >= 2; },
      60000));
  ASSERT_EQ(r.at.mode(), Mode::kTransparent);
}

TEST(StrategyIdleAuthority, APolicyNeverMovesTheSupervisorOutOfIdle) {
  for (const Mode m : {Mode::kRollout, Mode::kAssist}) {
    TickRig r;
    to_zero_force(r);
    ASSERT_TRUE(r.at.supervisor().request(SafetyState::kIdle));  // operator's graceful stop
    ASSERT_TRUE(r.ch->policies.try_push(r.policy(41, m)));
    r.next_switch();
    for (int i = 0; i < 3000; ++i) {
      r.step();
      ASSERT_EQ(r.at.supervisor().state(), SafetyState::kIdle) << to_string(m) << " tick " << i;
      ASSERT_EQ(r.out.mode, CommandMode::kDisabled);
    }
    EXPECT_EQ(r.at.deferred_policies(), 1u) << to_string(m);
    EXPECT_NE(r.at.policy_id(), 41u) << "the policy must not be taken while IDLE";
    EXPECT_EQ(r.refusals(41, Refusal::kNotRunnable), 1u) << "handed back to the learner";
    EXPECT_EQ(r.at.rejected_policies(), 0u);  // it was fine, only not runnable
  }
}

TEST(StrategyIdleAuthority, APolicyNeverLeavesSafeStop) {
  TickRig r;
  to_zero_force(r);
  ASSERT_TRUE(r.at.supervisor().trip(exo::core::FaultReason::kExternal));
  ASSERT_TRUE(
      r.run_until([&] { return r.at.supervisor().state() == SafetyState::kSafeStop; }, 100));
  ASSERT_TRUE(r.ch->policies.try_push(r.policy(42, Mode::kAssist)));
  r.next_switch();
  r.next_switch();
  EXPECT_EQ(r.at.supervisor().state(), SafetyState::kSafeStop);
  EXPECT_EQ(r.refusals(42, Refusal::kNotRunnable), 1u);
}

TEST(StrategyIdleAuthority, ModeChangesBetweenTorqueStatesStillWork) {
  TickRig r;
  to_zero_force(r);
  ASSERT_TRUE(r.ch->policies.try_push(r.policy(7, Mode::kAssist)));
  r.next_switch();
  EXPECT_EQ(r.at.supervisor().state(), SafetyState::kAssist);
  EXPECT_EQ(r.at.mode(), Mode::kAssist);
  EXPECT_EQ(r.at.policy_id(), 7u);
  ASSERT_TRUE(r.ch->policies.try_push(r.policy(8, Mode::kRollout)));  // relearn
  r.next_switch();
  EXPECT_EQ(r.at.supervisor().state(), SafetyState::kZeroForce);
  EXPECT_EQ(r.at.mode(), Mode::kRollout);
  EXPECT_EQ(r.at.deferred_policies(), 0u);
}

TEST(StrategyExchange, CorruptedPolicyIsReportedAsUnacceptable) {
  TickRig r;
  to_zero_force(r);
  PolicyMsg bad = r.policy(99, Mode::kRollout);
  bad.policy.w[3] = std::numeric_limits<double>::quiet_NaN();
  ASSERT_TRUE(r.ch->policies.try_push(bad));
  r.next_switch();
  EXPECT_EQ(r.at.rejected_policies(), 1u);
  EXPECT_EQ(r.refusals(99, Refusal::kUnacceptable), 1u);
  EXPECT_EQ(r.at.mode(), Mode::kTransparent);
  EXPECT_NE(r.at.policy_id(), 99u);
}

// A hung learner: it stops reading reports (and publishes nothing). The supervisor's advisory
// fires learner_heartbeat_timeout_ticks after the first unread report, in ZERO_FORCE.
void hang_until_stall(TickRig& r) {
  r.learner_consumes = false;
  const std::uint64_t limit = r.cfg.safety.learner_heartbeat_timeout_ticks + 40000;
  ASSERT_TRUE(r.run_until([&] { return r.at.learner_fallbacks() > 0; }, limit))
      << "the stall advisory was not acted on";
}

TEST(StrategyLearnerStall, FallsBackToAssistWithTheLastAcceptedAssistPolicy) {
  TickRig r;
  to_zero_force(r);
  ASSERT_TRUE(r.ch->policies.try_push(r.policy(7, Mode::kAssist)));
  r.next_switch();
  ASSERT_EQ(r.at.mode(), Mode::kAssist);
  ASSERT_TRUE(r.ch->policies.try_push(r.policy(8, Mode::kRollout)));  // relearning starts
  r.next_switch();
  ASSERT_EQ(r.at.mode(), Mode::kRollout);
  hang_until_stall(r);
  EXPECT_TRUE(r.at.supervisor().learner_stalled());
  EXPECT_EQ(r.at.learner_fallbacks(), 1u);
  r.step();
  EXPECT_EQ(r.at.supervisor().state(), SafetyState::kAssist);
  EXPECT_EQ(r.at.mode(), Mode::kAssist);
  EXPECT_EQ(r.at.policy_id(), 7u) << "the last policy that ran in ASSIST";
  // The interrupted rollout is handed back for when the learner returns.
  r.drain();
  EXPECT_EQ(r.refusals(8, Refusal::kNotRunnable), 1u);
  // Tracking goes on without a fault or a torque step beyond the slew limit, for cycles.
  for (int i = 0; i < 20000; ++i) {
    r.step();
    ASSERT_EQ(r.at.supervisor().state(), SafetyState::kAssist) << i;
  }
  const double slew = r.cfg.protocol.slew_fraction * r.cfg.safety.torque_rate_max_nm_s * r.cfg.dt_s;
  EXPECT_LE(r.max_step_nm, slew + 1e-12);
  EXPECT_EQ(r.at.learner_fallbacks(), 1u) << "one reaction per stall";
}

TEST(StrategyLearnerStall, WithoutAnAssistPolicyStaysInZeroForceTransparent) {
  TickRig r;
  to_zero_force(r);
  ASSERT_TRUE(r.ch->policies.try_push(r.policy(5, Mode::kRollout)));
  r.next_switch();
  ASSERT_EQ(r.at.mode(), Mode::kRollout);
  hang_until_stall(r);
  r.step();
  EXPECT_EQ(r.at.supervisor().state(), SafetyState::kZeroForce);  // torque law keeps running
  EXPECT_EQ(r.at.mode(), Mode::kTransparent);
  EXPECT_FALSE(r.at.have_assist_policy());
  // A rollout still queued from before the hang does not start while the learner is stalled.
  ASSERT_TRUE(r.ch->policies.try_push(r.policy(6, Mode::kRollout)));
  r.next_switch();
  EXPECT_EQ(r.at.mode(), Mode::kTransparent);
  r.drain();
  EXPECT_EQ(r.refusals(5, Refusal::kNotRunnable), 1u);
  EXPECT_EQ(r.refusals(6, Refusal::kNotRunnable), 1u);
  // The learner comes back: the advisory clears and a new rollout may start.
  r.learner_consumes = true;
  r.step();
  EXPECT_FALSE(r.at.supervisor().learner_stalled());
  ASSERT_TRUE(r.ch->policies.try_push(r.policy(9, Mode::kRollout)));
  r.next_switch();
  EXPECT_EQ(r.at.mode(), Mode::kRollout);
  EXPECT_EQ(r.at.policy_id(), 9u);
}

TEST(StrategyExchange, RefusalsAndTheStallFallbackAllocateNothing) {
  ASSERT_TRUE(exo::alloc_guard::installed());
  TickRig r;
  r.reports.reserve(1000);
  to_zero_force(r);
  ASSERT_TRUE(r.ch->policies.try_push(r.policy(7, Mode::kAssist)));
  r.next_switch();
  ASSERT_TRUE(r.ch->policies.try_push(r.policy(8, Mode::kRollout)));
  PolicyMsg bad = r.policy(9, Mode::kRollout);
  bad.policy.w[0] = std::numeric_limits<double>::infinity();
  ASSERT_TRUE(r.ch->policies.try_push(bad));
  r.learner_consumes = false;
  exo::alloc_guard::reset();
  exo::alloc_guard::arm();
  for (int i = 0; i < 40000; ++i) r.step();  // refusal, relearn, stall, fallback
  exo::alloc_guard::disarm();
  EXPECT_EQ(exo::alloc_guard::count(), 0u);
  EXPECT_EQ(r.at.rejected_policies(), 1u);
  EXPECT_EQ(r.at.learner_fallbacks(), 1u);
}

}  // namespace
}  // namespace exo::strategy::test
