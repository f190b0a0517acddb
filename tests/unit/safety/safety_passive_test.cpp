// Joint range with the drive off (docs/safety.md "Passive joint-range excursions"): while no
// torque can reach the joint, an excursion is the wearer moving a passive link. It is counted,
// never latched; torque is granted again only once the joint is back inside the grant range.
// While torque is allowed (ZERO_FORCE, ASSIST, the IDLE ramp) the range trips as before.
#include "exo/core/config.hpp"
#include "safety_rig.hpp"

namespace exo::core::test {
namespace {
using S = SafetyState;

TEST(SafetyPassiveRange, ExcursionInIdleIsCountedNotLatched) {
  Rig r;
  r.to_idle();
  const double below = r.lim.joint_min_rad - 0.05;  // heel-strike overshoot of the passive link
  for (int i = 0; i < 20; ++i) {
    r.f.joints[0].angle_rad = below;
    ASSERT_EQ(r.step(), S::kIdle) << i;
    EXPECT_EQ(r.cmd.mode, CommandMode::kDisabled);
    EXPECT_EQ(r.cmd.torque_nm[0], 0.0);
  }
  EXPECT_EQ(r.sup.reason(), FaultReason::kNone);
  EXPECT_TRUE(r.sup.inputs_sane());
  EXPECT_TRUE(r.sup.passive_range_excursion());
  EXPECT_EQ(r.sup.passive_range_excursions(), 1u);  // one episode, not 20
  EXPECT_EQ(r.sup.last_passive_excursion_tick(), r.tick);
  const auto first_end = r.tick;
  r.nominal();
  EXPECT_EQ(r.step(), S::kIdle);
  EXPECT_FALSE(r.sup.passive_range_excursion());
  r.f.joints[0].angle_rad = r.lim.joint_max_rad + 0.01;  // the other end, a second episode
  EXPECT_EQ(r.step(), S::kIdle);
  EXPECT_EQ(r.sup.passive_range_excursions(), 2u);
  EXPECT_GT(r.sup.last_passive_excursion_tick(), first_end);
}

TEST(SafetyPassiveRange, OtherChecksStillLatchInIdleDuringAnExcursion) {
  // Only the range is passive: a NaN or an e-stop while out of range still latches.
  Rig r;
  r.to_idle();
  r.f.joints[0].angle_rad = r.lim.joint_min_rad - 0.05;
  r.f.joints[0].velocity_rad_s = r.lim.velocity_max_rad_s + 1.0;
  EXPECT_EQ(r.step(), S::kSafeStop);
  EXPECT_EQ(r.sup.reason(), FaultReason::kVelocity);
}

TEST(SafetyPassiveRange, TorqueIsGrantedOnlyInsideTheGrantRange) {
  Rig r;
  r.to_idle();
  const double m = r.lim.grant_range_margin_rad;
  ASSERT_GT(m, 0.0);
  const struct {
    double angle;
    bool grant;
  } cases[] = {
      {r.lim.joint_min_rad - 0.05, false},     // outside the range
      {r.lim.joint_min_rad, false},            // at the limit
      {r.lim.joint_min_rad + 0.5 * m, false},  // inside the range, inside the margin
      {r.lim.joint_max_rad - 0.5 * m, false},
      {r.lim.joint_min_rad + m, true},  // at the grant range's edge
      {r.lim.joint_max_rad - m, true},
  };
  for (const auto& c : cases) {
    Rig q;
    q.to_idle();
    q.f.joints[0].angle_rad = c.angle;
    ASSERT_EQ(q.step(), S::kIdle);
    EXPECT_EQ(q.sup.grant_range_ok(), c.grant) << c.angle;
    EXPECT_EQ(q.sup.request(S::kZeroForce), c.grant) << c.angle;
  }
}

TEST(SafetyPassiveRange, RangeStillTripsWhileTorqueIsAllowed) {
  for (const S st : {S::kZeroForce, S::kAssist}) {
    Rig r;
    if (st == S::kZeroForce) {
      r.to_zero_force();
    } else {
      r.to_assist();
    }
    r.f.joints[0].angle_rad = r.lim.joint_min_rad - 1e-6;
    const S s = r.step();
    EXPECT_TRUE(s == S::kFault || s == S::kSafeStop) << to_string(st);
    EXPECT_EQ(r.sup.reason(), FaultReason::kJointRange) << to_string(st);
    EXPECT_EQ(r.sup.passive_range_excursions(), 0u);
  }
}

TEST(SafetyPassiveRange, RangeTripsDuringTheIdleRampWhileTorqueIsStillApplied) {
  Rig r;
  r.to_assist();
  r.ramp_up_to(5.0);
  ASSERT_TRUE(r.sup.request(S::kIdle));
  ASSERT_TRUE(r.sup.ramping());
  r.f.joints[0].angle_rad = r.lim.joint_max_rad + 0.01;
  const S s = r.step();
  EXPECT_TRUE(s == S::kFault || s == S::kSafeStop);
  EXPECT_EQ(r.sup.reason(), FaultReason::kJointRange);
}

TEST(SafetyPassiveRange, SafeStopExcursionDoesNotBlockResetButBlocksTheGrant) {
  Rig r;
  r.to_assist();
  r.f.joints[0].velocity_rad_s = 100.0;
  r.step();
  for (int i = 0; i < 10 && r.sup.state() != S::kSafeStop; ++i) r.step();
  ASSERT_EQ(r.sup.state(), S::kSafeStop);
  r.nominal();
  r.f.joints[0].angle_rad = r.lim.joint_min_rad - 0.05;
  EXPECT_EQ(r.step(), S::kSafeStop);
  EXPECT_EQ(r.sup.passive_range_excursions(), 1u);
  EXPECT_EQ(r.sup.reason(), FaultReason::kVelocity);  // the first reason is kept
  EXPECT_TRUE(r.sup.reset());                         // back to IDLE: still no torque
  EXPECT_EQ(r.step(), S::kIdle);
  EXPECT_FALSE(r.sup.request(S::kZeroForce));  // not while outside the grant range
  r.nominal();
  EXPECT_EQ(r.step(), S::kIdle);
  EXPECT_TRUE(r.sup.request(S::kZeroForce));
}

TEST(SafetyPassiveRange, InitWaitsForAnInRangeReadingAndNeverLatches) {
  Rig r;
  r.f.joints[0].angle_rad = r.lim.joint_max_rad + 0.3;
  EXPECT_EQ(r.step(), S::kInit);
  EXPECT_EQ(r.sup.reason(), FaultReason::kNone);
  r.nominal();
  EXPECT_EQ(r.step(), S::kIdle);
}

TEST(SafetyPassiveRange, GrantMarginIsLoadedAndValidated) {
  auto load = [](const std::string& text) {
    auto doc = exo::cfg::Document::parse(text, "safety.toml");
    auto root = doc.root();
    auto s = root.section("safety", true);
    return load_safety(s);
  };
  EXPECT_DOUBLE_EQ(load("[safety]\ngrant_range_margin_rad = 0.1\n").grant_range_margin_rad, 0.1);
  EXPECT_THROW(load("[safety]\ngrant_range_margin_rad = -0.1\n"), exo::cfg::ConfigError);
  EXPECT_THROW(load("[safety]\ngrant_range_margin_rad = 0.6\n"), exo::cfg::ConfigError);
  // Cross-field: the grant range must not be empty.
  EXPECT_THROW(load("[safety]\njoint_min_rad = 0.0\njoint_max_rad = 0.5\n"
                    "grant_range_margin_rad = 0.3\n"),
               exo::cfg::ConfigError);
  SafetyLimits l;
  l.grant_range_margin_rad = std::nan("");
  EXPECT_THROW(l.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace exo::core::test
