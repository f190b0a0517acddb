#include <gtest/gtest.h>

#include <string>

#include "exo/core/config.hpp"
#include "exo/core/executive.hpp"

namespace {
using exo::cfg::ConfigError;
using exo::cfg::Document;
using exo::core::ExecutiveConfig;
using exo::core::kDefaultTasks;

ExecutiveConfig load_text(const std::string& text) {
  auto doc = Document::parse(text, "executive.toml");
  auto root = doc.root();
  return exo::core::load_executive(root);
}

std::string exec_error_of(const std::string& text) {
  try {
    load_text(text);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(ExecutiveConfig, ShippedFileLoadsAndEqualsTheTaskTableDefaults) {
  auto doc = Document::load(std::string(EXO_CONFIG_DIR) + "/executive.toml");
  auto root = doc.root();
  const ExecutiveConfig c = exo::core::load_executive(root);
  EXPECT_EQ(c.period_ns, 1'000'000);
  for (std::size_t i = 0; i < kDefaultTasks.size(); ++i) {
    EXPECT_EQ(c.tasks[i].name, kDefaultTasks[i].name);
    EXPECT_EQ(c.tasks[i].rate_hz, kDefaultTasks[i].rate_hz);
    EXPECT_EQ(c.tasks[i].priority, kDefaultTasks[i].priority);
    EXPECT_EQ(c.tasks[i].cpu, kDefaultTasks[i].cpu);
    EXPECT_EQ(c.tasks[i].budget_us, kDefaultTasks[i].budget_us);
  }
  EXPECT_EQ(c.watchdog_timeout_ns, 200'000'000);
  EXPECT_EQ(c.overrun_limit, 10u);
}

TEST(ExecutiveConfig, OverridesApply) {
  const ExecutiveConfig c =
      load_text("require_rt = true\n[tasks.rt_control]\nrate_hz = 500.0\nbudget_us = 150\n");
  EXPECT_EQ(c.period_ns, 2'000'000);
  EXPECT_EQ(c.rt().budget_us, 150);
  EXPECT_TRUE(c.require_rt);
  EXPECT_EQ(c.deadline_phase, 0.5);  // shipped default (half a period off the kernel tick)
  EXPECT_EQ(load_text("deadline_phase = -1.0\n").deadline_phase, -1.0);
}

TEST(ExecutiveConfig, ErrorsNameFileLineAndKey) {
  EXPECT_NE(exec_error_of("[tasks.rt_control]\npriority = 120\n").find("tasks.rt_control.priority"),
            std::string::npos);
  const std::string e = exec_error_of("overrun_limit = 3\nbogus = 1\n");
  EXPECT_NE(e.find("executive.toml:2"), std::string::npos) << e;
  EXPECT_NE(e.find("bogus"), std::string::npos) << e;
  EXPECT_NE(exec_error_of("[tasks.rt_control]\nbudget = 1\n").find("tasks.rt_control.budget"),
            std::string::npos);
  EXPECT_NE(exec_error_of("overrun_limit = 2000\n").find("overrun_limit"), std::string::npos);
  EXPECT_NE(exec_error_of("watchdog_timeout_ms = 1.0\n").find("watchdog_timeout_ms"),
            std::string::npos);
  EXPECT_NE(exec_error_of("deadline_phase = 1.0\n").find("deadline_phase"), std::string::npos);
}

}  // namespace
