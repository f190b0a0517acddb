#include "exo/control/gl_fractional.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace exo::control {

GlFractional::GlFractional(double order, double h_s, std::size_t window)
    : order_(order), h_(h_s), window_(window), scale_(0.0) {
  if (!(std::fabs(order) < 2.0)) {
    throw std::invalid_argument("GlFractional: order " + std::to_string(order) +
                                " outside (-2, 2)");
  }
  if (!(h_s > 0.0) || !std::isfinite(h_s)) {
    throw std::invalid_argument("GlFractional: step h must be > 0, got " + std::to_string(h_s));
  }
  if (window < 1 || window > kGlMaxWindow) {
    throw std::invalid_argument("GlFractional: window " + std::to_string(window) + " outside [1, " +
                                std::to_string(kGlMaxWindow) + "]");
  }
  scale_ = std::pow(h_s, -order);
  double c = 1.0;
  for (std::size_t j = 0; j < window_; ++j) {
    if (j > 0) c *= 1.0 - (order + 1.0) / static_cast<double>(j);
    c_rev_[window_ - 1 - j] = scale_ * c;
  }
  reset();
}

void GlFractional::reset() noexcept {
  buf_.fill(0.0);
  pos_ = 0;
}

double GlFractional::step(double x) noexcept {
  const std::size_t w = window_;
  buf_[pos_] = x;
  buf_[pos_ + w] = x;
  // Window, oldest first: buf_[pos_ + 1 .. pos_ + w] (newest at pos_ + w).
  const double* xs = buf_.data() + pos_ + 1;
  const double* cs = c_rev_.data();
  // Eight independent partial sums: without -ffast-math the compiler may not reassociate a
  // single accumulator, so this is what gives the FPU (and SLP vectoriser) parallel work.
  double a0 = 0.0, a1 = 0.0, a2 = 0.0, a3 = 0.0, a4 = 0.0, a5 = 0.0, a6 = 0.0, a7 = 0.0;
  std::size_t i = 0;
  for (; i + 8 <= w; i += 8) {
    a0 += cs[i] * xs[i];
    a1 += cs[i + 1] * xs[i + 1];
    a2 += cs[i + 2] * xs[i + 2];
    a3 += cs[i + 3] * xs[i + 3];
    a4 += cs[i + 4] * xs[i + 4];
    a5 += cs[i + 5] * xs[i + 5];
    a6 += cs[i + 6] * xs[i + 6];
    a7 += cs[i + 7] * xs[i + 7];
  }
  for (; i < w; ++i) a0 += cs[i] * xs[i];
  pos_ = (pos_ + 1 == w) ? 0 : pos_ + 1;
  return ((a0 + a1) + (a2 + a3)) + ((a4 + a5) + (a6 + a7));
}

}  // namespace exo::control
