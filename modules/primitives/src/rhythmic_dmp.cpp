#include "exo/primitives/rhythmic_dmp.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

namespace exo::primitives {
namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kLwrEps = 1e-10;  // pydmps regulariser of the LWR denominator
constexpr double kSkipExponent = -40.0;
}  // namespace

RhythmicDmp::RhythmicDmp(const DmpParams& p) : p_(p), n_(p.n_basis), h_(0.0) {
  p_.validate();
  h_ = p_.width * static_cast<double>(n_);
  for (std::size_t i = 0; i < n_; ++i) {
    const double c = kTwoPi * static_cast<double>(i) / static_cast<double>(n_);
    cos_c_[i] = std::cos(c);
    sin_c_[i] = std::sin(c);
  }
}

double RhythmicDmp::forcing(const DmpPolicy& policy, double phase_rad) const noexcept {
  // cos(phi - c_i) = cos(phi) cos(c_i) + sin(phi) sin(c_i): one sin/cos per tick, N exp.
  const double cp = std::cos(phase_rad);
  const double sp = std::sin(phase_rad);
  double num = 0.0;
  double den = 0.0;
  for (std::size_t i = 0; i < n_; ++i) {
    const double x = h_ * (cp * cos_c_[i] + sp * sin_c_[i] - 1.0);
    // The nearest centre has x >= h (cos(pi/N) - 1), i.e. psi >~ 0.5 for the defaults;
    // terms below e^-40 = 4e-18 are under one ulp of den and are skipped (saves most exp calls).
    if (x < kSkipExponent) continue;
    const double psi = std::exp(x);
    num += psi * policy.w[i];
    den += psi;
  }
  return den > 0.0 ? num / den : 0.0;  // den >= exp(0)-ish term of the nearest centre > 0
}

DmpPolicy RhythmicDmp::fit(std::span<const double> cycle_rad) const {
  const std::size_t n = cycle_rad.size();
  if (n < 2 * n_) {
    throw std::invalid_argument("RhythmicDmp::fit: " + std::to_string(n) +
                                " samples, need at least 2 * n_basis = " + std::to_string(2 * n_));
  }
  for (double v : cycle_rad) {
    if (!std::isfinite(v)) throw std::invalid_argument("RhythmicDmp::fit: non-finite sample");
  }
  // Spectral derivatives in phase: y = A0/2 + sum_k A_k cos(k phi) + B_k sin(k phi).
  std::vector<double> ct(n), st(n);
  for (std::size_t m = 0; m < n; ++m) {
    const double a = kTwoPi * static_cast<double>(m) / static_cast<double>(n);
    ct[m] = std::cos(a);
    st[m] = std::sin(a);
  }
  std::vector<double> d1(n, 0.0), d2(n, 0.0);
  const std::size_t kmax = (n - 1) / 2;
  const double inv_n = 1.0 / static_cast<double>(n);
  for (std::size_t k = 1; k <= kmax; ++k) {
    double ak = 0.0;
    double bk = 0.0;
    for (std::size_t j = 0; j < n; ++j) {
      const std::size_t m = (j * k) % n;
      ak += cycle_rad[j] * ct[m];
      bk += cycle_rad[j] * st[m];
    }
    ak *= 2.0 * inv_n;
    bk *= 2.0 * inv_n;
    const double kd = static_cast<double>(k);
    for (std::size_t j = 0; j < n; ++j) {
      const std::size_t m = (j * k) % n;
      d1[j] += kd * (bk * ct[m] - ak * st[m]);
      d2[j] -= kd * kd * (ak * ct[m] + bk * st[m]);
    }
  }
  if (n % 2 == 0) {  // Nyquist term: zero slope on the grid, curvature -(n/2)^2 * term
    double an = 0.0;
    for (std::size_t j = 0; j < n; ++j) an += (j % 2 == 0 ? 1.0 : -1.0) * cycle_rad[j];
    an *= inv_n;
    const double kn = static_cast<double>(n / 2);
    for (std::size_t j = 0; j < n; ++j) d2[j] -= kn * kn * an * (j % 2 == 0 ? 1.0 : -1.0);
  }
  const auto [mn, mx] = std::minmax_element(cycle_rad.begin(), cycle_rad.end());
  DmpPolicy pol;
  pol.goal = 0.5 * (*mn + *mx);
  pol.amplitude = 1.0;
  // Phase-domain target (tau = 1/Omega cancels): f = y'' - alpha_z (beta_z (g - y) - y').
  // Batch LWR, one weighted mean per basis: w_i = sum psi_i f / (sum psi_i + eps).
  std::array<double, kMaxBasis> num{};
  std::array<double, kMaxBasis> den{};
  for (std::size_t j = 0; j < n; ++j) {
    const double f = d2[j] - p_.alpha_z * (p_.beta_z * (pol.goal - cycle_rad[j]) - d1[j]);
    for (std::size_t i = 0; i < n_; ++i) {
      const double psi = std::exp(h_ * (ct[j] * cos_c_[i] + st[j] * sin_c_[i] - 1.0));
      num[i] += psi * f;
      den[i] += psi;
    }
  }
  for (std::size_t i = 0; i < n_; ++i) pol.w[i] = num[i] / (den[i] + kLwrEps);
  return pol;
}

void RhythmicDmp::rollout(const DmpPolicy& policy, double omega_rad_s, std::span<double> y_out,
                          std::span<double> yd_out) const {
  const std::size_t n = y_out.size();
  if (n == 0) return;
  // Fine phase step (>= 4096 steps per cycle) and enough cycles for the transient
  // (decay exp(-pi alpha_z) per cycle) to fall below 1e-13.
  const std::size_t sub = std::max<std::size_t>(1, (4096 + n - 1) / n);
  const double dphi = kTwoPi / static_cast<double>(n * sub);
  const auto warm = static_cast<std::size_t>(
      std::clamp(std::ceil(30.0 / (std::numbers::pi * p_.alpha_z)) + 1.0, 2.0, 400.0));
  double y = policy.goal;
  double z = 0.0;
  for (std::size_t c = 0; c <= warm; ++c) {
    for (std::size_t j = 0; j < n; ++j) {
      if (c == warm) {
        y_out[j] = y;
        if (yd_out.size() == n) yd_out[j] = omega_rad_s * z;
      }
      for (std::size_t s = 0; s < sub; ++s) {
        const double phi = dphi * static_cast<double>(j * sub + s + 1);
        const double zp = p_.alpha_z * (p_.beta_z * (policy.goal - y) - z) +
                          policy.amplitude * forcing(policy, phi);
        z += dphi * zp;
        y += dphi * z;
      }
    }
  }
}

void RhythmicDmp::set_policy(const DmpPolicy& policy) noexcept { pol_ = policy; }

void RhythmicDmp::reset(double y0, double yd0) noexcept {
  y_ = y0;
  z_ = 0.0;
  zp_ = 0.0;
  yd0_ = yd0;
  have_phase_ = false;
}

DmpState RhythmicDmp::step(double phase_rad, double omega_rad_s) noexcept {
  double dphi = 0.0;
  if (!have_phase_) {
    // First tick after reset: convert the velocity with the current frequency (bumpless).
    z_ = omega_rad_s > 1e-9 ? yd0_ / omega_rad_s : 0.0;
    have_phase_ = true;
  } else {
    dphi = std::remainder(phase_rad - prev_phase_, kTwoPi);  // (-pi, pi]
    if (dphi < 0.0) dphi = 0.0;  // the AFO phase is monotone; never integrate backwards
  }
  prev_phase_ = phase_rad;
  // Semi-implicit Euler in phase.
  zp_ =
      p_.alpha_z * (p_.beta_z * (pol_.goal - y_) - z_) + pol_.amplitude * forcing(pol_, phase_rad);
  z_ += dphi * zp_;
  y_ += dphi * z_;
  return {y_, omega_rad_s * z_, omega_rad_s * omega_rad_s * zp_};
}

}  // namespace exo::primitives
