#include "exo/core/spsc_ring.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <memory>
#include <thread>

namespace {
using exo::core::SpscRing;

TEST(SpscRing, FifoOrderFullAndEmptyAcrossWrapAround) {
  SpscRing<int, 4> r;
  int v = -1;
  EXPECT_FALSE(r.try_pop(v));
  EXPECT_EQ(v, -1);  // untouched when empty
  int next_in = 0, next_out = 0;
  // Many laps around the 4-slot ring with varying fill levels.
  for (int lap = 0; lap < 50; ++lap) {
    const int fill = 1 + lap % 4;
    for (int i = 0; i < fill; ++i) ASSERT_TRUE(r.try_push(next_in++));
    if (fill == 4) {
      EXPECT_FALSE(r.try_push(999));  // full: refused, ring unchanged
    }
    EXPECT_EQ(r.size(), static_cast<std::size_t>(fill));
    for (int i = 0; i < fill; ++i) {
      ASSERT_TRUE(r.try_pop(v));
      EXPECT_EQ(v, next_out++);
    }
    EXPECT_TRUE(r.empty());
  }
}

// A message whose fields must stay consistent: a torn or reordered slot breaks the check.
struct Msg {
  std::uint64_t seq;
  std::uint64_t neg;
  double half;
};

TEST(SpscRing, TwoThreadsDeliverEveryMessageOnceInOrder) {
  constexpr std::uint64_t kCount = 500'000;
  auto ring = std::make_unique<SpscRing<Msg, 1024>>();
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kCount;) {
      if (ring->try_push(Msg{i, ~i, static_cast<double>(i) * 0.5})) ++i;
    }
  });
  std::uint64_t expected = 0, bad = 0;
  Msg m{};
  while (expected < kCount) {
    if (!ring->try_pop(m)) continue;
    if (m.seq != expected || m.neg != ~expected || m.half != static_cast<double>(expected) * 0.5) {
      ++bad;
    }
    ++expected;
  }
  producer.join();
  EXPECT_EQ(bad, 0u);
  EXPECT_FALSE(ring->try_pop(m));
}

}  // namespace
