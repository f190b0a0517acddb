// The learner's side of a refused rollout: the test plays the RT side with fabricated cycle
// reports. A rollout the RT refuses as unacceptable is an infeasible sample: it is redrawn (the
// paper's safe exploration: invalid samples never run), and the PI²-CMA batch still completes.
#include <algorithm>
#include <cstdio>
#include <limits>
#include <map>

#include "exo/core/safety_limits.hpp"
#include "exo/learning/model.hpp"
#include "exo/primitives/rhythmic_dmp.hpp"
#include "exo/strategy/learner.hpp"
#include "strategy_rig.hpp"

namespace exo::strategy::test {
namespace {

struct LearnerRig {
  exo::firmware::FirmwareConfig fc = firmware_config();
  exo::learning::Model model =
      exo::learning::load_model(std::string(EXO_CONFIG_DIR) + "/models/exo_model.bin");
  std::unique_ptr<Channels> ch = std::make_unique<Channels>();
  std::unique_ptr<Learner> learner;
  std::uint64_t cycle = 0;
  std::map<std::uint32_t, PolicyMsg> seen;  // every policy published, by id

  LearnerRig() {
    LearnerConfig lc;
    lc.protocol.space = SearchSpace::kAutoencoder;
    lc.pi2 = fc.pi2;
    lc.cost = fc.assist.cost;
    lc.cost.eta = 0.0;  // never converge: every batch ends in an update and a new batch
    lc.dmp = fc.assist.dmp;
    lc.safety = fc.assist.safety;
    lc.seed = 11;
    learner = std::make_unique<Learner>(lc, model, *ch);
  }
  CycleReport cycle_report(std::uint32_t id, Mode m, double cost) {
    CycleReport r;
    r.cycle = cycle++;
    r.policy_id = id;
    r.mode = m;
    r.afo_locked = true;
    r.valid = true;
    r.period_s = 1.0;
    r.freq_hz = 1.0;
    r.amp_rad = 0.5;
    r.min_rad = 0.1;
    r.max_rad = 1.1;
    r.n_bins = 20;
    for (std::uint32_t b = 0; b < r.n_bins; ++b) r.bins[b] = cost / r.n_bins;
    r.cost = cost;
    r.n_ticks = 1000;
    return r;
  }
  void send(const CycleReport& r) {
    ASSERT_TRUE(ch->reports.try_push(r));
    learner->run_once();
  }
  std::vector<PolicyMsg> take_policies() {
    std::vector<PolicyMsg> v;
    PolicyMsg m;
    while (ch->policies.try_pop(m)) {
      seen[m.id] = m;
      v.push_back(m);
    }
    return v;
  }
  CycleReport refusal(std::uint32_t id, Refusal why) {
    CycleReport r;
    r.kind = ReportKind::kPolicyRefused;
    r.refusal = why;
    r.policy_id = id;
    r.mode = Mode::kRollout;
    r.cycle = cycle;
    return r;
  }
  // Feature extraction until the first batch is published.
  std::vector<PolicyMsg> first_batch() {
    for (int i = 0; i < 20 && learner->phase() != LearnerPhase::kLearning; ++i) {
      send(cycle_report(0, Mode::kTransparent, 1.0));
    }
    EXPECT_EQ(learner->phase(), LearnerPhase::kLearning);
    auto b = take_policies();
    EXPECT_EQ(b.size(), fc.pi2.rollouts);
    return b;
  }
};

bool same_weights(const PolicyMsg& a, const PolicyMsg& b) {
  return std::equal(a.policy.w.begin(), a.policy.w.end(), b.policy.w.begin());
}

TEST(StrategyRefusedRollout, AnUnacceptableRolloutIsRedrawnAndTheBatchCompletes) {
  LearnerRig g;
  auto batch = g.first_batch();
  ASSERT_FALSE(batch.empty());
  // The RT side refuses the first rollout (corrupted at the exchange) and runs the others.
  g.send(g.refusal(batch[0].id, Refusal::kUnacceptable));
  for (std::size_t k = 1; k < batch.size(); ++k) {
    g.send(g.cycle_report(batch[k].id, Mode::kRollout, 1.0 + 0.1 * static_cast<double>(k)));
  }
  EXPECT_EQ(g.learner->stats().updates, 0u) << "the refused slot has no cost yet";
  const auto redrawn = g.take_policies();
  ASSERT_EQ(redrawn.size(), 1u) << "one new sample for the refused slot";
  EXPECT_EQ(redrawn[0].mode, Mode::kRollout);
  EXPECT_NE(redrawn[0].id, batch[0].id);
  EXPECT_FALSE(same_weights(redrawn[0], batch[0])) << "an infeasible sample is redrawn";
  g.send(g.cycle_report(redrawn[0].id, Mode::kRollout, 2.0));
  EXPECT_EQ(g.learner->stats().updates, 1u) << "the batch completed";
  EXPECT_EQ(g.learner->stats().rollouts_refused_rt, 1u);
  EXPECT_EQ(g.learner->stats().rollouts_infeasible, 0u);
  EXPECT_EQ(g.take_policies().size(), g.fc.pi2.rollouts) << "the next batch started";
}

TEST(StrategyRefusedRollout, AlwaysRefusedSlotGetsTheWorstCostAndTheBatchStillCompletes) {
  LearnerRig g;
  auto batch = g.first_batch();
  std::uint32_t id = batch[0].id;
  const std::uint32_t tries = ProtocolParams{}.max_resample;
  for (std::uint32_t i = 0; i <= tries; ++i) {
    g.send(g.refusal(id, Refusal::kUnacceptable));
    const auto p = g.take_policies();
    if (i < tries) {
      ASSERT_EQ(p.size(), 1u) << i;
      id = p[0].id;
    } else {
      EXPECT_TRUE(p.empty()) << "given up after max_resample redraws";
    }
  }
  EXPECT_EQ(g.learner->stats().rollouts_infeasible, 1u);
  for (std::size_t k = 1; k < batch.size(); ++k) {
    g.send(g.cycle_report(batch[k].id, Mode::kRollout, 1.0));
  }
  EXPECT_EQ(g.learner->stats().updates, 1u);
}

TEST(StrategyRefusedRollout, ANotRunnableRolloutIsRerunUnchanged) {
  LearnerRig g;
  auto batch = g.first_batch();
  g.send(g.refusal(batch[1].id, Refusal::kNotRunnable));
  const auto again = g.take_policies();
  ASSERT_EQ(again.size(), 1u);
  EXPECT_NE(again[0].id, batch[1].id);
  EXPECT_TRUE(same_weights(again[0], batch[1])) << "same sample: it was fine, only not runnable";
  EXPECT_EQ(g.learner->stats().rollouts_refused_rt, 0u);
  EXPECT_EQ(g.learner->stats().policies_handed_back, 1u);
  for (std::size_t k = 0; k < batch.size(); ++k) {
    g.send(g.cycle_report(k == 1 ? again[0].id : batch[k].id, Mode::kRollout, 1.0));
  }
  EXPECT_EQ(g.learner->stats().updates, 1u);
}

TEST(StrategyRefusedRollout, RefusalsAreNotLoggedAsGaitCycles) {
  LearnerRig g;
  auto batch = g.first_batch();
  const std::size_t n = g.learner->cycles().size();
  g.send(g.refusal(batch[0].id, Refusal::kUnacceptable));
  EXPECT_EQ(g.learner->cycles().size(), n);
}

}  // namespace
}  // namespace exo::strategy::test

namespace exo::strategy::test {
namespace {
// Every published policy carries the range of amplitude scales the RT tick may apply to it
// (PolicyMsg::scale_lo/hi). Where the range stops short of the tracker's own clamp, the scaled
// cycle sits on the safety envelope's edge: inside at the bound, outside just beyond it.
TEST(StrategyLearnerScale, PublishedRangeEndsWhereTheScaledCycleLeavesTheEnvelope) {
  LearnerRig g;
  const auto batch = g.first_batch();
  ASSERT_FALSE(batch.empty());
  const auto& amp = g.fc.assist.protocol.amplitude;
  ASSERT_TRUE(amp.enabled);
  const exo::primitives::RhythmicDmp dmp(g.fc.assist.dmp);
  const auto& lim = g.fc.assist.safety;
  std::size_t bound_by_envelope = 0, feasible = 0;
  for (const auto& m : batch) {
    EXPECT_LE(m.scale_lo, 1.0);
    EXPECT_GE(m.scale_lo, amp.scale_min);
    EXPECT_GE(m.scale_hi, 1.0);
    EXPECT_LE(m.scale_hi, amp.scale_max);
    std::vector<double> y(200), yd(200);
    dmp.rollout(m.policy, 2.0 * std::numbers::pi * 1.0, y, yd);  // the rig's 1 Hz features
    auto inside = [&](double r) {
      for (std::size_t i = 0; i < y.size(); ++i) {
        const double a = m.policy.goal + r * (y[i] - m.policy.goal);
        if (!exo::core::within_envelope(lim, a, r * yd[i], 0.0)) return false;
      }
      return true;
    };
    if (!inside(1.0)) {  // the mean, rerun when no feasible sample was found: never scaled
      EXPECT_EQ(m.scale_lo, 1.0);
      EXPECT_EQ(m.scale_hi, 1.0);
      continue;
    }
    ++feasible;
    EXPECT_TRUE(inside(m.scale_lo));
    EXPECT_TRUE(inside(m.scale_hi));
    if (m.scale_hi < amp.scale_max) {
      ++bound_by_envelope;
      EXPECT_FALSE(inside(m.scale_hi + 1e-6)) << "the range stops short of the envelope";
    }
  }
  // At 1 Hz the knee's velocity peak sits near the 6 rad/s limit: the envelope binds.
  EXPECT_GT(bound_by_envelope, 0u);
  EXPECT_GT(feasible, 0u);
  std::printf("policies %zu, feasible at scale 1: %zu, range bound by the envelope: %zu\n",
              batch.size(), feasible, bound_by_envelope);
}
}  // namespace
}  // namespace exo::strategy::test
