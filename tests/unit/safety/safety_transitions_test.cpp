// Every (state, event) pair of the transition table, then every request() from every state of
// a live supervisor. The expected set is written out here from the state diagram,
// independently of the table in safety_state.hpp.
#include <set>
#include <utility>

#include "safety_rig.hpp"

namespace exo::core::test {
namespace {
using S = SafetyState;
using E = SafetyEvent;

const std::set<std::pair<std::pair<S, E>, S>>& allowed() {
  static const std::set<std::pair<std::pair<S, E>, S>> a{
      {{S::kInit, E::kSane}, S::kIdle},
      {{S::kIdle, E::kRequestZeroForce}, S::kZeroForce},
      {{S::kIdle, E::kFault}, S::kFault},
      {{S::kZeroForce, E::kRequestAssist}, S::kAssist},
      {{S::kZeroForce, E::kRequestIdle}, S::kIdle},
      {{S::kZeroForce, E::kFault}, S::kFault},
      {{S::kAssist, E::kRequestZeroForce}, S::kZeroForce},
      {{S::kAssist, E::kRequestIdle}, S::kIdle},
      {{S::kAssist, E::kFault}, S::kFault},
      {{S::kFault, E::kRampDone}, S::kSafeStop},
      {{S::kSafeStop, E::kReset}, S::kIdle},
  };
  return a;
}

constexpr S kStates[] = {S::kInit, S::kIdle, S::kZeroForce, S::kAssist, S::kFault, S::kSafeStop};
constexpr E kEvents[] = {E::kSane,          E::kRequestIdle, E::kRequestZeroForce,
                         E::kRequestAssist, E::kFault,       E::kRampDone,
                         E::kReset};

TEST(SafetyTransitions, TableMatchesTheStateDiagramPairByPair) {
  std::size_t n_allowed = 0;
  for (S s : kStates) {
    for (E e : kEvents) {
      const auto got = transition(s, e);
      std::optional<S> want;
      for (const auto& [k, v] : allowed()) {
        if (k.first == s && k.second == e) want = v;
      }
      EXPECT_EQ(got, want) << to_string(s) << " + " << to_string(e);
      n_allowed += got.has_value() ? 1u : 0u;
    }
  }
  EXPECT_EQ(n_allowed, allowed().size());
}

TEST(SafetyTransitions, OutOfRangeEnumValuesAreRefused) {
  EXPECT_FALSE(transition(static_cast<S>(200), E::kSane).has_value());
  EXPECT_FALSE(transition(S::kIdle, static_cast<E>(200)).has_value());
}

TEST(SafetyTransitions, NamesAreDistinct) {
  std::set<std::string_view> names;
  for (S s : kStates) names.insert(to_string(s));
  EXPECT_EQ(names.size(), kNumSafetyStates);
  std::set<std::string_view> reasons;
  for (std::size_t i = 0; i < kNumFaultReasons; ++i) {
    reasons.insert(to_string(static_cast<FaultReason>(i)));
  }
  EXPECT_EQ(reasons.size(), kNumFaultReasons);
  EXPECT_EQ(reasons.count("?"), 0u);
}

// Brings a fresh rig into state s.
void reach(Rig& r, S s) {
  switch (s) {
    case S::kInit:
      break;
    case S::kIdle:
      r.to_idle();
      break;
    case S::kZeroForce:
      r.to_zero_force();
      break;
    case S::kAssist:
      r.to_assist();
      break;
    case S::kFault: {
      // A fault with torque flowing stays in FAULT for the ramp.
      r.to_assist();
      r.ramp_up_to(5.0);
      ASSERT_TRUE(r.sup.trip(FaultReason::kExternal));
      ASSERT_EQ(r.step(5.0), S::kFault);
      break;
    }
    case S::kSafeStop:
      r.to_idle();
      ASSERT_TRUE(r.sup.trip(FaultReason::kExternal));
      ASSERT_EQ(r.step(), S::kSafeStop);  // no torque flowing: the ramp is empty
      break;
  }
  ASSERT_EQ(r.sup.state(), s);
}

TEST(SafetyTransitions, RequestFromEveryStateToEveryTarget) {
  for (S from : kStates) {
    for (S target : kStates) {
      Rig r;
      reach(r, from);
      std::optional<S> want;
      for (const auto& [k, v] : allowed()) {
        const bool is_request = k.second == E::kRequestIdle || k.second == E::kRequestZeroForce ||
                                k.second == E::kRequestAssist;
        if (k.first == from && is_request && v == target) want = v;
      }
      const bool ok = r.sup.request(target);
      EXPECT_EQ(ok, want.has_value()) << to_string(from) << " -> " << to_string(target);
      EXPECT_EQ(r.sup.state(), ok ? target : from)
          << to_string(from) << " -> " << to_string(target);
    }
  }
}

TEST(SafetyTransitions, InitGoesIdleOnFirstSaneTickOnly) {
  Rig r;
  r.f.joints[0].angle_rad = 3.0;  // out of range: not sane
  EXPECT_EQ(r.step(), S::kInit);
  EXPECT_EQ(r.cmd.mode, CommandMode::kDisabled);
  EXPECT_EQ(r.sup.reason(), FaultReason::kNone);  // INIT never latches a fault
  r.nominal();
  EXPECT_EQ(r.step(), S::kIdle);
}

TEST(SafetyTransitions, IdleRefusesZeroForceWhenLastTickWasNotSane) {
  Rig r;
  r.to_idle();
  r.f.joints[0].velocity_rad_s = 100.0;
  EXPECT_EQ(r.step(), S::kSafeStop);  // a fault in IDLE latches too
  EXPECT_FALSE(r.sup.request(S::kZeroForce));
}

TEST(SafetyTransitions, FaultToSafeStopOnlyWhenRampDone) {
  Rig r;
  reach(r, S::kFault);
  EXPECT_FALSE(r.sup.reset());  // FAULT cannot be reset, it must finish the ramp
  for (std::uint32_t i = 1; i < r.sup.ramp_ticks(); ++i) {
    if (r.step(5.0) == S::kSafeStop) break;
  }
  EXPECT_EQ(r.sup.state(), S::kSafeStop);
}

TEST(SafetyTransitions, SafeStopResetToIdleThenCanRelearn) {
  Rig r;
  reach(r, S::kSafeStop);
  EXPECT_EQ(r.step(), S::kSafeStop);
  EXPECT_TRUE(r.sup.reset());
  EXPECT_EQ(r.sup.state(), S::kIdle);
  EXPECT_EQ(r.sup.reason(), FaultReason::kNone);
  EXPECT_TRUE(r.sup.request(S::kZeroForce));
}

TEST(SafetyTransitions, TripIsRefusedWhereThereIsNoFaultTransition) {
  for (S s : {S::kInit, S::kFault, S::kSafeStop}) {
    Rig r;
    reach(r, s);
    EXPECT_FALSE(r.sup.trip(FaultReason::kExternal)) << to_string(s);
  }
  Rig r;
  r.to_assist();
  EXPECT_FALSE(r.sup.trip(FaultReason::kNone));
  EXPECT_FALSE(r.sup.trip(FaultReason::kLearnerHeartbeat));
}

}  // namespace
}  // namespace exo::core::test
