#include "exo/gait/phase_anchor.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace exo::gait {

namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;

struct Harmonic {
  double a, b;  // y ≈ a cos(k u) + b sin(k u)
};

Harmonic harmonic(std::span<const double> y, std::size_t k) {
  const auto n = static_cast<double>(y.size());
  double a = 0.0, b = 0.0;
  for (std::size_t i = 0; i < y.size(); ++i) {
    const double u = kTwoPi * static_cast<double>(i * k) / n;
    a += y[i] * std::cos(u);
    b += y[i] * std::sin(u);
  }
  return {2.0 * a / n, 2.0 * b / n};
}
}  // namespace

double fundamental_minimum_phase(std::span<const double> cycle) {
  if (cycle.size() < 4) throw std::invalid_argument("anchor: a cycle needs at least 4 samples");
  const Harmonic h = harmonic(cycle, 1);
  // a cos u + b sin u = R cos(u − ψ), ψ = atan2(b, a): minimum at u = ψ + π.
  double u = std::atan2(h.b, h.a) + std::numbers::pi;
  u = std::fmod(u, kTwoPi);
  return u < 0.0 ? u + kTwoPi : u;
}

std::vector<double> anchor_to_fundamental(std::span<const double> cycle) {
  const double u0 = fundamental_minimum_phase(cycle);
  const std::size_t n = cycle.size();
  const std::size_t kmax = (n - 1) / 2;  // below Nyquist; an even-n Nyquist term is dropped
  std::vector<Harmonic> h(kmax + 1);
  double mean = 0.0;
  for (double v : cycle) mean += v;
  mean /= static_cast<double>(n);
  for (std::size_t k = 1; k <= kmax; ++k) h[k] = harmonic(cycle, k);
  std::vector<double> out(n);
  for (std::size_t j = 0; j < n; ++j) {
    const double u = kTwoPi * static_cast<double>(j) / static_cast<double>(n) + u0;
    double y = mean;
    for (std::size_t k = 1; k <= kmax; ++k) {
      const double ku = static_cast<double>(k) * u;
      y += h[k].a * std::cos(ku) + h[k].b * std::sin(ku);
    }
    out[j] = y;
  }
  return out;
}

}  // namespace exo::gait
