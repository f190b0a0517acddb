#include "exo/control/low_pass.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace exo::control {

LowPass2::LowPass2(double cutoff_hz, double dt_s) {
  if (!(dt_s > 0.0) || !(cutoff_hz > 0.0) || !(cutoff_hz < 0.5 / dt_s)) {
    throw std::invalid_argument("LowPass2: need dt_s > 0 and 0 < cutoff_hz (" +
                                std::to_string(cutoff_hz) + ") < Nyquist (" +
                                std::to_string(0.5 / dt_s) + " Hz)");
  }
  const double k = std::tan(std::numbers::pi * cutoff_hz * dt_s);  // pre-warped analog cutoff
  const double q = std::numbers::sqrt2;
  const double norm = 1.0 / (1.0 + q * k + k * k);
  b0_ = k * k * norm;
  b1_ = 2.0 * b0_;
  b2_ = b0_;
  a1_ = 2.0 * (k * k - 1.0) * norm;
  a2_ = (1.0 - q * k + k * k) * norm;
  reset(0.0);
}

void LowPass2::reset(double value) noexcept {
  z2_ = (b2_ - a2_) * value;
  z1_ = (b1_ - a1_) * value + z2_;
}

}  // namespace exo::control
