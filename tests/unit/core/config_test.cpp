#include "exo/core/config.hpp"

#include <gtest/gtest.h>

#include <string>

namespace {
using exo::cfg::ConfigError;
using exo::cfg::Document;

constexpr exo::cfg::Num kAlpha{"alpha", "-", 0.01, 0.99, 0.8, "fractional order", "paper Table II"};
constexpr exo::cfg::Int kN{"n", "-", 1, 100, 25, "basis count"};
constexpr exo::cfg::Str kMethod{"method", "bdf", "integrator", "bdf|adams"};

std::string error_of(const std::string& text) {
  try {
    auto doc = Document::parse(text, "test.toml");
    auto root = doc.root();
    auto s = root.section("ctl", true);
    (void)s.get(kAlpha);
    (void)s.get(kN);
    (void)s.get(kMethod);
    s.finish();
    root.finish();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Config, DefaultsWhenKeysAbsent) {
  auto doc = Document::parse("[ctl]\n", "t.toml");
  auto s = doc.root().section("ctl");
  EXPECT_DOUBLE_EQ(s.get(kAlpha), 0.8);
  EXPECT_EQ(s.get(kN), 25);
  EXPECT_EQ(s.get(kMethod), "bdf");
}

TEST(Config, ReadsValuesIntegersAsNumbers) {
  auto doc = Document::parse("[ctl]\nalpha = 0.5\nn = 10\nmethod = \"adams\"\n", "t.toml");
  auto s = doc.root().section("ctl");
  EXPECT_DOUBLE_EQ(s.get(kAlpha), 0.5);
  EXPECT_EQ(s.get(kN), 10);
  EXPECT_EQ(s.get(kMethod), "adams");
}

TEST(Config, OutOfRangeNamesFileLineKeyAndRange) {
  const auto e = error_of("[ctl]\n\nalpha = 1.7\n");
  EXPECT_NE(e.find("test.toml:3"), std::string::npos) << e;
  EXPECT_NE(e.find("'ctl.alpha'"), std::string::npos) << e;
  EXPECT_NE(e.find("[0.01, 0.99]"), std::string::npos) << e;
}

TEST(Config, UnknownKeyIsAnError) {
  const auto e = error_of("[ctl]\nalpha = 0.5\nalhpa = 0.4\n");
  EXPECT_NE(e.find("unknown key 'ctl.alhpa'"), std::string::npos) << e;
  EXPECT_NE(e.find("test.toml:3"), std::string::npos) << e;
}

TEST(Config, UnknownTableIsAnError) {
  const auto e = error_of("[ctl]\n[ctrl]\nalpha = 1\n");
  EXPECT_NE(e.find("unknown key 'ctrl'"), std::string::npos) << e;
}

TEST(Config, WrongTypeAndEnum) {
  EXPECT_NE(error_of("[ctl]\nalpha = \"x\"\n").find("must be a number"), std::string::npos);
  EXPECT_NE(error_of("[ctl]\nn = 2.5\n").find("must be an integer"), std::string::npos);
  EXPECT_NE(error_of("[ctl]\nmethod = \"rk4\"\n").find("not one of bdf|adams"), std::string::npos);
}

TEST(Config, MissingRequiredTable) {
  EXPECT_NE(error_of("").find("missing required table [ctl]"), std::string::npos);
}

TEST(Config, SyntaxErrorHasLine) {
  const auto e = error_of("[ctl]\nalpha = = 2\n");
  EXPECT_NE(e.find("test.toml:2"), std::string::npos) << e;
}

TEST(Config, SchemaRecorderListsEverySpec) {
  exo::cfg::SchemaRecorder rec;
  auto doc = Document::schema(rec);
  auto s = doc.root().section("ctl");
  (void)s.get(kAlpha);
  (void)s.get(kN);
  ASSERT_EQ(rec.rows().size(), 2u);
  EXPECT_EQ(rec.rows()[0].key, "ctl.alpha");
  EXPECT_NE(rec.markdown().find("paper Table II"), std::string::npos);
}
