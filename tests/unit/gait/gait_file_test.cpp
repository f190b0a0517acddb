#include "exo/core/gait_file.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <string>

#include "exo/core/config.hpp"

namespace {
const std::string kDir = std::string(EXO_CONFIG_DIR) + "/demos/fukuchi2018/";
const std::string kCsv = kDir + "WBDS01_treadmill_knee_flexion.csv";

double max_diff(const exo::core::GaitCycle& a, const exo::core::GaitCycle& b) {
  EXPECT_EQ(a.angle_rad.size(), b.angle_rad.size());
  double m = 0.0;
  for (std::size_t i = 0; i < a.angle_rad.size() && i < b.angle_rad.size(); ++i) {
    EXPECT_DOUBLE_EQ(a.pct[i], b.pct[i]);
    m = std::max(m, std::abs(a.angle_rad[i] - b.angle_rad[i]));
  }
  return m;
}

// Which ang.txt column is knee flexion: the one equal to the derived CSV, for every trial.
TEST(GaitFile, KneeFlexionIsKneeAngleZ) {
  for (const char* t : {"T01", "T03", "T05", "T08"}) {
    const auto txt = kDir + "WBDS01walk" + t + "ang.txt";
    const auto csv_r = exo::core::load_gait_cycle(kCsv, "knee_flexion_right_deg", t);
    const auto csv_l = exo::core::load_gait_cycle(kCsv, "knee_flexion_left_deg", t);
    ASSERT_EQ(csv_r.pct.size(), 101u);
    EXPECT_LT(max_diff(exo::core::load_gait_cycle(txt, "RKneeAngleZ"), csv_r), 1e-12) << t;
    EXPECT_LT(max_diff(exo::core::load_gait_cycle(txt, "LKneeAngleZ"), csv_l), 1e-12) << t;
    // The other knee channels are not it.
    EXPECT_GT(max_diff(exo::core::load_gait_cycle(txt, "RKneeAngleX"), csv_r), 0.1) << t;
    EXPECT_GT(max_diff(exo::core::load_gait_cycle(txt, "RKneeAngleY"), csv_r), 0.1) << t;
  }
  // Units: degrees in the files, radians out (T05 right swing peak 67.0 deg per the README).
  const auto c = exo::core::load_gait_cycle(kCsv, "knee_flexion_right_deg", "T05");
  double mx = 0.0;
  for (double v : c.angle_rad) mx = std::max(mx, v);
  EXPECT_NEAR(mx * 180.0 / std::numbers::pi, 67.0, 0.05);
}

std::string error_of(const std::string& file, const std::string& col, const std::string& trial) {
  try {
    (void)exo::core::load_gait_cycle(file, col, trial);
  } catch (const exo::cfg::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(GaitFile, ErrorsNameFileAndColumn) {
  auto e = error_of(kCsv, "knee_flexion_middle_deg", "T01");
  EXPECT_NE(e.find("WBDS01_treadmill_knee_flexion.csv"), std::string::npos) << e;
  EXPECT_NE(e.find("knee_flexion_middle_deg"), std::string::npos) << e;
  e = error_of(kCsv, "knee_flexion_right_deg", "");
  EXPECT_NE(e.find("several trials"), std::string::npos) << e;
  e = error_of(kCsv, "knee_flexion_right_deg", "T99");
  EXPECT_NE(e.find("T99"), std::string::npos) << e;
  e = error_of(kDir + "nope.txt", "RKneeAngleZ", "");
  EXPECT_NE(e.find("cannot open"), std::string::npos) << e;
  const std::string bad = ::testing::TempDir() + "/gait_bad.csv";
  std::ofstream(bad) << "gait_cycle_pct,knee\n0,1\n1,2\n2,3\n3,4\n";
  e = error_of(bad, "knee", "");
  EXPECT_NE(e.find("unit unknown"), std::string::npos) << e;
  std::ofstream(bad) << "gait_cycle_pct,knee_deg\n0,1\n2,2\n1,3\n3,4\n";
  e = error_of(bad, "knee_deg", "");
  EXPECT_NE(e.find("not increasing"), std::string::npos) << e;
  std::ofstream(bad) << "gait_cycle_pct,knee_deg\n0,1\n1,x\n2,3\n3,4\n";
  e = error_of(bad, "knee_deg", "");
  EXPECT_NE(e.find("line 3"), std::string::npos) << e;
}

// Periodic spline resampling against the analytic curve it samples.
TEST(GaitFile, ResamplePeriodicMatchesAnalytic) {
  exo::core::GaitCycle c;
  for (int i = 0; i <= 100; ++i) {
    const double u = i / 100.0;
    c.pct.push_back(100.0 * u);
    c.angle_rad.push_back(0.3 + 0.4 * std::sin(2 * std::numbers::pi * u) +
                          0.1 * std::cos(4 * std::numbers::pi * u + 0.3));
  }
  const auto y = exo::core::resample_periodic(c, 1000);
  ASSERT_EQ(y.size(), 1000u);
  double m = 0.0;
  for (std::size_t j = 0; j < y.size(); ++j) {
    const double u = static_cast<double>(j) / 1000.0;
    const double ref = 0.3 + 0.4 * std::sin(2 * std::numbers::pi * u) +
                       0.1 * std::cos(4 * std::numbers::pi * u + 0.3);
    m = std::max(m, std::abs(y[j] - ref));
  }
  EXPECT_LT(m, 2e-6);  // cubic spline error ~ h^4 |y''''| / 384
  // Passes through the knots.
  const auto y100 = exo::core::resample_periodic(c, 100);
  for (std::size_t j = 0; j < 100; ++j) EXPECT_NEAR(y100[j], c.angle_rad[j], 1e-12);
}

}  // namespace
