// libFuzzer: arbitrary bytes as a TOML config. The contract is that parsing and loading either
// succeed or throw exo::cfg::ConfigError with a message naming the file; anything else (another
// exception, a crash, ASan/UBSan report) is a bug. Limits that load must also construct.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "exo/core/config.hpp"
#include "exo/core/safety_supervisor.hpp"

namespace {
using namespace exo::cfg;

void must_name_file(const ConfigError& e) {
  if (std::string_view(e.what()).find("fuzz.toml") == std::string_view::npos) {
    std::fprintf(stderr, "ConfigError without the file name: %s\n", e.what());
    std::abort();
  }
}

template <class F>
void attempt(F&& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    must_name_file(e);
  }
}

// Asks every getter for every key of the table: exercises each type check and range check.
void walk(Section& s, int depth) {
  if (depth > 8) return;
  for (const std::string& k : s.keys()) {
    attempt([&] { (void)s.get(Num{k, "u", -1e3, 1e3, 0.0, "n"}); });
    attempt([&] { (void)s.get(Int{k, "u", -1000, 1000, 0, "i"}); });
    attempt([&] { (void)s.get(Bool{k, false, "b"}); });
    attempt([&] { (void)s.get(Str{k, "a", "s", "a|b|c"}); });
    attempt([&] { (void)s.get(Str{k, "", "s"}); });
    attempt([&] { (void)s.get(NumList{k, "u", -1e3, 1e3, 0, 16, "l"}); });
    attempt([&] {
      auto sub = s.section(k);
      walk(sub, depth + 1);
      sub.finish();
    });
    attempt([&] {
      for (auto& sub : s.sections(k)) walk(sub, depth + 1);
    });
  }
  attempt([&] { s.finish(); });
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    auto doc = Document::parse(text, "fuzz.toml");
    // 1. The real loader, as the app uses it.
    attempt([&] {
      auto root = doc.root();
      auto s = root.section("safety", true);
      const exo::core::SafetyLimits l = exo::core::load_safety(s);
      root.finish();
      // Whatever the loader accepts must be a valid supervisor configuration.
      try {
        exo::core::SafetySupervisor sup(l, 0.001);
        (void)sup;
      } catch (const std::exception& e) {
        std::fprintf(stderr, "load_safety accepted limits that validate() rejects: %s\n", e.what());
        std::abort();
      }
    });
    // 2. A generic walk over whatever the document holds.
    auto root = doc.root();
    walk(root, 0);
  } catch (const ConfigError& e) {
    must_name_file(e);
  }
  return 0;
}
