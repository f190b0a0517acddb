// CVODE integration of the knee plant with the motor torque held over each tick.
//
// One CVode call per tick: CVodeSetStopTime(t_{k+1}) + CVode(CV_NORMAL), so the solver never
// steps past the tick boundary (a ZOH input makes the RHS piecewise) while it keeps its Nordsieck
// history across ticks. The history stays valid because the torque enters through the exact
// motor lag (τm continuous, only its slope changes at a tick). reinit() is for real
// discontinuities only (τm jumps: drive disabled, actuator loss, zero-lag torque steps).
// All SUNDIALS objects are created in the constructor; advance_to() does not allocate.
#pragma once

#include <cstdint>
#include <string>

#include "exo/sim/plant.hpp"

namespace exo::cfg {
class Section;
}

namespace exo::sim {

struct IntegratorParams {
  std::string method = "adams";  // "adams" (fixed-point) | "bdf" (Newton, dense)
  double rtol = 1.0e-6;
  double atol = 1.0e-8;
  int max_order = 5;
  double max_step_s = 1.0e-3;        // 0 = unlimited (tstop still bounds every step)
  double reinit_threshold_nm = 0.5;  // zero-lag actuator: reinit when |Δτ| exceeds this
  void validate() const;
};

IntegratorParams load_integrator_params(exo::cfg::Section& s);

struct IntegratorStats {
  long steps = 0;
  long rhs_evals = 0;
  long reinits = 0;
  long failures = 0;
};

class CvodeIntegrator {
 public:
  CvodeIntegrator(const KneePlant& plant, const IntegratorParams& p, const PlantState& y0,
                  double t0);
  ~CvodeIntegrator();
  CvodeIntegrator(const CvodeIntegrator&) = delete;
  CvodeIntegrator& operator=(const CvodeIntegrator&) = delete;

  // Input used by the RHS until the next call (the caller owns the ZOH logic).
  void set_input(const TickInput& in) noexcept { input_ = in; }
  const TickInput& input() const noexcept { return input_; }
  // Integrate to t_stop (> t()). Returns false if CVODE failed (state left at the last good t).
  bool advance_to(double t_stop) noexcept;
  // Restart the solver at (t, y): a real discontinuity.
  void reinit(double t, const PlantState& y) noexcept;

  double t() const noexcept { return t_; }
  const PlantState& state() const noexcept { return y_; }
  IntegratorStats stats() const noexcept;

 private:
  const KneePlant& plant_;
  IntegratorParams p_;
  TickInput input_{};
  PlantState y_{};
  double t_ = 0.0;
  void* ctx_ = nullptr;  // SUNContext
  void* mem_ = nullptr;  // CVODE memory
  void* nv_ = nullptr;   // N_Vector
  void* mat_ = nullptr;  // SUNMatrix (BDF only)
  void* ls_ = nullptr;   // SUNLinearSolver (BDF only)
  void* nls_ = nullptr;  // SUNNonlinearSolver (Adams: fixed point)
  long reinits_ = 0;
  long steps_before_ = 0;
  long rhs_before_ = 0;
  long failures_ = 0;
};

}  // namespace exo::sim
