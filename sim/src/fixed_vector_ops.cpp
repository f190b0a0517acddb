#include "exo/sim/fixed_vector_ops.hpp"

#include <cmath>

namespace exo::sim {

namespace {
constexpr int kN = static_cast<int>(kFixedVectorLength);

inline realtype* d(N_Vector v) noexcept { return NV_DATA_S(v); }

void linear_sum(realtype a, N_Vector x, realtype b, N_Vector y, N_Vector z) {
  const realtype* xd = d(x);
  const realtype* yd = d(y);
  realtype* zd = d(z);
  for (int i = 0; i < kN; ++i) zd[i] = a * xd[i] + b * yd[i];
}

void scale(realtype c, N_Vector x, N_Vector z) {
  const realtype* xd = d(x);
  realtype* zd = d(z);
  for (int i = 0; i < kN; ++i) zd[i] = c * xd[i];
}

void constant(realtype c, N_Vector z) {
  realtype* zd = d(z);
  for (int i = 0; i < kN; ++i) zd[i] = c;
}

realtype wsqr_sum(N_Vector x, N_Vector w) {
  const realtype* xd = d(x);
  const realtype* wd = d(w);
  realtype s = 0.0;
  for (int i = 0; i < kN; ++i) {
    const realtype p = xd[i] * wd[i];
    s += p * p;
  }
  return s;
}

realtype wrms_norm(N_Vector x, N_Vector w) { return std::sqrt(wsqr_sum(x, w) / kN); }

// z = Σ c_i X_i; z may be one of the X_i, so the sum is formed before it is stored.
int linear_combination(int nvec, realtype* c, N_Vector* X, N_Vector z) {
  realtype acc[kN];
  const realtype* x0 = d(X[0]);
  for (int i = 0; i < kN; ++i) acc[i] = c[0] * x0[i];
  for (int j = 1; j < nvec; ++j) {
    const realtype* xj = d(X[j]);
    for (int i = 0; i < kN; ++i) acc[i] += c[j] * xj[i];
  }
  realtype* zd = d(z);
  for (int i = 0; i < kN; ++i) zd[i] = acc[i];
  return 0;
}

// Z_j = a_j x + Y_j (Z_j may be Y_j: element-wise, so aliasing is harmless).
int scale_add_multi(int nvec, realtype* a, N_Vector x, N_Vector* Y, N_Vector* Z) {
  realtype xv[kN];
  const realtype* xd = d(x);
  for (int i = 0; i < kN; ++i) xv[i] = xd[i];
  for (int j = 0; j < nvec; ++j) {
    const realtype* yd = d(Y[j]);
    realtype* zd = d(Z[j]);
    for (int i = 0; i < kN; ++i) zd[i] = a[j] * xv[i] + yd[i];
  }
  return 0;
}

int scale_vector_array(int nvec, realtype* c, N_Vector* X, N_Vector* Z) {
  for (int j = 0; j < nvec; ++j) scale(c[j], X[j], Z[j]);
  return 0;
}
}  // namespace

bool install_fixed_vector_ops(N_Vector v) noexcept {
  if (v == nullptr || v->ops == nullptr || N_VGetVectorID(v) != SUNDIALS_NVEC_SERIAL ||
      NV_LENGTH_S(v) != kFixedVectorLength) {
    return false;
  }
  N_Vector_Ops o = v->ops;
  o->nvlinearsum = linear_sum;
  o->nvscale = scale;
  o->nvconst = constant;
  o->nvwrmsnorm = wrms_norm;
  o->nvwsqrsumlocal = wsqr_sum;
  // The fused ops are installed only where the serial vector had them enabled (CVODE checks the
  // pointer to choose between a fused call and one call per vector).
  if (o->nvlinearcombination != nullptr) o->nvlinearcombination = linear_combination;
  if (o->nvscaleaddmulti != nullptr) o->nvscaleaddmulti = scale_add_multi;
  if (o->nvscalevectorarray != nullptr) o->nvscalevectorarray = scale_vector_array;
  return true;
}

}  // namespace exo::sim
