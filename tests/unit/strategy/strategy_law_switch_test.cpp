// ASSIST under SAC, then a relearn: the zero-force law (TDE-CFONTSM) takes over again after
// seconds without running. It must restart from the present motion and the torque applied
// (AssistTick::tde_idle_), not from its position history of before: that history read as a huge
// acceleration, and the command ran at the slew limit on the ticks after the switch.
#include "strategy_rig.hpp"

namespace exo::strategy::test {
namespace {

TEST(StrategyLawSwitch, TdeResumesBumplessAfterSacAssist) {
  TickRig r;
  ASSERT_TRUE(r.run_until(
      [&] {
        return r.at.supervisor().state() == exo::core::SafetyState::kZeroForce &&
               r.at.cycles() >= 2;
      },
      60000));
  ASSERT_TRUE(r.ch->policies.try_push(r.policy(7, Mode::kAssist)));
  r.next_switch();
  ASSERT_EQ(r.at.mode(), Mode::kAssist);  // SAC (the rig's assist law) for a whole cycle
  ASSERT_TRUE(r.ch->policies.try_push(r.policy(8, Mode::kRollout)));
  ASSERT_TRUE(r.run_until([&] { return r.at.mode() == Mode::kRollout; }, 40000));
  // From the switch on: the largest torque step over the next 100 ms.
  const double slew = r.cfg.protocol.slew_fraction * r.cfg.safety.torque_rate_max_nm_s * r.cfg.dt_s;
  double worst = 0.0;
  double prev = r.out.torque_nm[0];
  for (int i = 0; i < 100; ++i) {
    r.step();
    worst = std::max(worst, std::fabs(r.out.torque_nm[0] - prev));
    prev = r.out.torque_nm[0];
  }
  EXPECT_LT(worst, 0.25 * slew) << "the TDE restart was not bumpless: " << worst << " N·m/tick";
}

}  // namespace
}  // namespace exo::strategy::test
