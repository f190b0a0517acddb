#include "exo/core/triple_buffer.hpp"

#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <thread>

namespace {
using exo::core::TripleBuffer;

TEST(TripleBuffer, ReaderSeesInitialThenLatestPublished) {
  TripleBuffer<int> tb(7);
  EXPECT_FALSE(tb.fresh());
  EXPECT_EQ(tb.acquire(), 7);
  tb.publish(1);
  tb.publish(2);
  tb.publish(3);  // intermediate values are overwritten: latest wins
  EXPECT_TRUE(tb.fresh());
  EXPECT_EQ(tb.acquire(), 3);
  EXPECT_FALSE(tb.update());  // nothing new
  EXPECT_EQ(tb.read(), 3);
  tb.write_slot() = 4;  // in-place write, invisible until publish
  EXPECT_EQ(tb.acquire(), 3);
  tb.publish();
  EXPECT_EQ(tb.acquire(), 4);
}

// 16 words that must all carry the same sequence number; a torn read would mix two.
struct Snapshot {
  std::array<std::uint64_t, 16> w{};
};

TEST(TripleBuffer, TwoThreadsNeverTearAndSequenceNeverGoesBack) {
  constexpr std::uint64_t kWrites = 1'000'000;
  TripleBuffer<Snapshot> tb;
  std::atomic<bool> done{false};
  std::thread writer([&] {
    for (std::uint64_t s = 1; s <= kWrites; ++s) {
      Snapshot& slot = tb.write_slot();
      for (auto& x : slot.w) x = s;
      tb.publish();
    }
    done.store(true, std::memory_order_release);
  });
  std::uint64_t last = 0, torn = 0, backwards = 0, reads = 0;
  for (;;) {
    const bool finished = done.load(std::memory_order_acquire);
    const Snapshot& s = tb.acquire();
    ++reads;
    for (auto x : s.w) torn += (x != s.w[0]) ? 1u : 0u;
    if (s.w[0] < last) ++backwards;
    last = s.w[0];
    if (finished) break;  // this acquire happened after the last publish
  }
  writer.join();
  EXPECT_EQ(torn, 0u);
  EXPECT_EQ(backwards, 0u);
  EXPECT_EQ(last, kWrites);  // the final value is always delivered
  EXPECT_GT(reads, 1u);
}

}  // namespace
