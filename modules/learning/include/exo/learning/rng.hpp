// Seeded random numbers whose streams are identical across standard libraries.
//
// std::normal_distribution and std::uniform_real_distribution are implementation-defined, so
// results would change between libstdc++ and libc++ versions. std::mt19937_64 itself is fully
// specified by the standard; the transforms below are ours (53-bit uniform, Marsaglia polar).
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

namespace exo::learning {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) noexcept : eng_(seed) {}

  // Uniform on [0, 1) with 53 random bits.
  double uniform() noexcept { return static_cast<double>(eng_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) noexcept { return lo + (hi - lo) * uniform(); }
  // Uniform integer in [0, n) (n > 0) by rejection, so it has no modulo bias.
  std::uint64_t below(std::uint64_t n) noexcept {
    const std::uint64_t limit = UINT64_MAX - UINT64_MAX % n;
    std::uint64_t x = eng_();
    while (x >= limit) x = eng_();
    return x % n;
  }
  // Standard normal, Marsaglia polar method (caches the second value).
  double normal() noexcept {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u = 0.0, v = 0.0, s = 0.0;
    do {
      u = 2.0 * uniform() - 1.0;
      v = 2.0 * uniform() - 1.0;
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double m = std::sqrt(-2.0 * std::log(s) / s);
    spare_ = v * m;
    has_spare_ = true;
    return u * m;
  }

 private:
  std::mt19937_64 eng_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace exo::learning
