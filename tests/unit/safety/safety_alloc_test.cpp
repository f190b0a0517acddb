// The per-tick API allocates nothing: 100 000 process() calls through every state, faults,
// ramps, resets and requests, with the allocation guard armed.
#include "exo/core/alloc_guard.hpp"
#include "safety_rig.hpp"

namespace exo::core::test {
namespace {

TEST(SafetyAlloc, HundredThousandTicksAllocateNothing) {
  ASSERT_TRUE(exo::alloc_guard::installed()) << "exo_alloc_guard hooks not linked";
  Rig r;
  r.step();  // INIT -> IDLE outside the guard (gtest may allocate in assertions)
  std::uint64_t faults = 0, assists = 0;
  exo::alloc_guard::reset();
  exo::alloc_guard::arm();
  for (int i = 0; i < 100000; ++i) {
    const int phase = i % 1000;
    r.nominal();
    if (phase == 10) r.sup.request(SafetyState::kZeroForce);
    if (phase == 20) r.sup.request(SafetyState::kAssist);
    if (phase == 500) r.f.joints[0].velocity_rad_s = 50.0;  // fault
    if (phase == 600) r.f.status = status::kEstop;          // while latched
    if (phase == 700) r.sup.reset();                        // sane again
    if (phase == 800) r.sup.request(SafetyState::kZeroForce);
    if (phase == 900) r.sup.request(SafetyState::kIdle);         // graceful ramp
    if (phase == 950) r.sup.trip(FaultReason::kPolicyRejected);  // latches in IDLE too
    if (phase == 960) r.sup.reset();
    if (phase % 250 == 0) r.in.hal_status = status::kOverrun;  // within budget
    const double tau = (phase > 20 && phase < 500) ? 2.0 : 0.0;
    const SafetyState s = r.step(tau);
    faults += (s == SafetyState::kFault || s == SafetyState::kSafeStop) ? 1 : 0;
    assists += (s == SafetyState::kAssist) ? 1 : 0;
    (void)r.sup.reason_name();
  }
  exo::alloc_guard::disarm();
  EXPECT_EQ(exo::alloc_guard::count(), 0u) << "first size " << exo::alloc_guard::first_size();
  // The loop really went through the states (otherwise the test proves little).
  EXPECT_GT(faults, 1000u);
  EXPECT_GT(assists, 10000u);
}

}  // namespace
}  // namespace exo::core::test
