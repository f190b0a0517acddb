#include "exo/core/watchdog.hpp"

#include <gtest/gtest.h>

#include <cstdint>

namespace {
using exo::core::Watchdog;
constexpr std::int64_t kMs = 1'000'000;

// Polls every 5 ms from t0 to t1, kicking before each poll when `alive`.
void drive(Watchdog& w, std::int64_t& t, std::int64_t until, bool alive) {
  for (; t < until; t += 5 * kMs) {
    if (alive) w.kick();
    w.poll(t);
  }
}

TEST(Watchdog, HealthyHeartbeatNeverTrips) {
  Watchdog w(20 * kMs);
  std::int64_t t = 0;
  drive(w, t, 10'000 * kMs, true);
  EXPECT_FALSE(w.tripped());
  EXPECT_EQ(w.trips(), 0u);
}

TEST(Watchdog, TripsAfterTimeoutLatchesAndCountsOncePerStall) {
  Watchdog w(20 * kMs);
  std::int64_t t = 0;
  drive(w, t, 100 * kMs, true);
  const std::int64_t stall = t;
  drive(w, t, stall + 15 * kMs, false);  // 15 ms silent: not yet
  EXPECT_FALSE(w.tripped());
  drive(w, t, stall + 60 * kMs, false);
  EXPECT_TRUE(w.tripped());
  EXPECT_EQ(w.trips(), 1u);  // one stall, one trip, however long it lasts
  drive(w, t, t + 100 * kMs, true);
  EXPECT_TRUE(w.tripped());  // latched until a deliberate clear
  w.clear();
  EXPECT_FALSE(w.tripped());
  drive(w, t, t + 50 * kMs, false);
  EXPECT_EQ(w.trips(), 2u);
}

TEST(Watchdog, HoldSuppressesAndAPausedMonitorDoesNotBlame) {
  Watchdog w(20 * kMs);
  std::int64_t t = 0;
  drive(w, t, 50 * kMs, true);
  w.hold(true);
  drive(w, t, t + 200 * kMs, false);
  EXPECT_FALSE(w.tripped());
  w.hold(false);
  drive(w, t, t + 5 * kMs, true);
  // The whole VM pauses for 150 ms: the monitor's next poll comes late and sees no new beat.
  t += 150 * kMs;
  w.poll(t);
  EXPECT_FALSE(w.tripped());
  drive(w, t, t + 10 * kMs, true);
  EXPECT_FALSE(w.tripped());
}

}  // namespace
