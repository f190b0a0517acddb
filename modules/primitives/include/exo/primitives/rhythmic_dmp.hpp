// Rhythmic (periodic) dynamic movement primitive, Ijspeert et al., Neural Comput. 25 (2013).
//
// Phase-locked form: the phase phi comes from the AFO, so the transformation system is written
// in the phase domain (' = d/dphi, Omega = dphi/dt = 1/tau):
//   z' = alpha_z (beta_z (g - y) - z) + r f(phi),   y' = z,
//   f(phi) = sum_i psi_i w_i / sum_i psi_i,  psi_i = exp(h (cos(phi - c_i) - 1)).
// Time derivatives: ydot = Omega z, yddot = Omega^2 z' (for slowly varying Omega).
// The weights therefore describe the shape in phase only (frequency invariant), see docs/dmp.md.
#pragma once

#include <array>
#include <cstddef>
#include <span>

#include "exo/primitives/dmp_params.hpp"

namespace exo::primitives {

struct DmpState {
  double y, yd, ydd;  // rad, rad/s, rad/s^2
};

// The policy the learning layer works on: theta_DMP = w[0..n_basis).
// goal g is the centre of oscillation, amplitude r scales the forcing term: the steady cycle is
// y(phi) = g + r (y_demo(phi) - g_demo).
struct DmpPolicy {
  std::array<double, kMaxBasis> w{};
  double goal = 0.0;
  double amplitude = 1.0;
};

class RhythmicDmp {
 public:
  explicit RhythmicDmp(const DmpParams& p);

  std::size_t n_basis() const noexcept { return n_; }
  const DmpParams& params() const noexcept { return p_; }

  // Batch LWR fit of one cycle sampled uniformly in phase (y[i] at phi = 2 pi i / n),
  // n >= 2 n_basis. Derivatives are spectral (exact for the periodic trigonometric interpolant).
  // goal = (min + max) / 2 of the cycle, amplitude = 1. Throws std::invalid_argument.
  DmpPolicy fit(std::span<const double> cycle_rad) const;

  // Steady-state cycle of the DMP (transients integrated out) at n = y_out.size() phases
  // phi_j = 2 pi j / n; yd_out (same size, or empty) gets the velocity at omega [rad/s].
  // Offline use (allocation-free, but integrates a few cycles).
  void rollout(const DmpPolicy& policy, double omega_rad_s, std::span<double> y_out,
               std::span<double> yd_out) const;

  // Forcing term f(phi) of a policy (without r); the RT step uses the same routine.
  double forcing(const DmpPolicy& policy, double phase_rad) const noexcept;

  void set_policy(const DmpPolicy& policy) noexcept;
  const DmpPolicy& policy() const noexcept { return pol_; }
  // Bumpless start: y = y0, ydot = yd0 [rad/s]. The next step() only records the phase.
  void reset(double y0, double yd0) noexcept;
  // One tick: integrate the transformation system over the phase increment since the last call
  // (wrapped into [0, 2 pi); a backwards jump integrates nothing), return the desired state.
  DmpState step(double phase_rad, double omega_rad_s) noexcept;

 private:
  DmpParams p_;
  std::size_t n_;
  double h_;
  std::array<double, kMaxBasis> cos_c_{};
  std::array<double, kMaxBasis> sin_c_{};
  DmpPolicy pol_{};
  double y_ = 0.0;
  double z_ = 0.0;    // dy/dphi
  double zp_ = 0.0;   // dz/dphi of the last step
  double yd0_ = 0.0;  // velocity to convert at the first step after reset
  double prev_phase_ = 0.0;
  bool have_phase_ = false;
};

}  // namespace exo::primitives
