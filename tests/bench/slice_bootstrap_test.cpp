// The slice bootstrap of exo_bench_jitter against cases whose answer is known.
#include "slice_bootstrap.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <random>
#include <vector>

namespace {
using exo::bench::bootstrap_ratio;
using exo::bench::RatioInterval;
using exo::bench::sparse;
using exo::bench::SparseHist;
using exo::core::JitterStats;

// A slice of `n` wake-ups shaped like this VM's: a body near `base` µs with a 0.5 % shoulder at
// twice that, and with probability 0.1 a slice-long burst in which 2 % of the samples are 3-6x
// slower (host noise is correlated within a slice). `scale` stretches every sample (a side that
// is truly slower).
SparseHist synthetic_slice(std::mt19937_64& rng, int n, double base, double scale) {
  std::normal_distribution<double> body(base, 0.1 * base);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const bool burst = u(rng) < 0.1;
  JitterStats s;
  for (int i = 0; i < n; ++i) {
    double us = std::max(1.0, body(rng));
    if (burst && u(rng) < 0.02) {
      us *= 3.0 + 3.0 * u(rng);
    } else if (u(rng) < 0.005) {
      us *= 2.0;
    }
    s.record(static_cast<std::int64_t>(scale * us * 1000.0));
  }
  return sparse(s);
}

// `pairs` interleaved pairs whose two slices share the host's state of the moment: the same body
// level, drawn from [lo, hi] µs (lo == hi: no drift). Side a is stretched by `scale`.
void synthetic_pairs(std::mt19937_64& rng, int pairs, double lo, double hi, double scale,
                     std::vector<SparseHist>& a, std::vector<SparseHist>& b) {
  std::uniform_real_distribution<double> level(lo, hi);
  a.clear();
  b.clear();
  for (int k = 0; k < pairs; ++k) {
    const double base = lo == hi ? lo : level(rng);
    a.push_back(synthetic_slice(rng, 500, base, scale));
    b.push_back(synthetic_slice(rng, 500, base, 1.0));
  }
}

struct Calibration {
  double coverage = 0, mean_width = 0;
};

// 120 runs of 20 pairs from one process on both sides: how often the 90 % interval of the p99
// ratio contains the truth (1), and how wide it is.
Calibration calibrate(std::mt19937_64& rng, double lo, double hi) {
  const int trials = 120;
  Calibration c;
  std::vector<SparseHist> a, b;
  for (int t = 0; t < trials; ++t) {
    synthetic_pairs(rng, 20, lo, hi, 1.0, a, b);
    const RatioInterval ci = bootstrap_ratio(a, b, 0.99, 0.9, 400, static_cast<std::uint64_t>(t));
    if (ci.lo <= 1.0 && 1.0 <= ci.hi) c.coverage += 1.0 / trials;
    c.mean_width += (ci.hi - ci.lo) / trials;
  }
  return c;
}

TEST(SliceBootstrap, IdenticalSlicesGiveTheExactRatioAndNoSpread) {
  JitterStats a, b;
  for (int i = 0; i < 500; ++i) {
    a.record(40'000);
    b.record(20'000);
  }
  const std::vector<SparseHist> sa(10, sparse(a)), sb(10, sparse(b));
  const RatioInterval ci = bootstrap_ratio(sa, sb, 0.99, 0.9, 200);
  EXPECT_DOUBLE_EQ(ci.lo, 2.0);
  EXPECT_DOUBLE_EQ(ci.hi, 2.0);
}

TEST(SliceBootstrap, SparseKeepsEveryBinAndTheOverflow) {
  JitterStats s;
  s.record(12'400);      // bin 12
  s.record(12'900);      // bin 12
  s.record(25'000'000);  // 25 ms: overflow
  const SparseHist h = sparse(s);
  ASSERT_EQ(h.size(), 2u);
  EXPECT_EQ(h[0].first, 12u);
  EXPECT_EQ(h[0].second, 2u);
  EXPECT_EQ(h[1].first, static_cast<std::uint32_t>(JitterStats::kBins));
  EXPECT_EQ(h[1].second, 1u);
}

TEST(SliceBootstrap, UnequalSidesGiveNoInterval) {
  JitterStats s;
  s.record(30'000);
  const RatioInterval ci = bootstrap_ratio({sparse(s)}, {sparse(s), sparse(s)}, 0.99);
  EXPECT_EQ(ci.lo, 0.0);
  EXPECT_EQ(ci.hi, 0.0);
}

// Calibration: when both sides come from the same process, the 90 % interval must contain 1 in
// at least about 90 % of runs; a narrower one would call chance a difference. With a host state
// that drifts 3x over the run, shared by the two slices of a pair, the paired resampling keeps the
// coverage and the drift does not widen the interval: it cancels in the ratio, as it does in
// the measured one.
TEST(SliceBootstrap, NinetyPercentIntervalCoversTheTruthAlsoUnderDrift) {
  std::mt19937_64 rng(7);
  const Calibration still = calibrate(rng, 30.0, 30.0);
  const Calibration drift = calibrate(rng, 20.0, 60.0);
  // The figures docs/executive.md quotes (0.98 and 0.98 coverage) are printed here.
  std::printf("coverage %.3f (mean width %.3f) without drift, %.3f (%.3f) with drift\n",
              still.coverage, still.mean_width, drift.coverage, drift.mean_width);
  // Measured: 0.98 and 0.98. The interval is conservative: with 1 µs bins the two p99s often
  // fall in the same bin, and the ratio is then exactly 1. 0.85 is 2 sd below the nominal 0.9
  // for 120 runs; an interval that shrank to the point estimate would cover far less.
  EXPECT_GE(still.coverage, 0.85);
  EXPECT_GE(drift.coverage, 0.85);
  EXPECT_LT(drift.mean_width, 1.5 * still.mean_width)
      << drift.mean_width << " with drift, " << still.mean_width << " without";
}

// Power: a side that is truly 1.6x slower is told apart from the 1.2 limit with 60 pairs, and
// an equal one is not called "missed".
TEST(SliceBootstrap, TellsATrulySlowerSideFromAnEqualOne) {
  std::mt19937_64 rng(11);
  std::vector<SparseHist> slow, ref_a, same, ref_b;
  synthetic_pairs(rng, 60, 30.0, 30.0, 1.6, slow, ref_a);
  synthetic_pairs(rng, 60, 30.0, 30.0, 1.0, same, ref_b);
  const RatioInterval s = bootstrap_ratio(slow, ref_a, 0.99);
  const RatioInterval e = bootstrap_ratio(same, ref_b, 0.99);
  EXPECT_GT(s.lo, 1.2) << s.lo << " .. " << s.hi;
  EXPECT_STREQ(exo::bench::verdict(s, 1.2), "missed");
  EXPECT_LE(e.lo, 1.0) << e.lo << " .. " << e.hi;
  EXPECT_GE(e.hi, 1.0) << e.lo << " .. " << e.hi;
  EXPECT_STRNE(exo::bench::verdict(e, 1.2), "missed");
}

TEST(SliceBootstrap, VerdictReadsTheIntervalAgainstTheLimit) {
  EXPECT_STREQ(exo::bench::verdict({0.8, 1.1}, 1.2), "met");
  EXPECT_STREQ(exo::bench::verdict({1.21, 1.5}, 1.2), "missed");
  EXPECT_STREQ(exo::bench::verdict({0.9, 1.3}, 1.2), "undecided");
  EXPECT_STREQ(exo::bench::verdict({}, 1.2), "undecided");  // no interval: nothing decided
}

}  // namespace
