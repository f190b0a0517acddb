// Soak (label `soak`): one hour of simulated time (3.6 M ticks) of the full strategy on
// exp2_0p2hz through run_sim, in virtual time. Asserts no overrun, no NaN/Inf in the telemetry,
// zero allocations on the RT thread, and no growth of the resident set after warm-up.
// EXO_SOAK_S overrides the simulated duration (ci/soak.sh: 24 h), EXO_SOAK_LOG_EVERY the
// telemetry decimation.
#include <gtest/gtest.h>

#include <unistd.h>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "exo/firmware/sim_run.hpp"

namespace {
namespace fs = std::filesystem;

double env_or(const char* name, double dflt) {
  const char* v = std::getenv(name);
  return v != nullptr && *v != '\0' ? std::atof(v) : dflt;
}

// Resident set size in bytes (second field of /proc/self/statm, in pages).
long rss_bytes() {
  std::ifstream f("/proc/self/statm");
  long size = 0, resident = 0;
  f >> size >> resident;
  return resident * sysconf(_SC_PAGESIZE);
}

TEST(Soak, FullStrategyForAnHourOfSimulatedTime) {
  const double duration = env_or("EXO_SOAK_S", 3600.0);
  const auto log_every = static_cast<std::uint32_t>(env_or("EXO_SOAK_LOG_EVERY", 10.0));
  const fs::path out = fs::temp_directory_path() / ("exo_soak_" + std::to_string(getpid()));
  exo::firmware::SimRunOptions o;
  o.scenario = fs::path(EXO_CONFIG_DIR) / "scenarios" / "exp2_0p2hz.toml";
  o.config_dir = EXO_CONFIG_DIR;
  o.duration_s = duration;
  o.progress = false;
  o.plots = false;
  o.log_every = log_every;
  o.out = out;  // ticks.csv: the telemetry, scanned for NaN/Inf below

  // RSS sampled from a side thread (wall time) while the run goes on.
  std::vector<std::pair<double, long>> samples;
  std::mutex mu;
  std::atomic<bool> done{false};
  const auto t0 = std::chrono::steady_clock::now();
  std::thread sampler([&] {
    while (!done.load()) {
      const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      {
        std::lock_guard<std::mutex> g(mu);
        samples.emplace_back(t, rss_bytes());
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  });
  const auto r = exo::firmware::run_sim(o);
  done.store(true);
  sampler.join();

  const auto n_expected = static_cast<std::uint64_t>(std::llround(duration * 1000.0));
  EXPECT_EQ(r.exec.ticks, n_expected);
  EXPECT_EQ(r.exec.overruns, 0u) << "virtual time never overruns";
  EXPECT_EQ(r.exec.skipped_periods, 0u);
  EXPECT_FALSE(r.exec.overrun_limit_tripped);
  EXPECT_EQ(r.allocations_in_loop, 0u);
  EXPECT_EQ(r.telemetry_dropped, 0u);
  EXPECT_EQ(r.reports_dropped, 0u);
  EXPECT_EQ(r.fault_reason, "none") << "the supervisor tripped at tick " << r.fault_tick;
  EXPECT_GT(r.cycles.size(), static_cast<std::size_t>(duration * 0.2 * 0.9));

  // Telemetry: every logged record, every field, finite.
  std::ifstream csv(out / "ticks.csv");
  ASSERT_TRUE(csv.good());
  std::string line;
  std::getline(csv, line);  // header
  std::uint64_t rows = 0, bad = 0;
  while (std::getline(csv, line)) {
    ++rows;
    for (std::size_t p = 0; p < line.size(); ++p) {
      const char c = static_cast<char>(line[p] | 0x20);
      if (c == 'n' || c == 'i') {  // "nan", "inf", "-nan", "infinity"
        ++bad;
        break;
      }
    }
  }
  EXPECT_EQ(rows, n_expected / log_every);
  EXPECT_EQ(bad, 0u) << "records with NaN/Inf in the telemetry";
  for (const auto& c : r.cycles) {
    ASSERT_TRUE(std::isfinite(c.report.cost) && std::isfinite(c.report.rms_force_n))
        << "cycle " << c.report.cycle;
  }

  // Resident memory: the maximum over the last fifth of the run against the maximum over the
  // second fifth (after warm-up: model loaded, rings and logs allocated, CVODE set up).
  ASSERT_GE(samples.size(), 10u);
  const double t_end = samples.back().first;
  long warm = 0, late = 0;
  for (const auto& [t, rss] : samples) {
    if (t >= 0.2 * t_end && t < 0.4 * t_end) warm = std::max(warm, rss);
    if (t >= 0.8 * t_end) late = std::max(late, rss);
  }
  const double growth_kib = static_cast<double>(late - warm) / 1024.0;
  // The learner's own logs grow by design (non-RT, one CycleLog per gait cycle, one UpdateLog
  // per update): from the warm-up window (≤ 0.4 of the run) to the end that is at most 0.8 of
  // the cycles. A std::vector grows geometrically, so its capacity (what the RSS sees once the
  // pages are touched) can be up to twice its size: the bound is twice the log, plus 256 KiB of
  // allocator slack; anything beyond is counted as a leak. (With the bound at one log this test
  // failed once on a loaded box: 2148 KiB against 1483, 940 KiB in the runs around it.)
  const double log_kib = 2.0 * 0.8 * static_cast<double>(r.cycles.size()) *
                         static_cast<double>(sizeof(exo::strategy::CycleLog)) / 1024.0;
  std::printf(
      "soak: %.0f s simulated (%llu ticks) in %.1f s wall (%.0fx), overruns %llu, RT allocations "
      "%llu, telemetry rows %llu (NaN/Inf %llu), RSS after warm-up %.1f MiB, at the end %.1f "
      "MiB, growth %.0f KiB (learner cycle log <= %.0f KiB, %zu B per cycle), cycles %zu, "
      "updates %u, state %s\n",
      r.sim_s, static_cast<unsigned long long>(r.exec.ticks), r.wall_s, r.sim_s / r.wall_s,
      static_cast<unsigned long long>(r.exec.overruns),
      static_cast<unsigned long long>(r.allocations_in_loop), static_cast<unsigned long long>(rows),
      static_cast<unsigned long long>(bad), static_cast<double>(warm) / 1048576.0,
      static_cast<double>(late) / 1048576.0, growth_kib, log_kib, sizeof(exo::strategy::CycleLog),
      r.cycles.size(), r.fig.learner.updates, r.safety_state.c_str());
  EXPECT_LT(growth_kib, log_kib + 256.0);
  fs::remove_all(out);
}

}  // namespace
