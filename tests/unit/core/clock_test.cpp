#include <gtest/gtest.h>
#include <time.h>

#include <cstdint>

#include "exo/core/monotonic_clock.hpp"
#include "exo/core/virtual_clock.hpp"

namespace {
using exo::core::MonotonicClock;
using exo::core::VirtualClock;

std::int64_t raw_monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

TEST(VirtualClock, SleepJumpsToDeadlineAndNeverGoesBack) {
  VirtualClock c(5);
  EXPECT_TRUE(c.is_virtual());
  EXPECT_EQ(c.now_ns(), 5);
  c.sleep_until(1'000'000);
  EXPECT_EQ(c.now_ns(), 1'000'000);
  c.sleep_until(10);  // in the past: no change
  EXPECT_EQ(c.now_ns(), 1'000'000);
  c.advance_ns(1'500'000);
  EXPECT_EQ(c.now_ns(), 2'500'000);
  c.set_ns(0);
  EXPECT_EQ(c.now_ns(), 0);
}

TEST(MonotonicClock, ReadsClockMonotonicAndSleepsToAbsoluteDeadline) {
  MonotonicClock c;
  EXPECT_FALSE(c.is_virtual());
  const std::int64_t a = raw_monotonic_ns();
  const std::int64_t t = c.now_ns();
  const std::int64_t b = raw_monotonic_ns();
  EXPECT_LE(a, t);
  EXPECT_LE(t, b);
  // Absolute deadline: wakes at or after it (no upper bound asserted: the VM may pause).
  const std::int64_t deadline = c.now_ns() + 2'000'000;
  c.sleep_until(deadline);
  EXPECT_GE(raw_monotonic_ns(), deadline);
  // A deadline in the past returns at once.
  const std::int64_t before = raw_monotonic_ns();
  c.sleep_until(before - 1'000'000'000);
  EXPECT_LT(raw_monotonic_ns() - before, 500'000'000);
}

}  // namespace
