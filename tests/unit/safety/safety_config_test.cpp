// config/safety.toml loads; every bad value / unknown key is rejected naming file:line:key.
#include <fstream>
#include <sstream>
#include <string>

#include "exo/core/config.hpp"
#include "safety_rig.hpp"

namespace exo::core::test {
namespace {
using exo::cfg::ConfigError;

std::string error_of(const std::string& text) {
  try {
    auto doc = exo::cfg::Document::parse(text, "safety.toml");
    auto root = doc.root();
    auto s = root.section("safety", true);
    (void)load_safety(s);
    root.finish();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

void expect_error(const std::string& text, const std::string& where, const std::string& what) {
  const auto e = error_of(text);
  EXPECT_NE(e.find(where), std::string::npos) << "text:\n" << text << "error: " << e;
  EXPECT_NE(e.find(what), std::string::npos) << "text:\n" << text << "error: " << e;
}

TEST(SafetyConfig, ShippedFileLoadsAndStatesTheDefaults) {
  const SafetyLimits l = load_safety_file(std::string(EXO_CONFIG_DIR) + "/safety.toml");
  const SafetyLimits d{};
  EXPECT_DOUBLE_EQ(l.joint_min_rad, d.joint_min_rad);
  EXPECT_DOUBLE_EQ(l.joint_max_rad, d.joint_max_rad);
  EXPECT_DOUBLE_EQ(l.velocity_max_rad_s, d.velocity_max_rad_s);
  EXPECT_DOUBLE_EQ(l.torque_max_nm, d.torque_max_nm);
  EXPECT_DOUBLE_EQ(l.measured_torque_max_nm, d.measured_torque_max_nm);
  EXPECT_DOUBLE_EQ(l.torque_rate_max_nm_s, d.torque_rate_max_nm_s);
  EXPECT_DOUBLE_EQ(l.interaction_force_max_n, d.interaction_force_max_n);
  EXPECT_EQ(l.stale_ticks_max, d.stale_ticks_max);
  EXPECT_EQ(l.overrun_window_ticks, d.overrun_window_ticks);
  EXPECT_EQ(l.overruns_max_per_window, d.overruns_max_per_window);
  EXPECT_EQ(l.learner_heartbeat_timeout_ticks, d.learner_heartbeat_timeout_ticks);
  EXPECT_EQ(l.estop_source, d.estop_source);
  EXPECT_DOUBLE_EQ(l.ramp_time_s, d.ramp_time_s);
  EXPECT_DOUBLE_EQ(l.grant_range_margin_rad, d.grant_range_margin_rad);
  EXPECT_EQ(l.stuck_samples_max, 50u);  // on in the shipped file (struct default: off)
  EXPECT_DOUBLE_EQ(l.stuck_motion_min_rad_s, d.stuck_motion_min_rad_s);
  EXPECT_NO_THROW(l.validate());
  // Defaults in the loader (empty table) agree with the struct's.
  auto doc = exo::cfg::Document::parse("[safety]\n", "empty.toml");
  auto s = doc.root().section("safety");
  const SafetyLimits e = load_safety(s);
  EXPECT_DOUBLE_EQ(e.joint_max_rad, d.joint_max_rad);
  EXPECT_DOUBLE_EQ(e.ramp_time_s, d.ramp_time_s);
  EXPECT_EQ(e.stale_ticks_max, d.stale_ticks_max);
}

TEST(SafetyConfig, ShippedFileHasEveryKey) {
  std::ifstream in(std::string(EXO_CONFIG_DIR) + "/safety.toml");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  for (const char* k : {"joint_min_rad", "joint_max_rad", "velocity_max_rad_s", "torque_max_nm",
                        "measured_torque_max_nm", "torque_rate_max_nm_s", "interaction_force_max_n",
                        "stale_ticks_max", "overrun_window_ticks", "overruns_max_per_window",
                        "learner_heartbeat_timeout_ticks", "estop_source", "ramp_time_s",
                        "grant_range_margin_rad", "stuck_samples_max", "stuck_motion_min_rad_s"}) {
    EXPECT_NE(text.find(std::string("\n") + k + " = "), std::string::npos) << k;
  }
}

TEST(SafetyConfig, ValuesAreRead) {
  auto doc = exo::cfg::Document::parse(
      "[safety]\nvelocity_max_rad_s = 3\nramp_time_s = 0.002\nestop_source = \"hal\"\n"
      "stale_ticks_max = 7\n",
      "t.toml");
  auto s = doc.root().section("safety");
  const SafetyLimits l = load_safety(s);
  EXPECT_DOUBLE_EQ(l.velocity_max_rad_s, 3.0);
  EXPECT_DOUBLE_EQ(l.ramp_time_s, 0.002);
  EXPECT_EQ(l.estop_source, EstopSource::kHal);
  EXPECT_EQ(l.stale_ticks_max, 7u);
  SafetySupervisor sup(l, kDt);
  EXPECT_EQ(sup.ramp_ticks(), 2u);
}

TEST(SafetyConfig, OutOfRangeValuesNameFileLineKey) {
  expect_error("[safety]\n\nramp_time_s = 0.02\n", "safety.toml:3", "'safety.ramp_time_s'");
  expect_error("[safety]\nramp_time_s = -0.001\n", "safety.toml:2", "out of range");
  expect_error("[safety]\nvelocity_max_rad_s = 0\n", "safety.toml:2",
               "'safety.velocity_max_rad_s'");
  expect_error("[safety]\ntorque_max_nm = 1e9\n", "safety.toml:2", "'safety.torque_max_nm'");
  expect_error("[safety]\ninteraction_force_max_n = nan\n", "safety.toml:2",
               "'safety.interaction_force_max_n'");
  expect_error("[safety]\ntorque_rate_max_nm_s = inf\n", "safety.toml:2",
               "'safety.torque_rate_max_nm_s'");
  expect_error("[safety]\nstale_ticks_max = -1\n", "safety.toml:2", "'safety.stale_ticks_max'");
  expect_error("[safety]\noverruns_max_per_window = 64\n", "safety.toml:2",
               "'safety.overruns_max_per_window'");
  expect_error("[safety]\nlearner_heartbeat_timeout_ticks = 0\n", "safety.toml:2",
               "'safety.learner_heartbeat_timeout_ticks'");
}

TEST(SafetyConfig, WrongTypesAreRejected) {
  expect_error("[safety]\nstale_ticks_max = 2.5\n", "safety.toml:2", "must be an integer");
  expect_error("[safety]\njoint_max_rad = \"1.9\"\n", "safety.toml:2", "must be a number");
  expect_error("[safety]\nestop_source = 1\n", "safety.toml:2", "must be a string");
  expect_error("[safety]\nestop_source = \"none\"\n", "safety.toml:2", "is not one of");
}

TEST(SafetyConfig, CrossFieldChecksNameTheKey) {
  expect_error("[safety]\njoint_min_rad = 0.4\njoint_max_rad = 0.3\n", "safety.toml:3",
               "'safety.joint_max_rad' must be greater");
  expect_error("[safety]\ntorque_max_nm = 50\nmeasured_torque_max_nm = 40\n", "safety.toml:3",
               "'safety.measured_torque_max_nm'");
}

TEST(SafetyConfig, UnknownKeysAndTablesAreRejected) {
  expect_error("[safety]\nramp_time_s = 0.005\nramp_time = 0.005\n", "safety.toml:3",
               "unknown key 'safety.ramp_time'");
  expect_error("[safety]\n[other]\nx = 1\n", "safety.toml", "unknown key 'other'");
  expect_error("[safety.sub]\nx = 1\n", "safety.toml", "unknown key 'safety.sub'");
  expect_error("[safty]\n", "safety.toml", "missing required table [safety]");
  expect_error("safety = 3\n", "safety.toml:1", "must be a table");
}

TEST(SafetyConfig, LoadFileReportsSyntaxErrorsWithLineAndColumn) {
  const std::string p = ::testing::TempDir() + "/bad_safety.toml";
  {
    std::ofstream o(p);
    o << "[safety]\nramp_time_s = = 3\n";
  }
  try {
    (void)load_safety_file(p);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("bad_safety.toml:2:"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace exo::core::test

// Regression for the fuzzer finding in toml++ 3.3.0 (UB on some non-ASCII code points where it
// tests for whitespace): such text is now a ConfigError with file:line:col; non-ASCII inside
// comments and strings still parses.
namespace exo::core::test {
namespace {
std::string parse_error(const std::string& text) {
  try {
    (void)exo::cfg::Document::parse(text, "u.toml");
  } catch (const exo::cfg::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(ConfigUnicode, NonAsciiOutsideStringsIsRejectedWithLineAndColumn) {
  // The fuzzer's crash input: BOM, a bare key containing U+00E9.
  EXPECT_NE(parse_error("\xef\xbb\xbfment \xc3\xa9\nramp_time_s = 0.0\n").find("u.toml:1:9:"),
            std::string::npos);
  EXPECT_NE(parse_error("a = 1\n\xce\xb8 = 2\n").find("u.toml:2:1:"), std::string::npos);
  // marzer/tomlplusplus#190: U+00A7 after a line-ending backslash.
  EXPECT_NE(parse_error("s = \"\"\"\\\n\xc2\xa7\"\"\"\n").find("line-ending backslash"),
            std::string::npos);
  EXPECT_NE(parse_error("s = \"\"\"\\\xc2\xa7\"\"\"\n").find("after a backslash"),
            std::string::npos);
  EXPECT_FALSE(parse_error("x = 1 \xc2\xa0\n").empty());
}

TEST(ConfigUnicode, NonAsciiInCommentsAndStringsStillParses) {
  EXPECT_EQ(parse_error("# θ̇ · λ ° é\nk = 1.0 # α\ns = \"é\"\nl = 'θ'\n"
                        "m = \"\"\"\né\"\"\"\nn = '''θ'''\no = \"\"\"x\\\n  y é\"\"\"\n"
                        "p = \"\"\"a\"\"\"\"\nq = 'é' # \"\n"),
            "");
  for (const char* f : {"control.toml", "executive.toml", "safety.toml"}) {
    const std::string p = std::string(EXO_CONFIG_DIR) + "/" + f;
    EXPECT_NO_THROW((void)exo::cfg::Document::load(p)) << p;
  }
}
}  // namespace
}  // namespace exo::core::test

namespace exo::core::test {
namespace {
TEST(ConfigUnicode, QuoteInsideABareValueTokenIsNotAString) {
  // Second fuzzer finding: toml++ reads `1"\u00e` + U+01DC as one bad value token and tests the
  // non-ASCII code point for whitespace (UB). The lexer must not treat that quote as a string.
  const std::string e =
      parse_error("[safety]\nstale_tick= 9223372036854\"\\u00e\xc7\x9ct\"\nb = true\n");
  EXPECT_NE(e.find("u.toml:2:"), std::string::npos) << e;
  EXPECT_NE(e.find("non-ASCII"), std::string::npos) << e;
  EXPECT_NE(parse_error("x = 1.\"\xc3\xa9\"\n").find("non-ASCII"), std::string::npos);
  EXPECT_NE(parse_error("x = true\xc3\xa9\n").find("non-ASCII"), std::string::npos);
  EXPECT_NE(parse_error("x = [\n 1\"\xc3\xa9\"]\n").find("non-ASCII"), std::string::npos);
  // Valid TOML with non-ASCII strings in every position a string may start.
  EXPECT_EQ(parse_error("a=\"\xc3\xa9\"\nb.\"\xc3\xa9\" = 1\n\"\xc3\xa9\" = 2\n"
                        "c = [\"\xc3\xa9\",\n  '\xc3\xa9', [\"\xc3\xa9\"]]\nd = {x=\"\xc3\xa9\", "
                        "\"\xc3\xa9\" = 1}\n[t.\"\xc3\xa9\"]\n[[u]]\ne = 1 # \xc3\xa9\n"),
            "");
}
}  // namespace
}  // namespace exo::core::test
