// CVODE integration of the knee plant with the motor torque held over each tick.
//
// One CVode call per tick: CVodeSetStopTime(t_{k+1}) + CVode(CV_NORMAL), so the solver never
// steps past the tick boundary (a ZOH input makes the RHS piecewise) while it keeps its Nordsieck
// history across ticks. reinit() is for real discontinuities only (τm jumps: drive disabled,
// actuator loss, zero-lag torque steps).
//
// Input-deviation coordinates (input_filter_rate_s > 0, docs/sim.md §3): CVODE does not integrate
// (θe, θ̇e) but z = (θe − pθ, θ̇e − pω), where p is the closed-form response of a critically
// damped filter  I_e p̈ + 2a I_e ṗ + a² I_e p = τm(t)  to the tick's motor torque. The motor
// torque, whose slope jumps at every tick when the command changes, then drops out of the ODE
// CVODE sees (ż_ω = (σ(t) + g(y))/I_e with σ = I_e(2a pω + a² pθ) one order smoother and
// ≈ 2a·h smaller at a tick), so the multistep history stays valid across ticks. The transform is
// exact; p is bounded (|pθ| ≈ |τm|/(I_e a²)).
// All SUNDIALS objects are created in the constructor; advance_to() does not allocate.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "exo/sim/plant.hpp"

namespace exo::cfg {
class Section;
}

namespace exo::sim {

struct IntegratorParams {
  std::string method = "adams";  // "adams" (fixed-point) | "bdf" (Newton, dense)
  double rtol = 1.0e-5;
  double atol = 1.0e-8;
  int max_order = 3;
  double max_step_s = 1.0e-3;        // 0 = unlimited (tstop still bounds every step)
  double reinit_threshold_nm = 0.5;  // zero-lag actuator: reinit when |Δτ| exceeds this
  double input_filter_rate_s = 5.0;  // a (1/s) of the input-deviation transform; 0 = off
  int max_nonlin_iters = 3;          // CVodeSetMaxNonlinIters
  double nonlin_conv_coef = 0.1;     // CVodeSetNonlinConvCoef
  double fixed_step_eta_max = 1.5;   // CVodeSetEtaFixedStepBounds(0, this): keep h if eta below
  bool fixed_length_kernels = true;  // length-4 N_Vector kernels (fixed_vector_ops.hpp)
  void validate() const;
};

IntegratorParams load_integrator_params(exo::cfg::Section& s);

struct IntegratorStats {
  long steps = 0;
  long rhs_evals = 0;
  long reinits = 0;
  long failures = 0;
  long err_test_fails = 0;  // since the last reinit (CVODE zeroes its counters there)
  long conv_fails = 0;      // nonlinear-solver convergence failures, since the last reinit
  int last_order = 0;
};

class CvodeIntegrator {
 public:
  CvodeIntegrator(const KneePlant& plant, const IntegratorParams& p, const PlantState& y0,
                  double t0);
  ~CvodeIntegrator();
  CvodeIntegrator(const CvodeIntegrator&) = delete;
  CvodeIntegrator& operator=(const CvodeIntegrator&) = delete;

  // Input used by the RHS until the next call (the caller owns the ZOH logic).
  void set_input(const TickInput& in) noexcept;
  const TickInput& input() const noexcept { return input_; }
  // Integrate to t_stop (> t()). Returns false if CVODE failed (state left at the last good t).
  bool advance_to(double t_stop) noexcept;
  // Restart the solver at (t, y): a real discontinuity.
  void reinit(double t, const PlantState& y) noexcept;

  double t() const noexcept { return t_; }
  const PlantState& state() const noexcept { return y_; }
  IntegratorStats stats() const noexcept;
  // Whether the fixed-length N_Vector kernels run (params.fixed_length_kernels and length 4).
  bool fixed_length_kernels() const noexcept { return fixed_ops_; }

 private:
  friend struct CvodeRhs;
  // Closed-form filter response p(t) over the current input (see the header comment).
  struct InputFilter {
    double a = 0.0, a2 = 0.0, ie = 1.0;
    double ta = 0.0;            // anchor time (set_input)
    double beta = 0.0;          // 1/T of the motor lag (0: no exponential term)
    double pu = 0.0, pd = 0.0;  // particular part: pu + pd e^{-beta s}
    double c1 = 0.0, c2 = 0.0;  // homogeneous part: (c1 + c2 s) e^{-a s}
    double u = 0.0, d = 0.0;    // τm = u + d e^{-beta s}
    void eval(double t, double& pth, double& pom, double& tau) const noexcept;
    // Re-anchor at t where p = p0, ṗ = v0 (continuity) for τm = u + d e^{-(t'-t)/lag}.
    void rebase(double t, double p0, double v0, double tau_u, double tau_d, double lag_s) noexcept;
  };
  void to_z(const PlantState& y, double t, double* z) noexcept;  // also sets p_at_t_
  const KneePlant& plant_;
  IntegratorParams p_;
  TickInput input_{};
  InputFilter filt_{};
  std::array<double, 2> p_at_t_{};  // p, ṗ at t_ (saves re-evaluating at set_input)
  bool transform_ = false;
  bool fixed_ops_ = false;  // the fixed-length kernels are installed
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
