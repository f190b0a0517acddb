// Wake-up latency statistics as cyclictest measures them.
//
// latency = actual wake-up − planned wake-up, binned in 1 µs bins (truncated, as cyclictest's
// calcdiff does) up to kBins µs (= cyclictest -h20000); longer samples go to one overflow bin
// and still set max. record() is RT-safe: the bins are allocated once at construction. The
// percentiles are computed off the RT thread from the histogram by nearest rank, the same way
// for our executive and for a parsed cyclictest histogram, so the two are comparable.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace exo::core {

struct JitterSummary {
  double min_us = 0, p50_us = 0, p99_us = 0, p999_us = 0, max_us = 0, mean_us = 0;
  std::uint64_t samples = 0;
  std::uint64_t overflows = 0;  // samples beyond the histogram range
};

class JitterStats {
 public:
  static constexpr std::size_t kBins = 20000;  // 1 µs bins: 0 .. 19 999 µs

  JitterStats();

  // RT-safe. Negative values (impossible on a real clock) count as 0.
  void record(std::int64_t latency_ns) noexcept;
  // Adds `count` samples of `us` µs (histogram import, e.g. from cyclictest); `us` >= kBins
  // goes to the overflow bin.
  void add_bin(std::uint64_t us, std::uint64_t count) noexcept;
  // Sets the exact extremes when importing (cyclictest reports them separately).
  void set_extremes_us(double min_us, double max_us) noexcept;
  void merge(const JitterStats& other) noexcept;
  void reset() noexcept;

  std::uint64_t samples() const noexcept { return samples_; }
  std::uint64_t overflows() const noexcept { return overflow_; }
  double min_us() const noexcept;
  double max_us() const noexcept;
  double mean_us() const noexcept;
  // Nearest-rank percentile, q in (0, 1]; in the overflow region the result is max_us().
  double percentile_us(double q) const noexcept;
  // Samples with latency >= us (e.g. >= one period: a whole period missed).
  std::uint64_t count_at_least_us(std::uint64_t us) const noexcept;
  const std::vector<std::uint32_t>& bins() const noexcept { return bins_; }

  JitterSummary summary() const;
  // One JSON object: {"min_us":..,"p50_us":..,"p99_us":..,"p999_us":..,"max_us":..,"samples":..}
  std::string json_fields() const;
  // cyclictest-like one-liner, e.g. "min 9 p50 40 p99 225 p99.9 2101 max 5160 us (60000 samples)".
  std::string line() const;

 private:
  std::vector<std::uint32_t> bins_;
  std::uint64_t overflow_ = 0;
  std::uint64_t samples_ = 0;
  std::int64_t min_ns_ = 0;
  std::int64_t max_ns_ = 0;
  double sum_ns_ = 0;
};

}  // namespace exo::core
