// Parameters of the rhythmic DMP (docs/dmp.md, config/dmp.toml [dmp]).
#pragma once

#include <cstddef>

#include "exo/core/config.hpp"

namespace exo::primitives {

// Compile-time capacity of the basis (the RT step works on fixed arrays of this size).
inline constexpr std::size_t kMaxBasis = 64;

struct DmpParams {
  std::size_t n_basis = 25;  // paper Table II
  double alpha_z = 4.0;      // paper Table II
  double beta_z = 1.0;       // paper Table II
  // von Mises concentration as a multiple of n_basis: h = width * n_basis (docs/dmp.md).
  double width = 5.0;
  double dt_s = 0.001;    // tick period (used for rollout resolution checks only)
  void validate() const;  // throws exo::cfg::ConfigError
};

DmpParams load_dmp(exo::cfg::Section& s);

}  // namespace exo::primitives
