#include <gtest/gtest.h>

#include "exo/hal/cia402.hpp"

using namespace exo::hal::cia402;

// Statusword values as an EPOS4 reports them (remote bit 9 set), CiA 402 Table 30.
TEST(Cia402, DecodesStatuswords) {
  EXPECT_EQ(decode(0x0000), State::kNotReadyToSwitchOn);
  EXPECT_EQ(decode(0x0240), State::kSwitchOnDisabled);
  EXPECT_EQ(decode(0x0221), State::kReadyToSwitchOn);
  EXPECT_EQ(decode(0x0233), State::kSwitchedOn);
  EXPECT_EQ(decode(0x0237), State::kOperationEnabled);
  EXPECT_EQ(decode(0x0217), State::kQuickStopActive);
  EXPECT_EQ(decode(0x021F), State::kFaultReactionActive);
  EXPECT_EQ(decode(0x0208), State::kFault);
  for (int s = 0; s <= 7; ++s)
    EXPECT_EQ(decode(sw::encode(static_cast<State>(s))), static_cast<State>(s));
}

TEST(Cia402, MasterWalksToOperationEnabled) {
  Master m;
  m.configure(100'000'000);
  m.set_target(Master::Target::kEnabled, 0);
  EXPECT_EQ(m.step(0x0240, 0), cw::kShutdown);
  EXPECT_EQ(m.step(0x0221, 1), cw::kSwitchOn);
  EXPECT_EQ(m.step(0x0233, 2), cw::kEnableOperation);
  EXPECT_EQ(m.step(0x0237, 3), cw::kEnableOperation);
  EXPECT_TRUE(m.settled());
  m.set_target(Master::Target::kDisabled, 4);
  EXPECT_EQ(m.step(0x0237, 4), cw::kDisableVoltage);
}

TEST(Cia402, FaultResetIsARisingEdge) {
  Master m;
  m.set_target(Master::Target::kEnabled, 0);
  EXPECT_EQ(m.step(0x0208, 0), cw::kDisableVoltage);  // no reset requested: stay
  EXPECT_TRUE(m.settled());
  m.request_fault_reset();
  EXPECT_EQ(m.step(0x0208, 1), cw::kDisableVoltage);  // low ...
  EXPECT_EQ(m.step(0x0208, 2), cw::kFaultReset);      // ... then high
  EXPECT_EQ(m.step(0x0208, 3), cw::kFaultReset);      // held until the drive leaves Fault
  EXPECT_EQ(m.step(0x0240, 4), cw::kShutdown);
  EXPECT_EQ(m.step(0x0208, 5), cw::kDisableVoltage);  // one reset per request
}

TEST(Cia402, EveryTransitionHasATimeout) {
  Master m;
  m.configure(50'000'000);
  m.set_target(Master::Target::kEnabled, 0);
  for (std::int64_t t = 0; t <= 50'000'000; t += 1'000'000) (void)m.step(0x0221, t);
  EXPECT_FALSE(m.timed_out());
  (void)m.step(0x0221, 51'000'000);
  EXPECT_TRUE(m.timed_out());
  EXPECT_EQ(m.stuck_in(), State::kReadyToSwitchOn);
}
