// End-to-end: the exo binary runs the firmware loop against simulated CiA 402 drives over the
// virtual bus. Independent checks: the JSON is parsed by Python's json module, the CAN log by
// can-utils' log2long, and the SYNC period is measured from the log.
#include <gtest/gtest.h>

#include "shell_capture.hpp"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {
using exo::test::sh;
bool have_python() { return std::system("/usr/bin/python3 -c 'import json' 2>/dev/null") == 0; }
}  // namespace

TEST(HalRun, VirtualBusRunWritesSummaryAndCandumpLog) {
  const fs::path out = fs::temp_directory_path() / "exo_hal_run";
  fs::remove_all(out);
  int rc = -1;
  const std::string log =
      sh(std::string(EXO_BIN) + " run --hal spex --bus virtual --duration 0.5 --out " +
             out.string() + " 2>&1",
         &rc);
  ASSERT_EQ(rc, 0) << log;
  ASSERT_TRUE(fs::exists(out / "summary.json")) << log;
  ASSERT_TRUE(fs::exists(out / "can.log"));
  if (!have_python())
    GTEST_SKIP() << "/usr/bin/python3 absent: cannot parse summary.json independently";
  const std::string py =
      "/usr/bin/python3 -c \"import json,sys; s=json.load(open('" +
      (out / "summary.json").string() +
      "')); print(int(s['drives_enabled']), s['frames_tx'], s['frames_rx'], len(s['faults']), "
      "s['allocations_in_loop'], s['ticks'], int(s['alloc_guard_installed']))\"";
  std::istringstream in(sh(py));
  int enabled = 0, nfaults = -1, hooked = 0;
  long tx = 0, rx = 0, alloc = -1, ticks = 0;
  ASSERT_TRUE(in >> enabled >> tx >> rx >> nfaults >> alloc >> ticks >> hooked) << sh(py);
  EXPECT_EQ(enabled, 1);
  EXPECT_EQ(ticks, 500);
  EXPECT_EQ(nfaults, 0);
  EXPECT_EQ(hooked, 1);
  EXPECT_EQ(alloc, 0);
  // Per tick: SYNC + RPDO1 out, TPDO1 + TPDO2 in (one drive), plus start-up SDO traffic.
  EXPECT_GE(tx, 2 * ticks);
  EXPECT_GE(rx, 2 * ticks);
}

TEST(HalRun, CanLogIsCandumpFormatWithSyncAtControlRate) {
  const fs::path out = fs::temp_directory_path() / "exo_hal_run_log";
  fs::remove_all(out);
  int rc = -1;
  sh(std::string(EXO_BIN) + " run --hal spex --bus virtual --duration 0.2 --out " + out.string(),
     &rc);
  ASSERT_EQ(rc, 0);
  std::ifstream f(out / "can.log");
  std::string line;
  std::vector<double> sync_t;
  std::size_t lines = 0;
  while (std::getline(f, line)) {
    ++lines;
    double t = 0;
    char iface[32], frame[64];
    ASSERT_EQ(std::sscanf(line.c_str(), "(%lf) %31s %63s", &t, iface, frame), 3) << line;
    if (std::string(frame) == "080#") sync_t.push_back(t);
  }
  ASSERT_GT(sync_t.size(), 190u);
  for (std::size_t i = 1; i < sync_t.size(); ++i)
    EXPECT_NEAR(sync_t[i] - sync_t[i - 1], 1e-3, 2e-6) << "SYNC " << i;
  if (std::system("command -v log2long >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "can-utils log2long not installed";
  const std::string longfmt = sh("log2long < " + (out / "can.log").string());
  std::size_t n = 0;
  for (char c : longfmt) n += c == '\n';
  EXPECT_EQ(n, lines);  // log2long converted every line
  EXPECT_NE(longfmt.find("080   [0]"), std::string::npos);
}
