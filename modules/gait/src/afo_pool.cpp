#include "exo/gait/afo_pool.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace exo::gait {
namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;
}

AfoPool::AfoPool(const AfoParams& p)
    : p_(p), h_(p.n_harmonics), omega_min_(kTwoPi * p.f_min_hz), omega_max_(kTwoPi * p.f_max_hz) {
  p_.validate();
  reset(kTwoPi * p_.f0_hz);
}

void AfoPool::reset(double omega0_rad_s) noexcept {
  omega_ = std::clamp(omega0_rad_s, omega_min_, omega_max_);
  phi_ = 0.0;
  a0_ = 0.0;
  a_.fill(0.0);
  b_.fill(0.0);
  theta_hat_ = 0.0;
  first_ = true;
  wrapped_ = false;
  locked_ = false;
  cycles_ = 0;
  have_amp_ = false;
  amp_ = 0.0;
  stable_ = 0;
  prev_f_ = 0.0;
  prev_a_ = 0.0;
  t_since_wrap_ = 0.0;
  t_ = 0.0;
  armed_ = false;
  have_cross_ = false;
}

double AfoPool::frequency_hz() const noexcept { return omega_ / kTwoPi; }

double AfoPool::amplitude() const noexcept { return have_amp_ ? amp_ : std::hypot(a_[1], b_[1]); }

void AfoPool::step(double theta_rad) noexcept {
  const double dt = p_.dt_s;
  if (first_) {
    a0_ = theta_rad;  // start from the first sample: no offset transient in F
    in_max_ = in_min_ = theta_rad;
    cyc_max_ = cyc_min_ = theta_rad;
    first_ = false;
  }
  // Harmonic regressors by angle addition from one sin/cos.
  const double s1 = std::sin(phi_);
  const double c1 = std::cos(phi_);
  std::array<double, kMaxHarmonics + 1> ci{}, si{};
  double c = c1, s = s1, th = a0_;
  for (std::size_t i = 1; i <= h_; ++i) {
    ci[i] = c;
    si[i] = s;
    th += a_[i] * c + b_[i] * s;
    const double cn = c * c1 - s * s1;
    s = s * c1 + c * s1;
    c = cn;
  }
  theta_hat_ = th;
  const double e = theta_rad - th;
  const double rho = std::max(std::hypot(a_[1], b_[1]), p_.amp_floor_rad);
  const double g = e * si[1] / rho;

  // Phase: monotone by construction (the coupling may slow the phase down to a stop, never
  // reverse it).
  const double dphi = std::clamp(omega_ * dt * (1.0 - p_.k_phase * g), 0.0, 3.0 * omega_ * dt);
  if (cycles_ >= p_.warmup_cycles) omega_ -= dt * p_.k_freq * omega_ * omega_ * g;
  const double ga = dt * p_.k_amp * omega_ * e;
  for (std::size_t i = 1; i <= h_; ++i) {
    a_[i] += ga * ci[i];
    b_[i] += ga * si[i];
  }
  a0_ += dt * p_.k_offset * omega_ * e;

  // Period measurement at upward crossings of the mid level (hysteresis against noise and the
  // stance-flexion bump of the knee).
  t_ += dt;
  if (p_.k_period > 0.0) {
    in_max_ = std::max(in_max_, theta_rad);
    in_min_ = std::min(in_min_, theta_rad);
    const double mid = have_amp_ ? mid_ : 0.5 * (in_max_ + in_min_);
    const double half = have_amp_ ? amp_ : 0.5 * (in_max_ - in_min_);
    const double hy = p_.hysteresis * half;
    if (theta_rad < mid - hy) armed_ = true;
    if (armed_ && theta_rad > mid + hy && half > p_.amp_floor_rad * 0.1) {
      armed_ = false;
      if (have_cross_) {
        const double w_meas = kTwoPi / (t_ - t_cross_);
        if (w_meas > 0.5 * omega_ && w_meas < 2.0 * omega_) {
          omega_ += p_.k_period * (w_meas - omega_);
        }
      }
      have_cross_ = true;
      t_cross_ = t_;
    }
  }
  omega_ = std::clamp(omega_, omega_min_, omega_max_);

  cyc_max_ = std::max(cyc_max_, th);
  cyc_min_ = std::min(cyc_min_, th);
  phi_ += dphi;
  t_since_wrap_ += dt;
  wrapped_ = false;
  if (phi_ >= kTwoPi) {
    phi_ -= kTwoPi;
    if (phi_ >= kTwoPi) phi_ = 0.0;  // unreachable with the clamp above; keeps [0, 2 pi)
    wrapped_ = true;
    ++cycles_;
    amp_ = 0.5 * (cyc_max_ - cyc_min_);
    mid_ = 0.5 * (cyc_max_ + cyc_min_);
    have_amp_ = true;
    cyc_max_ = cyc_min_ = th;
    const double f = frequency_hz();
    const bool ok = prev_f_ > 0.0 && prev_a_ > 0.0 && std::abs(f - prev_f_) <= p_.lock_tol_f * f &&
                    std::abs(amp_ - prev_a_) <= p_.lock_tol_a * amp_;
    stable_ = ok ? stable_ + 1 : 0;
    locked_ = stable_ >= p_.lock_cycles;
    prev_f_ = f;
    prev_a_ = amp_;
    t_since_wrap_ = 0.0;
  } else if (t_since_wrap_ > 1.5 * kTwoPi / omega_) {
    locked_ = false;  // the phase stalled (movement stopped or lost)
    stable_ = 0;
  }
}

}  // namespace exo::gait
