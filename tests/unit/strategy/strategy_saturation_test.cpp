// Actuator saturation and TDE-CFONTSM: the drive clips the command at 0.5 N·m and reports the
// torque it really applied. With kSaturated flagged, TDE uses that torque as τ(k−1) and the
// command stays bounded; a drive that clips silently (the old behaviour, TDE seeing only the
// command) winds the command up until the supervisor trips kTorque.
#include <algorithm>
#include <cstdio>

#include "strategy_rig.hpp"

namespace exo::strategy::test {
namespace {
using exo::core::SafetyState;

struct Outcome {
  SafetyState state;
  exo::core::FaultReason reason;
  double peak_cmd;
  std::uint64_t saturated_ticks;
};

Outcome run(bool flag_saturation) {
  TickRig r;
  r.cfg.protocol.law = AssistLaw::kTdeCfontsm;
  r.amp = 0.05;  // small motion: the law's own terms stay far below the torque limit
  AssistTick at(r.cfg, *r.ch);
  r.frame(0);
  at.start(r.f);
  constexpr double kLimit = 0.5;  // N·m, the campaign's actuator_saturation
  double applied = 0.0, peak = 0.0;
  bool assist_requested = false;
  for (std::uint64_t k = 0; k < 60000; ++k) {
    r.frame(k);
    r.f.joints[0].torque_nm = applied;  // the drive's torque measurement
    if (flag_saturation && at.supervisor().state() == SafetyState::kAssist) {
      r.f.joints[0].status |= status::kSaturated;
    }
    AssistTick::TickInputs ti;
    ti.tick = k;
    at.step(r.f, ti, r.out, r.rec);
    const double cmd = r.out.mode == CommandMode::kTorque ? r.out.torque_nm[0] : 0.0;
    applied = std::clamp(cmd, -kLimit, kLimit);
    if (at.supervisor().state() == SafetyState::kAssist) peak = std::max(peak, std::fabs(cmd));
    CycleReport rep;
    while (r.ch->reports.try_pop(rep)) {
    }
    if (!assist_requested && at.supervisor().state() == SafetyState::kZeroForce &&
        at.cycles() >= 2) {
      assist_requested = r.ch->policies.try_push(r.policy(7, Mode::kAssist));
    }
    if (!exo::core::torque_allowed(at.supervisor().state()) && assist_requested &&
        at.cycles() > 3) {
      break;
    }
  }
  return {at.supervisor().state(), at.supervisor().reason(), peak, at.saturated_ticks()};
}

TEST(StrategySaturation, ReportedSaturationKeepsTdeFromWindingUp) {
  const Outcome flagged = run(true);
  EXPECT_EQ(flagged.state, SafetyState::kAssist) << exo::core::to_string(flagged.reason);
  EXPECT_GT(flagged.saturated_ticks, 10000u);
  const Outcome silent = run(false);  // what TDE did before: only the command was known
  EXPECT_EQ(silent.saturated_ticks, 0u);
  EXPECT_LT(flagged.peak_cmd, 0.5 * silent.peak_cmd)
      << "flagged peak " << flagged.peak_cmd << " N·m, silent " << silent.peak_cmd;
  std::printf(
      "saturation at 0.5 N·m: peak command %.2f N·m with kSaturated reported, %.2f N·m "
      "without (%s)\n",
      flagged.peak_cmd, silent.peak_cmd, exo::core::to_string(silent.reason));
}

}  // namespace
}  // namespace exo::strategy::test
