// A string for a JSON string literal in the summaries the apps write (summary.json,
// ablation.json, run.json): quotes and backslashes escaped, control characters dropped (names,
// paths and --set assignments never carry them on purpose).
#pragma once

#include <string>
#include <string_view>

namespace exo::firmware {

inline std::string json_escape(std::string_view s) {
  std::string o;
  for (const char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    if (static_cast<unsigned char>(c) >= 0x20) o += c;
  }
  return o;
}

}  // namespace exo::firmware
