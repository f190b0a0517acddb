// The learner runs on its own thread and only shares an atomic heartbeat counter with the RT
// side. A learner that hangs (stops beating) leaves the RT loop running in ZERO_FORCE with the
// stall advisory raised, never a fault. Run under TSan (build/safety-tsan) this also checks the
// intended exchange pattern is race-free.
#include <atomic>
#include <thread>

#include "safety_rig.hpp"

namespace exo::core::test {
namespace {

TEST(SafetyThreads, HungLearnerThreadRaisesAdvisoryOnly) {
  SafetyLimits l;
  l.learner_heartbeat_timeout_ticks = 50;
  Rig r(l);
  r.beating = false;  // the heartbeat comes from the learner thread below
  std::atomic<std::uint64_t> heartbeat{0};
  std::atomic<bool> hang{false}, stop{false};
  std::atomic<std::uint64_t> rt_ticks{0};
  std::thread learner([&] {
    while (!stop.load(std::memory_order_acquire)) {
      // Beat once per RT tick seen, until told to hang.
      const auto seen = rt_ticks.load(std::memory_order_acquire);
      if (!hang.load(std::memory_order_acquire)) heartbeat.store(seen, std::memory_order_release);
      std::this_thread::yield();
    }
  });
  auto tick = [&] {
    r.hb = heartbeat.load(std::memory_order_acquire);
    // Rig::step() overwrites in.learner_heartbeat with r.hb.
    const auto s = r.step();
    rt_ticks.fetch_add(1, std::memory_order_release);
    return s;
  };
  ASSERT_EQ(tick(), SafetyState::kIdle);
  ASSERT_TRUE(r.sup.request(SafetyState::kZeroForce));
  // Healthy learner, in lock-step (a free-running test loop would outrun an unscheduled thread
  // on a loaded machine, which is exactly a hang): each tick waits for the beat it triggered.
  for (int i = 0; i < 200; ++i) {
    ASSERT_EQ(tick(), SafetyState::kZeroForce);
    ASSERT_FALSE(r.sup.learner_stalled()) << i;
    while (heartbeat.load(std::memory_order_acquire) < rt_ticks.load()) std::this_thread::yield();
  }
  hang.store(true, std::memory_order_release);
  std::uint64_t n = 0;
  while (!r.sup.learner_stalled() && n < 100000) {
    ASSERT_EQ(tick(), SafetyState::kZeroForce);
    ++n;
  }
  EXPECT_TRUE(r.sup.learner_stalled());
  EXPECT_GE(n, l.learner_heartbeat_timeout_ticks);
  EXPECT_EQ(r.sup.reason(), FaultReason::kNone);
  EXPECT_EQ(r.sup.state(), SafetyState::kZeroForce);
  stop.store(true, std::memory_order_release);
  learner.join();
}

}  // namespace
}  // namespace exo::core::test
