// libFuzzer: arbitrary bytes through every loader registered with `exo params`
// (apps/exo/params_*.cpp are compiled into this target). Each loader must load or throw
// exo::cfg::ConfigError; any other exception escapes and libFuzzer reports it as a crash.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "exo/core/config.hpp"
#include "param_registry.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    auto doc = exo::cfg::Document::parse(text, "fuzz.toml");
    for (const auto& entry : exo::app::param_loaders()) {
      try {
        auto root = doc.root();
        entry.describe(root);
      } catch (const exo::cfg::ConfigError&) {
      }
    }
  } catch (const exo::cfg::ConfigError&) {
  }
  return 0;
}
