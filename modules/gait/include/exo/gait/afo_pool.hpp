// Adaptive-frequency-oscillator pool for one periodic joint signal (knee angle).
//
// Ronsse et al. 2011 / Petric et al. 2011 structure: one shared fundamental frequency omega, a
// Fourier series locked to i*omega whose coefficients are learned online, the prediction error
// F = theta - theta_hat driving phase and frequency:
//   theta_hat = a_0 + sum_i (a_i cos(i phi) + b_i sin(i phi)),  F = theta - theta_hat
//   phi'   = omega (1 - k_phase F sin(phi)/rho),   rho = max(|(a_1,b_1)|, amp_floor)
//   omega' = -k_freq omega^2 F sin(phi)/rho        (after warmup_cycles)
//   a_i'   = k_amp omega F cos(i phi), b_i' = k_amp omega F sin(i phi), a_0' = k_offset omega F
// plus a period measurement at each upward mid-level crossing of theta (omega <- omega +
// k_period (2 pi / T - omega)), which pulls a wrong prior in within two cycles. Forward Euler,
// one step per tick; see docs/gait.md for the choices and the measured convergence.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "exo/gait/afo_params.hpp"

namespace exo::gait {

class AfoPool {
 public:
  explicit AfoPool(const AfoParams& p);

  // Start (or restart) with frequency omega0; the offset is taken from the next sample.
  void reset(double omega0_rad_s) noexcept;
  void step(double theta_rad) noexcept;

  double omega_rad_s() const noexcept { return omega_; }
  double frequency_hz() const noexcept;
  // Half peak-to-peak of theta_hat over the last completed oscillator cycle (before the first
  // wrap: the magnitude of the fundamental).
  double amplitude() const noexcept;
  double offset() const noexcept { return a0_; }
  double phase() const noexcept { return phi_; }  // [0, 2 pi), continuous, monotone
  bool cycle_wrapped() const noexcept { return wrapped_; }
  bool locked() const noexcept { return locked_; }
  double estimate() const noexcept { return theta_hat_; }  // theta_hat of the last step
  std::uint64_t cycles() const noexcept { return cycles_; }
  const AfoParams& params() const noexcept { return p_; }

 private:
  AfoParams p_;
  std::size_t h_;
  double omega_min_, omega_max_;
  double phi_ = 0.0, omega_ = 0.0, a0_ = 0.0;
  std::array<double, kMaxHarmonics + 1> a_{}, b_{};
  double theta_hat_ = 0.0;
  bool first_ = true, wrapped_ = false, locked_ = false;
  std::uint64_t cycles_ = 0;
  // amplitude read-out
  double cyc_max_ = 0.0, cyc_min_ = 0.0, amp_ = 0.0, mid_ = 0.0;
  bool have_amp_ = false;
  // lock gate
  double prev_f_ = 0.0, prev_a_ = 0.0;
  std::size_t stable_ = 0;
  double t_since_wrap_ = 0.0;
  // period measurement
  double in_max_ = 0.0, in_min_ = 0.0, t_ = 0.0, t_cross_ = 0.0;
  bool armed_ = false, have_cross_ = false;
};

}  // namespace exo::gait
