// Test support for the integration tests that drive the `exo` executable: run a shell command,
// return its standard output, optionally its wait status.
#pragma once

#include <cstdio>
#include <string>

namespace exo::test {
inline std::string sh(const std::string& cmd, int* rc = nullptr) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return out;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  const int r = pclose(p);
  if (rc) *rc = r;
  return out;
}
}  // namespace exo::test
