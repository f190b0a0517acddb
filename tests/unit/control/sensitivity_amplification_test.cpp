// SAC baseline: on a 1-DOF joint with an exact model, the wearer feels the dynamics divided by α.
// Check: the joint + SAC driven by the human torque τ_b/α moves like the felt plant M/α, B/α, G/α
// driven by τ_b/α, which is the same ODE as the bare joint driven by τ_b; the reference is that
// bare joint integrated independently. (Friction 0: SAC's model has none.)
#include "exo/control/sensitivity_amplification.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "knee_plant.hpp"

namespace {
using namespace exo::control;
using namespace exo::control::test;

// Swings the bare joint between about 0 and 50 deg.
double base_torque(double t) { return 3.0 * std::sin(2 * M_PI * 0.5 * t) + 3.0; }
}  // namespace

TEST(SensitivityAmplification, WearerFeelsDynamicsShrunkByAlpha) {
  for (double alpha : {2.0, 3.0, 5.0}) {
    SacParams p;
    p.alpha = alpha;
    SensitivityAmplification sac(p);
    KneeModel exo_plant;  // matches SacParams defaults: M 0.6, B 1.0, mgl 11.7
    exo_plant.coulomb = 0.0;
    KneeState x, ref;
    double q1 = 0.0, q2 = 0.0, max_err = 0.0, max_q = 0.0;
    constexpr double h = 1e-3;
    for (int k = 0; k < 10000; ++k) {
      const double t = k * h;
      // q̈ estimate: second difference of the last three samples (one tick late).
      const double qdd = k >= 2 ? (x.q - 2 * q1 + q2) / (h * h) : 0.0;
      const double tau = sac.step(x.q, x.qd, qdd);
      q2 = q1;
      q1 = x.q;
      rk4_hold(exo_plant, x, tau + base_torque(t) / alpha, h, 10);
      rk4_hold(exo_plant, ref, base_torque(t), h, 10);
      max_err = std::max(max_err, std::fabs(x.q - ref.q));
      max_q = std::max(max_q, std::fabs(ref.q));
    }
    std::printf("alpha=%.0f: max |q - q_ref| = %.4f deg (motion %.1f deg)\n", alpha,
                max_err * 180 / M_PI, max_q * 180 / M_PI);
    // Without SAC, τ_b/α would hold the joint near 0 deg: the check can fail.
    EXPECT_GT(max_q * 180 / M_PI, 30.0);
    // Stated bound 0.25·(α − 1) deg: the residual comes from the q̈ estimate being one tick late,
    // and SAC's positive feedback scales that error by (1 − 1/α)·α = α − 1.
    EXPECT_LT(max_err * 180 / M_PI, 0.25 * (alpha - 1.0)) << "alpha " << alpha;
  }
}

TEST(SensitivityAmplification, HoldsFractionOfGravityAndSaturates) {
  SacParams p;
  p.alpha = 4.0;
  p.torque_limit_nm = 5.0;
  SensitivityAmplification sac(p);
  // At rest at 30 deg the exo supplies (1 − 1/α) of mgl·sin q; the wearer the remaining 1/α.
  EXPECT_NEAR(sac.step(M_PI / 6, 0.0, 0.0), 0.75 * 11.7 * 0.5, 1e-12);
  EXPECT_FALSE(sac.saturated());
  EXPECT_DOUBLE_EQ(sac.step(M_PI / 2, 0.0, 0.0), 5.0);
  EXPECT_TRUE(sac.saturated());
}
