#include "exo/core/jitter_stats.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

namespace {
using exo::core::JitterStats;

// Independent reference: sort the truncated µs values and take the nearest rank.
double nearest_rank(std::vector<std::int64_t> us, double q) {
  std::sort(us.begin(), us.end());
  const auto n = static_cast<double>(us.size());
  const auto rank = static_cast<std::size_t>(std::max(1.0, std::ceil(q * n)));
  return static_cast<double>(us[rank - 1]);
}

TEST(JitterStats, PercentilesMatchSortedNearestRank) {
  std::mt19937_64 rng(42);
  std::lognormal_distribution<double> lat(std::log(40e3), 0.8);  // ~cyclictest shape, ns
  JitterStats js;
  std::vector<std::int64_t> us;
  double sum = 0;
  std::int64_t mn = INT64_MAX, mx = 0;
  for (int i = 0; i < 100000; ++i) {
    const auto ns = static_cast<std::int64_t>(lat(rng));
    js.record(ns);
    us.push_back(ns / 1000);
    sum += static_cast<double>(ns);
    mn = std::min(mn, ns);
    mx = std::max(mx, ns);
  }
  for (double q : {0.5, 0.9, 0.99, 0.999}) {
    EXPECT_EQ(js.percentile_us(q), nearest_rank(us, q)) << "q=" << q;
  }
  EXPECT_EQ(js.samples(), 100000u);
  EXPECT_DOUBLE_EQ(js.min_us(), static_cast<double>(mn) / 1000.0);
  EXPECT_DOUBLE_EQ(js.max_us(), static_cast<double>(mx) / 1000.0);
  EXPECT_NEAR(js.mean_us(), sum / 100000.0 / 1000.0, 1e-9);
}

TEST(JitterStats, OverflowGoesToMaxAndCountsAsLate) {
  JitterStats js;
  for (int i = 0; i < 98; ++i) js.record(10'000);  // 10 µs
  js.record(1'500'000);                            // 1.5 ms: a missed period
  js.record(50'000'000);                           // 50 ms: beyond the 20 ms histogram
  EXPECT_EQ(js.overflows(), 1u);
  EXPECT_EQ(js.percentile_us(0.5), 10.0);
  EXPECT_EQ(js.percentile_us(0.99), 1500.0);
  EXPECT_EQ(js.percentile_us(1.0), 50000.0);  // overflow region reports the exact max
  EXPECT_EQ(js.count_at_least_us(1000), 2u);
}

TEST(JitterStats, ImportedHistogramEqualsRecordedSamples) {
  JitterStats a, b;
  for (int us = 0; us < 300; ++us) {
    for (int k = 0; k < us % 7; ++k) a.record(static_cast<std::int64_t>(us) * 1000);
    b.add_bin(static_cast<std::uint64_t>(us), static_cast<std::uint64_t>(us % 7));
  }
  EXPECT_EQ(a.samples(), b.samples());
  for (double q : {0.5, 0.99, 0.999}) EXPECT_EQ(a.percentile_us(q), b.percentile_us(q));
  EXPECT_EQ(a.min_us(), b.min_us());
  EXPECT_EQ(a.max_us(), b.max_us());
  JitterStats m;
  m.merge(a);
  m.merge(b);
  EXPECT_EQ(m.samples(), 2 * a.samples());
  EXPECT_EQ(m.percentile_us(0.5), a.percentile_us(0.5));
}

TEST(JitterStats, NegativeLatencyCountsAsZeroAndEmptyIsZero) {
  JitterStats js;
  EXPECT_EQ(js.percentile_us(0.5), 0.0);
  js.record(-5);
  EXPECT_EQ(js.min_us(), 0.0);
  EXPECT_EQ(js.samples(), 1u);
}

}  // namespace
