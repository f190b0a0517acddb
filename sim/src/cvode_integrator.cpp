#include "exo/sim/cvode_integrator.hpp"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "exo/core/config.hpp"
#include "exo/sim/fixed_vector_ops.hpp"

namespace exo::sim {

namespace {
void check(int flag, const char* what) {
  if (flag < 0)
    throw std::runtime_error(std::string("CVODE: ") + what + " failed (" + std::to_string(flag) +
                             ")");
}
}  // namespace

// User data of the CVODE RHS; lives in the integrator. The filter response is memoised on t:
// Adams–Moulton evaluates every corrector iteration of a step at the same t_{n+1}.
struct CvodeRhs {
  const CvodeIntegrator* self;
  mutable double t_last = std::numeric_limits<double>::quiet_NaN();
  mutable double pth = 0.0, pom = 0.0, tau = 0.0;
  static int plain(realtype t, N_Vector y, N_Vector ydot, void* user) {
    auto* d = static_cast<const CvodeRhs*>(user);
    d->self->plant_.rhs(t, NV_DATA_S(y), NV_DATA_S(ydot), d->self->input_);
    return 0;
  }
  static int deviation(realtype t, N_Vector zv, N_Vector dzv, void* user) {
    auto* d = static_cast<const CvodeRhs*>(user);
    const CvodeIntegrator& s = *d->self;
    if (!(t == d->t_last)) {
      s.filt_.eval(t, d->pth, d->pom, d->tau);
      d->t_last = t;
    }
    const double* z = NV_DATA_S(zv);
    double* dz = NV_DATA_S(dzv);
    const double y[kPlantStates] = {z[0] + d->pth, z[1] + d->pom, z[2], z[3]};
    // ż_ω = (σ + g(y))/I_e: the plant's own equation with σ in place of τm.
    const InputSigma in{s.filt_.ie * (2.0 * s.filt_.a * d->pom + s.filt_.a2 * d->pth)};
    s.plant_.rhs(t, y, dz, in.as_input());
    dz[0] = z[1];
    return 0;
  }
  static int weights(N_Vector y, N_Vector ewt, void* user) {
    auto* d = static_cast<const CvodeRhs*>(user);
    const double rtol = d->self->p_.rtol, atol = d->self->p_.atol;
    const double* yy = NV_DATA_S(y);
    double* w = NV_DATA_S(ewt);
    for (std::size_t i = 0; i < kPlantStates; ++i) w[i] = 1.0 / (rtol * std::abs(yy[i]) + atol);
    return 0;
  }
  struct InputSigma {
    double sigma;
    TickInput as_input() const noexcept { return TickInput{0.0, sigma, sigma, 0.0}; }
  };
};

void CvodeIntegrator::InputFilter::eval(double t, double& pth, double& pom,
                                        double& tau) const noexcept {
  const double s = t - ta;
  const double eb = beta > 0.0 ? std::exp(-beta * s) : 0.0;
  const double ea = std::exp(-a * s);
  const double h = c1 + c2 * s;
  pth = pu + pd * eb + h * ea;
  pom = -beta * pd * eb + (c2 - a * h) * ea;
  tau = u + d * eb;
}

void CvodeIntegrator::InputFilter::rebase(double t, double p0, double v0, double tau_u,
                                          double tau_d, double lag_s) noexcept {
  ta = t;
  beta = lag_s > 0.0 ? 1.0 / lag_s : 0.0;
  u = tau_u;
  d = beta > 0.0 ? tau_d : 0.0;
  pu = u / (ie * a2);
  pd = d != 0.0 ? d / (ie * (a - beta) * (a - beta)) : 0.0;
  c1 = p0 - pu - pd;
  c2 = v0 + beta * pd + a * c1;
}

void IntegratorParams::validate() const {
  if (method != "adams" && method != "bdf") throw std::invalid_argument("integrator.method");
  if (!(rtol > 0.0) || !(atol > 0.0)) throw std::invalid_argument("integrator tolerances");
  const int omax = method == "adams" ? 12 : 5;
  if (max_order < 1 || max_order > omax) throw std::invalid_argument("integrator.max_order");
  if (!(input_filter_rate_s >= 0.0)) throw std::invalid_argument("integrator.input_filter_rate_s");
  if (max_nonlin_iters < 1) throw std::invalid_argument("integrator.max_nonlin_iters");
  if (!(nonlin_conv_coef > 0.0)) throw std::invalid_argument("integrator.nonlin_conv_coef");
  if (!(fixed_step_eta_max >= 1.0)) throw std::invalid_argument("integrator.fixed_step_eta_max");
}

CvodeIntegrator::CvodeIntegrator(const KneePlant& plant, const IntegratorParams& p,
                                 const PlantState& y0, double t0)
    : plant_(plant), p_(p), y_(y0), t_(t0) {
  p_.validate();
  transform_ = p_.input_filter_rate_s > 0.0;
  filt_.a = p_.input_filter_rate_s;
  filt_.a2 = filt_.a * filt_.a;
  filt_.ie = plant_.exo_inertia();
  filt_.ta = t0;
  const double lag = plant_.params().actuator.lag_s;
  filt_.beta = lag > 0.0 ? 1.0 / lag : 0.0;
  if (transform_ && filt_.beta > 0.0 && std::abs(filt_.a - filt_.beta) < 0.5 * filt_.beta)
    throw std::invalid_argument("integrator.input_filter_rate_s must be < 1/(2 lag_s)");
  SUNContext ctx = nullptr;
  check(SUNContext_Create(nullptr, &ctx), "SUNContext_Create");
  ctx_ = ctx;
  N_Vector y = N_VNew_Serial(static_cast<sunindextype>(kPlantStates), ctx);
  if (y == nullptr) throw std::runtime_error("CVODE: N_VNew_Serial failed");
  nv_ = y;
  // Fused vector kernels: CVODE then updates the Nordsieck array with one call per operation
  // instead of one per column (fewer indirect calls per step on this 4-state system).
  N_VEnableFusedOps_Serial(y, SUNTRUE);
  // Fixed-length (4) kernels for the hottest ops (sim/include/exo/sim/fixed_vector_ops.hpp).
  if (p_.fixed_length_kernels) fixed_ops_ = install_fixed_vector_ops(y);
  to_z(y0, t0, NV_DATA_S(y));
  const bool adams = p_.method == "adams";
  void* mem = CVodeCreate(adams ? CV_ADAMS : CV_BDF, ctx);
  if (mem == nullptr) throw std::runtime_error("CVODE: CVodeCreate failed");
  mem_ = mem;
  check(CVodeInit(mem, transform_ ? CvodeRhs::deviation : CvodeRhs::plain, t0, y), "CVodeInit");
  auto* ud = new CvodeRhs{this};
  check(CVodeSetUserData(mem, ud), "CVodeSetUserData");
  // Error weights 1/(rtol |y_i| + atol) written through the data pointer: the same weights as
  // CVodeSStolerances without its four generic vector calls per step.
  check(CVodeWFtolerances(mem, CvodeRhs::weights), "CVodeWFtolerances");
  check(CVodeSetMaxOrd(mem, p_.max_order), "CVodeSetMaxOrd");
  if (p_.max_step_s > 0.0) check(CVodeSetMaxStep(mem, p_.max_step_s), "CVodeSetMaxStep");
  check(CVodeSetMaxNumSteps(mem, 100000), "CVodeSetMaxNumSteps");
  check(CVodeSetMaxNonlinIters(mem, p_.max_nonlin_iters), "CVodeSetMaxNonlinIters");
  check(CVodeSetNonlinConvCoef(mem, p_.nonlin_conv_coef), "CVodeSetNonlinConvCoef");
  check(CVodeSetEtaFixedStepBounds(mem, 0.0, p_.fixed_step_eta_max), "CVodeSetEtaFixedStepBounds");
  if (adams) {
    SUNNonlinearSolver nls = SUNNonlinSol_FixedPoint(y, 0, ctx);
    if (nls == nullptr) throw std::runtime_error("CVODE: SUNNonlinSol_FixedPoint failed");
    nls_ = nls;
    check(CVodeSetNonlinearSolver(mem, nls), "CVodeSetNonlinearSolver");
  } else {
    SUNMatrix a = SUNDenseMatrix(kPlantStates, kPlantStates, ctx);
    SUNLinearSolver ls = SUNLinSol_Dense(y, a, ctx);
    if (a == nullptr || ls == nullptr) throw std::runtime_error("CVODE: dense solver failed");
    mat_ = a;
    ls_ = ls;
    check(CVodeSetLinearSolver(mem, ls, a), "CVodeSetLinearSolver");
  }
}

CvodeIntegrator::~CvodeIntegrator() {
  if (mem_ != nullptr) {
    void* ud = nullptr;
    CVodeGetUserData(mem_, &ud);
    delete static_cast<CvodeRhs*>(ud);
    CVodeFree(&mem_);
  }
  if (nls_ != nullptr) SUNNonlinSolFree(static_cast<SUNNonlinearSolver>(nls_));
  if (ls_ != nullptr) SUNLinSolFree(static_cast<SUNLinearSolver>(ls_));
  if (mat_ != nullptr) SUNMatDestroy(static_cast<SUNMatrix>(mat_));
  if (nv_ != nullptr) N_VDestroy(static_cast<N_Vector>(nv_));
  if (ctx_ != nullptr) {
    SUNContext ctx = static_cast<SUNContext>(ctx_);
    SUNContext_Free(&ctx);
  }
}

bool CvodeIntegrator::advance_to(double t_stop) noexcept {
  if (!(t_stop > t_)) return true;
  auto y = static_cast<N_Vector>(nv_);
  CVodeSetStopTime(mem_, t_stop);
  realtype tret = t_;
  const int flag = CVode(mem_, t_stop, y, &tret, CV_NORMAL);
  if (flag < 0) {
    ++failures_;
    return false;
  }
  const double* d = NV_DATA_S(y);
  for (std::size_t i = 0; i < kPlantStates; ++i) y_[i] = d[i];
  if (transform_) {
    double pth = 0.0, pom = 0.0, tau = 0.0;
    filt_.eval(t_stop, pth, pom, tau);
    y_[0] += pth;
    y_[1] += pom;
    p_at_t_[0] = pth;  // the next set_input re-anchors here
    p_at_t_[1] = pom;
  }
  t_ = t_stop;
  return true;
}

void CvodeIntegrator::set_input(const TickInput& in) noexcept {
  input_ = in;
  if (!transform_) return;
  // Re-anchor the filter at the current time: p and ṗ stay continuous, only the torque the
  // closed form follows changes. τm(t) = u + d e^{-(t - t_)/T} from the TickInput's own anchor.
  double d = 0.0;
  if (in.lag_s > 0.0) {
    d = in.tau0 - in.tau_cmd;
    if (in.t0 != t_) d *= std::exp(-(t_ - in.t0) / in.lag_s);
  }
  filt_.rebase(t_, p_at_t_[0], p_at_t_[1], in.tau_cmd, d, in.lag_s);  // p, ṗ at t_ unchanged
  void* ud = nullptr;
  CVodeGetUserData(mem_, &ud);
  static_cast<CvodeRhs*>(ud)->t_last = std::numeric_limits<double>::quiet_NaN();
}

void CvodeIntegrator::to_z(const PlantState& y, double t, double* z) noexcept {
  for (std::size_t i = 0; i < kPlantStates; ++i) z[i] = y[i];
  if (!transform_) return;
  double tau = 0.0;
  filt_.eval(t, p_at_t_[0], p_at_t_[1], tau);
  z[0] -= p_at_t_[0];
  z[1] -= p_at_t_[1];
}

void CvodeIntegrator::reinit(double t, const PlantState& y0) noexcept {
  auto y = static_cast<N_Vector>(nv_);
  to_z(y0, t, NV_DATA_S(y));
  long v = 0;  // CVodeReInit zeroes CVODE's counters: keep the totals
  CVodeGetNumSteps(mem_, &v);
  steps_before_ += v;
  CVodeGetNumRhsEvals(mem_, &v);
  rhs_before_ += v;
  CVodeReInit(mem_, t, y);
  y_ = y0;
  t_ = t;
  ++reinits_;
}

IntegratorStats CvodeIntegrator::stats() const noexcept {
  IntegratorStats s;
  long v = 0;
  CVodeGetNumSteps(mem_, &v);
  s.steps = steps_before_ + v;
  CVodeGetNumRhsEvals(mem_, &v);
  s.rhs_evals = rhs_before_ + v;
  s.reinits = reinits_;
  s.failures = failures_;
  CVodeGetNumErrTestFails(mem_, &s.err_test_fails);
  CVodeGetNumNonlinSolvConvFails(mem_, &s.conv_fails);
  CVodeGetLastOrder(mem_, &s.last_order);
  return s;
}

// ---- config ---------------------------------------------------------------------------------
namespace {
using exo::cfg::Int;
using exo::cfg::Num;
using exo::cfg::Str;
constexpr Str kMethod{"method", "adams",
                      "CVODE linear multistep family: adams (fixed-point) or bdf (Newton)",
                      "adams|bdf", "docs/sim.md §3: the soft-cuff plant is not stiff"};
constexpr Num kRtol{"rtol",
                    "1",
                    1e-12,
                    1e-3,
                    1e-5,
                    "CVODE relative tolerance",
                    "docs/sim.md §3 (≈2e-6 rad vs RK4 over 200 s at ≈1.05 steps per tick)"};
constexpr Num kAtol{"atol",          "rad, rad/s", 1e-14, 1e-3, 1e-8, "CVODE absolute tolerance",
                    "docs/sim.md §3"};
constexpr Int kMaxOrd{
    "max_order", "", 1, 12, 3, "maximum method order (bdf: <= 5)", "docs/sim.md §3 (measured)"};
constexpr Num kMaxStep{"max_step_s",
                       "s",
                       0.0,
                       1.0,
                       1e-3,
                       "maximum internal step (0 = unlimited; tstop bounds it anyway)",
                       "docs/sim.md §3 (measured)"};
constexpr Num kFilt{"input_filter_rate_s",
                    "1/s",
                    0.0,
                    200.0,
                    5.0,
                    "rate a of the input-deviation transform (0 = integrate θe, θ̇e directly)",
                    "docs/sim.md §3 (measured: removes the per-tick torque kink from the ODE)"};
constexpr Int kNlIt{"max_nonlin_iters",
                    "",
                    1,
                    10,
                    3,
                    "CVodeSetMaxNonlinIters",
                    "SUNDIALS default 3; docs/sim.md §3"};
constexpr Num kNlC{"nonlin_conv_coef",
                   "1",
                   1e-3,
                   1.0,
                   0.1,
                   "CVodeSetNonlinConvCoef",
                   "SUNDIALS default 0.1; docs/sim.md §3"};
constexpr Num kEtaFx{"fixed_step_eta_max",
                     "1",
                     1.0,
                     10.0,
                     1.5,
                     "CVodeSetEtaFixedStepBounds upper bound: keep h when the step could grow "
                     "by less than this",
                     "SUNDIALS default 1.5; docs/sim.md §3"};
constexpr exo::cfg::Bool kFixedOps{
    "fixed_length_kernels", true,
    "length-4 N_Vector kernels in place of the generic serial ones (same arithmetic)",
    "docs/sim.md §3 (measured: ~10 % fewer instructions per tick)"};
constexpr Num kReinit{"reinit_threshold_nm",
                      "N·m",
                      0.0,
                      1e3,
                      0.5,
                      "zero-lag actuator: CVodeReInit when the torque jumps by more",
                      "docs/sim.md §3 (measured)"};
}  // namespace

IntegratorParams load_integrator_params(exo::cfg::Section& s) {
  IntegratorParams p;
  p.method = s.get(kMethod);
  p.rtol = s.get(kRtol);
  p.atol = s.get(kAtol);
  p.max_order = static_cast<int>(s.get(kMaxOrd));
  p.max_step_s = s.get(kMaxStep);
  p.reinit_threshold_nm = s.get(kReinit);
  p.input_filter_rate_s = s.get(kFilt);
  p.max_nonlin_iters = static_cast<int>(s.get(kNlIt));
  p.nonlin_conv_coef = s.get(kNlC);
  p.fixed_step_eta_max = s.get(kEtaFx);
  p.fixed_length_kernels = s.get(kFixedOps);
  if (p.method == "bdf" && p.max_order > 5) s.fail("max_order", "must be <= 5 for bdf");
  s.finish();
  return p;
}

}  // namespace exo::sim
