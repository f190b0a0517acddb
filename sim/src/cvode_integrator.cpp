#include "exo/sim/cvode_integrator.hpp"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <stdexcept>

#include "exo/core/config.hpp"

namespace exo::sim {

namespace {
struct RhsData {
  const KneePlant* plant;
  const TickInput* input;
};

int rhs_c(realtype t, N_Vector y, N_Vector ydot, void* user) {
  auto* self = static_cast<const RhsData*>(user);
  self->plant->rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot), *self->input);
  return 0;
}

void check(int flag, const char* what) {
  if (flag < 0)
    throw std::runtime_error(std::string("CVODE: ") + what + " failed (" + std::to_string(flag) +
                             ")");
}
}  // namespace

void IntegratorParams::validate() const {
  if (method != "adams" && method != "bdf") throw std::invalid_argument("integrator.method");
  if (!(rtol > 0.0) || !(atol > 0.0)) throw std::invalid_argument("integrator tolerances");
  const int omax = method == "adams" ? 12 : 5;
  if (max_order < 1 || max_order > omax) throw std::invalid_argument("integrator.max_order");
}

// The RhsData lives in the integrator object; keep it next to the CVODE memory.
struct CvodeUserData : RhsData {};

CvodeIntegrator::CvodeIntegrator(const KneePlant& plant, const IntegratorParams& p,
                                 const PlantState& y0, double t0)
    : plant_(plant), p_(p), y_(y0), t_(t0) {
  p_.validate();
  SUNContext ctx = nullptr;
  check(SUNContext_Create(nullptr, &ctx), "SUNContext_Create");
  ctx_ = ctx;
  N_Vector y = N_VNew_Serial(static_cast<sunindextype>(kPlantStates), ctx);
  if (y == nullptr) throw std::runtime_error("CVODE: N_VNew_Serial failed");
  nv_ = y;
  // Fused vector kernels: CVODE then updates the Nordsieck array with one call per operation
  // instead of one per column (fewer indirect calls per step on this 4-state system).
  N_VEnableFusedOps_Serial(y, SUNTRUE);
  for (std::size_t i = 0; i < kPlantStates; ++i) NV_Ith_S(y, static_cast<sunindextype>(i)) = y0[i];
  const bool adams = p_.method == "adams";
  void* mem = CVodeCreate(adams ? CV_ADAMS : CV_BDF, ctx);
  if (mem == nullptr) throw std::runtime_error("CVODE: CVodeCreate failed");
  mem_ = mem;
  check(CVodeInit(mem, rhs_c, t0, y), "CVodeInit");
  check(CVodeSStolerances(mem, p_.rtol, p_.atol), "CVodeSStolerances");
  auto* ud = new CvodeUserData{{&plant_, &input_}};
  check(CVodeSetUserData(mem, ud), "CVodeSetUserData");
  check(CVodeSetMaxOrd(mem, p_.max_order), "CVodeSetMaxOrd");
  if (p_.max_step_s > 0.0) check(CVodeSetMaxStep(mem, p_.max_step_s), "CVodeSetMaxStep");
  check(CVodeSetMaxNumSteps(mem, 100000), "CVodeSetMaxNumSteps");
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
    delete static_cast<CvodeUserData*>(ud);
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
  const double* d = N_VGetArrayPointer(y);
  for (std::size_t i = 0; i < kPlantStates; ++i) y_[i] = d[i];
  t_ = t_stop;
  return true;
}

void CvodeIntegrator::reinit(double t, const PlantState& y0) noexcept {
  auto y = static_cast<N_Vector>(nv_);
  double* d = N_VGetArrayPointer(y);
  for (std::size_t i = 0; i < kPlantStates; ++i) d[i] = y0[i];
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
                    1e-6,
                    "CVODE relative tolerance",
                    "docs/sim.md §3 (≈1e-5 rad vs RK4 over 10 s at ~1 step per tick)"};
constexpr Num kAtol{"atol",          "rad, rad/s", 1e-14, 1e-3, 1e-8, "CVODE absolute tolerance",
                    "docs/sim.md §3"};
constexpr Int kMaxOrd{
    "max_order", "", 1, 12, 5, "maximum method order (bdf: <= 5)", "docs/sim.md §3 (measured)"};
constexpr Num kMaxStep{"max_step_s",
                       "s",
                       0.0,
                       1.0,
                       1e-3,
                       "maximum internal step (0 = unlimited; tstop bounds it anyway)",
                       "docs/sim.md §3 (measured)"};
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
  if (p.method == "bdf" && p.max_order > 5) s.fail("max_order", "must be <= 5 for bdf");
  s.finish();
  return p;
}

}  // namespace exo::sim
