// Test-only reference integrator: classic fixed-step RK4 (default 10 µs) over the same plant
// equations and the same per-tick input, landing exactly on every tick boundary. It shares the
// RHS with CVODE on purpose — it checks the integration, not the model (the model is checked
// against closed forms and scipy elsewhere).
#pragma once

#include <cmath>

#include "exo/sim/plant.hpp"

namespace exo::sim::test {

class Rk4Reference {
 public:
  Rk4Reference(const KneePlant& plant, const PlantState& y0, double t0, double h = 1e-5)
      : plant_(plant), y_(y0), t_(t0), h_(h) {}
  void set_input(const TickInput& in) { in_ = in; }
  void advance_to(double t_stop) {
    const double span = t_stop - t_;
    if (!(span > 0.0)) return;
    const long n = std::max(1L, std::lround(std::ceil(span / h_ - 1e-9)));
    const double h = span / static_cast<double>(n);
    for (long i = 0; i < n; ++i) step(t_ + h * static_cast<double>(i), h);
    t_ = t_stop;
  }
  const PlantState& state() const { return y_; }
  double t() const { return t_; }

 private:
  void step(double t, double h) {
    PlantState k1, k2, k3, k4, tmp;
    plant_.rhs(t, y_.data(), k1.data(), in_);
    for (std::size_t i = 0; i < kPlantStates; ++i) tmp[i] = y_[i] + 0.5 * h * k1[i];
    plant_.rhs(t + 0.5 * h, tmp.data(), k2.data(), in_);
    for (std::size_t i = 0; i < kPlantStates; ++i) tmp[i] = y_[i] + 0.5 * h * k2[i];
    plant_.rhs(t + 0.5 * h, tmp.data(), k3.data(), in_);
    for (std::size_t i = 0; i < kPlantStates; ++i) tmp[i] = y_[i] + h * k3[i];
    plant_.rhs(t + h, tmp.data(), k4.data(), in_);
    for (std::size_t i = 0; i < kPlantStates; ++i) {
      y_[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
  }
  const KneePlant& plant_;
  PlantState y_;
  double t_;
  double h_;
  TickInput in_{};
};

}  // namespace exo::sim::test
