#include "exo/gait/amplitude_tracker.hpp"

#include <algorithm>
#include <cmath>

namespace exo::gait {

void AmplitudeTracker::set_limits(double lo, double hi) noexcept {
  // A NaN limit means no scaling that way.
  lo_ = std::isnan(lo) ? 1.0 : std::clamp(lo, p_.scale_min, 1.0);
  hi_ = std::isnan(hi) ? 1.0 : std::clamp(hi, 1.0, p_.scale_max);
}

double AmplitudeTracker::update(double x, double m, double freq_hz, double dt_s) noexcept {
  if (!p_.enabled) return r_ = 1.0;
  if (!std::isfinite(x) || !std::isfinite(m) || !(freq_hz > 0.0) || !(dt_s > 0.0)) return r_;
  // λ from the time constant in cycles, so the window is the same fraction of a cycle at
  // every cadence; exponential means (weights 1 − λ) keep κ in the units of x².
  const double a = -std::expm1(-dt_s * freq_hz / p_.tau_cycles);  // 1 − λ, exact for small a
  sxx_ += a * (x * x - sxx_);
  sxm_ += a * (x * m - sxm_);
  r_ = std::clamp((sxm_ + p_.prior_rad2) / (sxx_ + p_.prior_rad2), lo_, hi_);
  return r_;
}

}  // namespace exo::gait
