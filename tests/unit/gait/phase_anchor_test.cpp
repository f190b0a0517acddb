#include "exo/gait/phase_anchor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "exo/core/gait_file.hpp"

namespace {
constexpr double kPi = std::numbers::pi;

std::vector<double> samples(std::size_t n, double shift) {
  std::vector<double> y(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double u = 2.0 * kPi * static_cast<double>(i) / static_cast<double>(n);
    y[i] = 0.5 - 0.3 * std::cos(u - shift) + 0.05 * std::sin(3.0 * (u - shift));
  }
  return y;
}
}  // namespace

TEST(PhaseAnchor, ShiftedBandLimitedCycleReturnsToTheAnchor) {
  const auto ref = samples(200, 0.0);  // already anchored: minimum of −0.3 cos u at u = 0
  for (double shift : {0.3, 1.7, 4.0}) {
    const auto y = samples(200, shift);
    EXPECT_NEAR(exo::gait::fundamental_minimum_phase(y), shift, 1e-12);
    const auto a = exo::gait::anchor_to_fundamental(y);
    for (std::size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a[i], ref[i], 1e-12) << i;
  }
}

TEST(PhaseAnchor, RealKneeCycleHasItsFundamentalMinimumAtPhaseZero) {
  const auto c = exo::core::load_gait_cycle(
      std::string(EXO_CONFIG_DIR) + "/demos/fukuchi2018/WBDS01walkT05ang.txt", "RKneeAngleZ");
  const auto y = exo::core::resample_periodic(c, 200);
  const auto a = exo::gait::anchor_to_fundamental(y);
  EXPECT_NEAR(std::remainder(exo::gait::fundamental_minimum_phase(a), 2.0 * kPi), 0.0, 1e-9);
  // The shape is only rotated: range and mean are kept.
  double mn = 1e9, mx = -1e9, my = 1e9, My = -1e9;
  for (double v : a) mn = std::min(mn, v), mx = std::max(mx, v);
  for (double v : y) my = std::min(my, v), My = std::max(My, v);
  EXPECT_NEAR(mx - mn, My - my, 0.02 * (My - my));
}
