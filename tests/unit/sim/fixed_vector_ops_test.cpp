// The fixed-length N_Vector kernels against SUNDIALS' own serial kernels, and CVODE with them
// against CVODE without them.
#include <gtest/gtest.h>
#include <sundials/sundials_context.h>

#include <array>
#include <cmath>
#include <utility>

#include "exo/sim/cvode_integrator.hpp"
#include "exo/sim/fixed_vector_ops.hpp"
#include "exo/sim/plant.hpp"
#include "exo/sim/random.hpp"

namespace exo::sim {
namespace {

class FixedVectorOps : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(SUNContext_Create(nullptr, &ctx_), 0);
    proto_ = N_VNew_Serial(kFixedVectorLength, ctx_);
    N_VEnableFusedOps_Serial(proto_, SUNTRUE);
    fixed_ = N_VClone(proto_);
    ASSERT_TRUE(install_fixed_vector_ops(fixed_));
    Rng rng(11);
    for (auto& v : vs_) {
      v = N_VClone(fixed_);  // clones inherit the kernels
      for (int i = 0; i < 4; ++i) NV_Ith_S(v, i) = 4.0 * rng.uniform() - 2.0;
    }
    for (auto& r : ref_) r = N_VClone(proto_);
  }
  void TearDown() override {
    for (auto& v : vs_) N_VDestroy(v);
    for (auto& r : ref_) N_VDestroy(r);
    N_VDestroy(fixed_);
    N_VDestroy(proto_);
    SUNContext_Free(&ctx_);
  }
  static void expect_same(N_Vector a, N_Vector b) {
    for (int i = 0; i < 4; ++i) EXPECT_DOUBLE_EQ(NV_Ith_S(a, i), NV_Ith_S(b, i)) << "element " << i;
  }
  SUNContext ctx_ = nullptr;
  N_Vector proto_ = nullptr, fixed_ = nullptr;
  std::array<N_Vector, 6> vs_{};
  std::array<N_Vector, 3> ref_{};
};

TEST_F(FixedVectorOps, ElementwiseOpsMatchTheSerialKernels) {
  ASSERT_NE(vs_[0]->ops->nvlinearsum, proto_->ops->nvlinearsum);
  for (const auto& [a, b] : {std::pair{1.0, 1.0}, {1.0, -1.0}, {-1.0, 1.0}, {0.3, -2.5}}) {
    N_VLinearSum(a, vs_[0], b, vs_[1], vs_[2]);
    N_VLinearSum_Serial(a, vs_[0], b, vs_[1], ref_[0]);
    expect_same(vs_[2], ref_[0]);
  }
  N_VScale(-0.7, vs_[0], vs_[3]);
  N_VScale_Serial(-0.7, vs_[0], ref_[0]);
  expect_same(vs_[3], ref_[0]);
  N_VConst(2.5, vs_[4]);
  N_VConst_Serial(2.5, ref_[0]);
  expect_same(vs_[4], ref_[0]);
  EXPECT_DOUBLE_EQ(N_VWrmsNorm(vs_[0], vs_[1]), N_VWrmsNorm_Serial(vs_[0], vs_[1]));
  EXPECT_DOUBLE_EQ(N_VWSqrSumLocal(vs_[0], vs_[1]), N_VWSqrSumLocal_Serial(vs_[0], vs_[1]));
}

TEST_F(FixedVectorOps, FusedOpsMatchTheSerialKernelsIncludingInPlace) {
  double c[4] = {0.5, -1.25, 2.0, 0.125};
  // z = Σ c_j X_j with z distinct, then with z = X_0 (CVODE's in-place Nordsieck update).
  N_Vector X[4] = {vs_[0], vs_[1], vs_[2], vs_[3]};
  N_VLinearCombination(4, c, X, vs_[4]);
  N_Vector Xr[4] = {vs_[0], vs_[1], vs_[2], vs_[3]};
  N_VLinearCombination_Serial(4, c, Xr, ref_[0]);
  expect_same(vs_[4], ref_[0]);
  N_VScale_Serial(1.0, vs_[0], ref_[1]);  // keep X_0 for the in-place reference
  N_Vector Xs[4] = {ref_[1], vs_[1], vs_[2], vs_[3]};
  N_VLinearCombination_Serial(4, c, Xs, ref_[1]);
  N_VLinearCombination(4, c, X, vs_[0]);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(NV_Ith_S(vs_[0], i), NV_Ith_S(ref_[1], i), 1e-15);

  // Z_j = a_j x + Y_j, in place (Z = Y) as CVODE's predictor does.
  double a[2] = {0.75, -3.0};
  N_Vector Y[2] = {vs_[2], vs_[3]};
  N_Vector Yr0 = N_VClone(proto_), Yr1 = N_VClone(proto_);
  N_VScale_Serial(1.0, vs_[2], Yr0);
  N_VScale_Serial(1.0, vs_[3], Yr1);
  N_Vector Yr[2] = {Yr0, Yr1};
  N_VScaleAddMulti(2, a, vs_[1], Y, Y);
  N_VScaleAddMulti_Serial(2, a, vs_[1], Yr, Yr);
  expect_same(vs_[2], Yr0);
  expect_same(vs_[3], Yr1);

  N_Vector Z[2] = {vs_[4], vs_[5]};
  N_Vector Zr[2] = {Yr0, Yr1};
  N_VScaleVectorArray(2, a, Y, Z);
  N_VScaleVectorArray_Serial(2, a, Y, Zr);
  expect_same(vs_[4], Yr0);
  expect_same(vs_[5], Yr1);
  N_VDestroy(Yr0);
  N_VDestroy(Yr1);
}

TEST_F(FixedVectorOps, OnlyInstalledOnSerialVectorsOfLengthFour) {
  N_Vector five = N_VNew_Serial(5, ctx_);
  EXPECT_FALSE(install_fixed_vector_ops(five));
  EXPECT_EQ(five->ops->nvlinearsum, proto_->ops->nvlinearsum);
  N_VDestroy(five);
  EXPECT_FALSE(install_fixed_vector_ops(nullptr));
}

// CVODE over 10 s of the wearer moving the exo on the cuff: the kernels change no decision
// (same steps) and the trajectory only at rounding level.
TEST(FixedVectorOpsCvode, SameTrajectoryAsTheGenericKernels) {
  PlantParams pp;
  HumanParams hp;
  const ShankDynamics shank{pp.shank.inertia(), pp.shank.viscous_nms_rad,
                            pp.shank.mass() * pp.gravity_m_s2 * pp.shank.com()};
  const KneePlant plant(pp, HumanModel(hp, FourierShape::cosine(), shank, 5));
  const Reference r0 = plant.human().reference(0.0);
  const PlantState y0{r0.angle, r0.velocity, r0.angle, r0.velocity};
  IntegratorParams on, off;
  off.fixed_length_kernels = false;
  CvodeIntegrator a(plant, on, y0, 0.0), b(plant, off, y0, 0.0);
  ASSERT_TRUE(a.fixed_length_kernels());
  ASSERT_FALSE(b.fixed_length_kernels());
  const double lag = pp.actuator.lag_s;
  TickInput ia{0.0, 0.0, 0.0, lag}, ib = ia;
  double max_diff = 0.0;
  for (int k = 1; k <= 10000; ++k) {
    const double t = k * 1e-3;
    a.set_input(ia);
    b.set_input(ib);
    ASSERT_TRUE(a.advance_to(t));
    ASSERT_TRUE(b.advance_to(t));
    for (std::size_t i = 0; i < kPlantStates; ++i)
      max_diff = std::max(max_diff, std::abs(a.state()[i] - b.state()[i]));
    const auto pd = [](const PlantState& y) { return 30.0 * (y[2] - y[0]) + 1.5 * (y[3] - y[1]); };
    ia = TickInput{t, ia.motor_torque(t), pd(a.state()), lag};
    ib = TickInput{t, ib.motor_torque(t), pd(b.state()), lag};
  }
  EXPECT_LT(max_diff, 1e-10);
  EXPECT_EQ(a.stats().steps, b.stats().steps);
  EXPECT_EQ(a.stats().rhs_evals, b.stats().rhs_evals);
}

}  // namespace
}  // namespace exo::sim
