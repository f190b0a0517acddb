#include "exo/core/jitter_stats.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace exo::core {

JitterStats::JitterStats() : bins_(kBins, 0) {}

void JitterStats::record(std::int64_t latency_ns) noexcept {
  const std::int64_t ns = std::max<std::int64_t>(latency_ns, 0);
  const auto us = static_cast<std::uint64_t>(ns / 1000);
  if (us < kBins) {
    ++bins_[static_cast<std::size_t>(us)];  // < kBins, so it fits a 32-bit size_t too
  } else {
    ++overflow_;
  }
  if (samples_ == 0 || ns < min_ns_) min_ns_ = ns;
  if (samples_ == 0 || ns > max_ns_) max_ns_ = ns;
  ++samples_;
  sum_ns_ += static_cast<double>(ns);
}

void JitterStats::add_bin(std::uint64_t us, std::uint64_t count) noexcept {
  if (count == 0) return;
  if (us < kBins) {
    bins_[static_cast<std::size_t>(us)] += static_cast<std::uint32_t>(count);
  } else {
    overflow_ += count;
  }
  const auto ns = static_cast<std::int64_t>(us) * 1000;
  if (samples_ == 0 || ns < min_ns_) min_ns_ = ns;
  if (samples_ == 0 || ns > max_ns_) max_ns_ = ns;
  samples_ += count;
  sum_ns_ += static_cast<double>(ns) * static_cast<double>(count);
}

void JitterStats::set_extremes_us(double min_us, double max_us) noexcept {
  min_ns_ = static_cast<std::int64_t>(std::llround(min_us * 1000.0));
  max_ns_ = static_cast<std::int64_t>(std::llround(max_us * 1000.0));
}

void JitterStats::merge(const JitterStats& o) noexcept {
  if (o.samples_ == 0) return;
  for (std::size_t i = 0; i < kBins; ++i) bins_[i] += o.bins_[i];
  overflow_ += o.overflow_;
  min_ns_ = samples_ == 0 ? o.min_ns_ : std::min(min_ns_, o.min_ns_);
  max_ns_ = samples_ == 0 ? o.max_ns_ : std::max(max_ns_, o.max_ns_);
  samples_ += o.samples_;
  sum_ns_ += o.sum_ns_;
}

void JitterStats::reset() noexcept {
  std::fill(bins_.begin(), bins_.end(), 0u);
  overflow_ = samples_ = 0;
  min_ns_ = max_ns_ = 0;
  sum_ns_ = 0;
}

double JitterStats::min_us() const noexcept { return static_cast<double>(min_ns_) / 1000.0; }
double JitterStats::max_us() const noexcept { return static_cast<double>(max_ns_) / 1000.0; }
double JitterStats::mean_us() const noexcept {
  return samples_ == 0 ? 0.0 : sum_ns_ / static_cast<double>(samples_) / 1000.0;
}

double JitterStats::percentile_us(double q) const noexcept {
  if (samples_ == 0) return 0.0;
  q = std::clamp(q, 0.0, 1.0);
  // Nearest rank: the smallest value with at least ceil(q n) samples at or below it.
  auto rank = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(samples_)));
  rank = std::max<std::uint64_t>(rank, 1);
  std::uint64_t cum = 0;
  for (std::size_t i = 0; i < kBins; ++i) {
    cum += bins_[i];
    if (cum >= rank) return static_cast<double>(i);
  }
  return max_us();
}

std::uint64_t JitterStats::count_at_least_us(std::uint64_t us) const noexcept {
  std::uint64_t n = overflow_;
  const auto first = static_cast<std::size_t>(std::min<std::uint64_t>(us, kBins));
  for (std::size_t i = first; i < kBins; ++i) n += bins_[i];
  return n;
}

JitterSummary JitterStats::summary() const {
  JitterSummary s;
  s.min_us = min_us();
  s.p50_us = percentile_us(0.50);
  s.p99_us = percentile_us(0.99);
  s.p999_us = percentile_us(0.999);
  s.max_us = max_us();
  s.mean_us = mean_us();
  s.samples = samples_;
  s.overflows = overflow_;
  return s;
}

std::string JitterStats::json_fields() const {
  const JitterSummary s = summary();
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "\"min_us\":%.3f,\"p50_us\":%.1f,\"p99_us\":%.1f,\"p999_us\":%.1f,\"max_us\":%.3f,"
                "\"samples\":%llu",
                s.min_us, s.p50_us, s.p99_us, s.p999_us, s.max_us,
                static_cast<unsigned long long>(s.samples));
  return buf;
}

std::string JitterStats::line() const {
  const JitterSummary s = summary();
  char buf[200];
  std::snprintf(buf, sizeof buf,
                "min %.1f  p50 %.0f  p99 %.0f  p99.9 %.0f  max %.1f  mean %.1f us  (%llu samples)",
                s.min_us, s.p50_us, s.p99_us, s.p999_us, s.max_us, s.mean_us,
                static_cast<unsigned long long>(s.samples));
  return buf;
}

}  // namespace exo::core
