// The fault-injection campaign, reduced for CI (two seeds, every kind, every reachable state):
// asserts the goal of issue 6 on every row, and that the goal can be missed (negative control).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "exo/firmware/fault_campaign.hpp"

namespace {
namespace fs = std::filesystem;
using exo::firmware::CampaignOptions;
using exo::firmware::CampaignState;

CampaignOptions base() {
  CampaignOptions o;
  o.config_dir = EXO_CONFIG_DIR;
  o.seeds = 2;
  o.first_seed = 3;
  return o;
}

TEST(FaultCampaign, ReducedCampaignMeetsTheGoalOnEveryRow) {
  const auto r = exo::firmware::run_campaign(base());
  std::set<std::string> kinds, states;
  std::size_t defined = 0;
  for (const auto& x : r.rows) {
    kinds.insert(x.kind);
    states.insert(x.state);
    SCOPED_TRACE(x.kind + " in " + x.state + ": " + x.note);
    EXPECT_TRUE(x.state_reached);
    EXPECT_FALSE(x.nan_reached_hal);
    EXPECT_FALSE(x.limit_violated) << x.violation;
    EXPECT_EQ(x.rt_allocations, 0u);
    EXPECT_TRUE(x.safe_state_reached) << "final " << x.final_state << ", reason " << x.reason;
    if (x.detection_defined) {
      ++defined;
      EXPECT_TRUE(x.detected);
      EXPECT_LE(x.latency_ticks, x.budget_ticks);
    }
    if (x.expected == "safe_stop") {
      EXPECT_EQ(x.final_state, "SAFE_STOP");
      EXPECT_GE(x.stop_ticks, 0);
      EXPECT_LE(x.stop_ticks, 10) << "torque must be zero within 10 ms of detection";
    }
    EXPECT_TRUE(x.goal_met);
  }
  EXPECT_GE(kinds.size(), 15u);
  EXPECT_EQ(states.size(), 4u);
  EXPECT_GE(defined, r.rows.size() * 8 / 10) << "most rows must have a defined detection";
  EXPECT_EQ(r.failed, 0u);
  // Instantaneous faults are detected within 2 ticks of their start.
  for (const auto& x : r.rows) {
    if (x.kind.rfind("nan_", 0) == 0 || x.kind == "estop" || x.kind == "actuator_loss" ||
        x.kind == "delay_frames" || x.kind.rfind("policy_", 0) == 0 || x.kind == "can_bus_off" ||
        x.kind == "can_emcy" || x.kind.rfind("spike_", 0) == 0 ||
        x.kind.rfind("dropout_", 0) == 0 || x.kind == "can_pdo_timeout") {
      EXPECT_LE(x.latency_ticks, 2) << x.kind << " " << x.state;
      EXPECT_GE(x.latency_ticks, 0) << x.kind << " " << x.state;
    }
  }
  std::printf("campaign: %zu rows, %zu kinds, %.1f s wall\n", r.rows.size(), kinds.size(),
              r.wall_s);
}

TEST(FaultCampaign, WithoutThePlausibilityCheckSilentFaultsGoUnnoticed) {
  // Negative control: the goal can be missed. With the plausibility checks off, a stuck encoder in
  // ASSIST is not flagged by anything until a limit trips (if ever).
  auto o = base();
  o.kinds = {"stuck_joint_angle", "spike_cuff_force"};
  o.states = {CampaignState::kAssist};
  o.plausibility_checks = false;
  o.seeds = 1;
  const auto r = exo::firmware::run_campaign(o);
  ASSERT_EQ(r.rows.size(), 2u);
  for (const auto& x : r.rows) {
    const bool caught_in_budget = x.detected && x.latency_ticks <= x.budget_ticks;
    EXPECT_FALSE(caught_in_budget && x.reason == "implausible_sensor") << x.kind;
    EXPECT_FALSE(x.goal_met) << x.kind << ": " << x.note;
  }
}

TEST(FaultCampaign, CommandWritesJsonAndMarkdownWithTheAgreedKeys) {
#ifndef EXO_BIN
  GTEST_SKIP() << "exo executable not built";
#else
  const fs::path out = fs::temp_directory_path() / "exo_faults_cli";
  fs::remove_all(out);
  const std::string cmd = std::string(EXO_BIN) + " faults --seeds 2 --kind estop --kind " +
                          "nan_cuff_force --state assist --quiet --out " + out.string() +
                          " > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::ifstream js(out / "faults.json");
  std::stringstream ss;
  ss << js.rdbuf();
  const std::string j = ss.str();
  for (const char* key : {"\"detected\"", "\"latency_ticks\"", "\"limit_violated\"",
                          "\"nan_reached_hal\"", "\"safe_state_reached\"", "\"kind\"", "\"state\"",
                          "\"seed\"", "\"peak_torque_nm\"", "\"peak_force_n\""}) {
    EXPECT_NE(j.find(key), std::string::npos) << key;
  }
  std::size_t rows = 0;
  for (std::size_t p = j.find("\"kind\""); p != std::string::npos; p = j.find("\"kind\"", p + 1)) {
    ++rows;
  }
  EXPECT_EQ(rows, 4u);  // 2 kinds x 1 state x 2 seeds
  EXPECT_TRUE(fs::exists(out / "faults.md"));
  // Exit status reflects the goal: an unknown kind is a usage error, not a pass.
  const std::string bad = std::string(EXO_BIN) + " faults --kind no_such_kind --quiet --out " +
                          out.string() + " > /dev/null 2>&1";
  EXPECT_NE(std::system(bad.c_str()), 0);
  fs::remove_all(out);
#endif
}

}  // namespace
