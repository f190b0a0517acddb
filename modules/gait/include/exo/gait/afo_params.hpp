// Parameters of the adaptive-oscillator pool (docs/gait.md, config/gait.toml [afo]).
#pragma once

#include <cstddef>

#include "exo/core/config.hpp"

namespace exo::gait {

inline constexpr std::size_t kMaxHarmonics = 8;

// Gains are dimensionless "per radian of oscillator phase": the implemented rates are the gain
// times omega (times omega^2 for the frequency), so convergence takes the same number of
// cycles at every cadence (docs/gait.md).
struct AfoParams {
  double dt_s = 0.001;
  std::size_t n_harmonics = 6;
  double k_phase = 0.5;      // phase coupling nu_phi / omega
  double k_freq = 0.05;      // frequency coupling nu_omega / omega^2
  double k_amp = 1.0;        // Fourier-coefficient learning rate eta / omega
  double k_offset = 1.0;     // offset learning rate / omega
  double k_period = 1.0;     // weight of the measured period at each mid-level crossing (0 = off)
  double hysteresis = 0.15;  // crossing hysteresis, fraction of the half range
  double amp_floor_rad = 0.1;
  double f_min_hz = 0.05;
  double f_max_hz = 2.0;
  double f0_hz = 0.15;            // initial frequency used by reset() callers without a prior
  std::size_t warmup_cycles = 1;  // frequency coupling off during the first cycles
  double lock_tol_f = 0.03;       // |df/f| between successive cycles
  double lock_tol_a = 0.10;       // |dA/A| between successive cycles
  std::size_t lock_cycles = 2;
  void validate() const;  // throws exo::cfg::ConfigError
};

AfoParams load_afo(exo::cfg::Section& s);

}  // namespace exo::gait
