// Inputs on which toml++ 3.3.0 reaches an assumption it compiles to __builtin_unreachable() in
// release builds (undefined behaviour): found by tests/fuzz/fuzz_config in the ASan tree, where
// assertions are on. The pre-lexer in core/src/config.cpp must refuse them with file:line:col,
// and must keep accepting the valid TOML around them.
#include <gtest/gtest.h>

#include <string>

#include "exo/core/config.hpp"

namespace {
std::string parse_error(const std::string& text) {
  try {
    (void)exo::cfg::Document::parse(text, "g.toml");
  } catch (const exo::cfg::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(ConfigTomlGuard, FuzzerCrashInputsAreRefusedWithLineAndColumn) {
  // fuzz_config crash-3128c7d0: control characters as the first key character of a header.
  const std::string a = parse_error("[\x01\x15vety]\nramp_time = 0.005\n");
  EXPECT_NE(a.find("g.toml:1:2:"), std::string::npos) << a;
  EXPECT_NE(a.find("table header must start with a key"), std::string::npos) << a;
  // fuzz_config_loaders crash-393b9189: a third '[' where the key of [[array]] must start.
  const std::string b = parse_error("safety = 3\n[[[safety2]]\na = 1\n");
  EXPECT_NE(b.find("g.toml:2:3:"), std::string::npos) << b;
  EXPECT_NE(b.find("table header must start with a key"), std::string::npos) << b;
  EXPECT_NE(parse_error("[ =]\n").find("g.toml:1:3:"), std::string::npos);
  EXPECT_NE(parse_error("[[ .a]]\n").find("g.toml:1:4:"), std::string::npos);
}

TEST(ConfigTomlGuard, ControlCharactersAreRefusedEverywhereButTabCrLf) {
  for (const char* bad :
       {"a = \"x\x02y\"\n", "# c\x1b[0m\na = 1\n", "a = 1\x7f\n", "a = 'x\x0cy'\n"}) {
    EXPECT_NE(parse_error(bad).find("control character"), std::string::npos) << bad;
  }
  EXPECT_EQ(parse_error("a\t=\t1\r\n# tab\tcomment\r\nb = \"x\ty\"\n"), "");
}

TEST(ConfigTomlGuard, ValidHeadersAndNestedArraysStillParse) {
  EXPECT_EQ(parse_error("[a]\n[ b ]\n[\"q k\"]\n['lit']\n[[arr]]\n[[ arr2 ]]\n[a.b-c_1]\n"
                        "x = [\n  [1, 2],\n  [ [3], [4] ],\n]\ny = [[1], [2]]\n"),
            "");
  // Not UB, so left to toml++'s own errors: an empty header is still an error.
  EXPECT_NE(parse_error("[]\n"), "");
}
}  // namespace

namespace {
TEST(ConfigTomlGuard, AnyTomlPreconditionFailureIsAConfigErrorNotUndefinedBehaviour) {
  // fuzz_config: toml++ assumes a digit after the 'T' of a date-time (parse_time). Not caught
  // by the lexer: the throwing TOML_ASSERT in core/src/config.cpp turns it into an error.
  const std::string e = parse_error("[a.b]\nk = 1979-05-27Tiner07:32:00Z\n");
  EXPECT_NE(e.find("g.toml"), std::string::npos) << e;
  EXPECT_FALSE(e.empty());
}
}  // namespace
