// The RT path of the full strategy allocates nothing, and virtual-time runs are deterministic.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "exo/core/alloc_guard.hpp"
#include "exo/firmware/sim_run.hpp"

namespace {
namespace fs = std::filesystem;

exo::firmware::SimRunOptions options(const char* scenario, double duration) {
  exo::firmware::SimRunOptions o;
  o.scenario = fs::path(EXO_CONFIG_DIR) / "scenarios" / scenario;
  o.config_dir = EXO_CONFIG_DIR;
  o.duration_s = duration;
  o.progress = false;
  o.plots = false;
  return o;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}
}  // namespace

TEST(StrategyRtPath, ZeroAllocationsOverFullTicksWithCycleBoundariesAndPolicySwitches) {
  ASSERT_TRUE(exo::alloc_guard::installed());
  // 0.2 Hz for 150 s: 150 000 ticks, ~30 gait cycles: feature extraction, then PI²-CMA batches
  // whose policies the RT tick takes at cycle boundaries.
  auto o = options("exp2_0p2hz.toml", 150.0);
  const auto r = exo::firmware::run_sim(o);
  EXPECT_GE(r.exec.ticks, 100000u);
  EXPECT_GE(r.cycles.size(), 20u);
  EXPECT_GE(r.fig.learner.rollouts_run, 5u)
      << "no policy switch happened: the test would prove little";
  EXPECT_EQ(r.allocations_in_loop, 0u);
  EXPECT_EQ(r.telemetry_dropped, 0u);
  EXPECT_EQ(r.reports_dropped, 0u);
}

TEST(StrategyRtPath, SameSeedGivesBitIdenticalLogs) {
  const fs::path base = fs::temp_directory_path() / "exo_determinism";
  auto a = options("exp2_0p2hz.toml", 80.0);
  a.out = base / "a";
  auto b = a;
  b.out = base / "b";
  const auto ra = exo::firmware::run_sim(a);
  exo::firmware::write_sim_outputs(a, ra);
  const auto rb = exo::firmware::run_sim(b);
  exo::firmware::write_sim_outputs(b, rb);
  const std::string ta = slurp(a.out / "ticks.csv"), tb = slurp(b.out / "ticks.csv");
  ASSERT_GT(ta.size(), 100000u);
  EXPECT_TRUE(ta == tb) << "ticks.csv differs between two runs with the same seed";
  EXPECT_EQ(slurp(a.out / "cycles.csv"), slurp(b.out / "cycles.csv"));
  // A different seed changes the run (the test could fail).
  auto c = a;
  c.out = base / "c";
  c.seed = 12345;
  const auto rc = exo::firmware::run_sim(c);
  exo::firmware::write_sim_outputs(c, rc);
  EXPECT_NE(ta, slurp(c.out / "ticks.csv"));
  fs::remove_all(base);
}
