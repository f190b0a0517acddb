// Per-tick overheads of the executive and its wait-free channels (virtual clock, so no sleeping:
// what is measured is the executive's own bookkeeping around an empty tick).
#include <benchmark/benchmark.h>

#include <cstdint>
#include <memory>

#include "exo/core/executive.hpp"
#include "exo/core/jitter_stats.hpp"
#include "exo/core/spsc_ring.hpp"
#include "exo/core/triple_buffer.hpp"
#include "exo/core/virtual_clock.hpp"

namespace {
using namespace exo::core;

struct Empty final : RtTask {
  void tick(const TickContext& c) noexcept override { benchmark::DoNotOptimize(c.index); }
};

void BM_ExecutiveVirtualTick(benchmark::State& st) {
  VirtualClock clock;
  ExecutiveConfig cfg;
  cfg.watchdog_timeout_ns = 0;
  Executive ex(cfg, clock);
  Empty t;
  constexpr std::uint64_t kTicks = 100000;
  for (auto _ : st) {
    const RunReport rep = ex.run(t, nullptr, kTicks);
    benchmark::DoNotOptimize(rep.ticks);
  }
  st.SetItemsProcessed(static_cast<std::int64_t>(st.iterations()) *
                       static_cast<std::int64_t>(kTicks));
}
// Real time: the ticks run on the executive's own thread, not the benchmark thread.
BENCHMARK(BM_ExecutiveVirtualTick)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SpscPushPop(benchmark::State& st) {
  auto r = std::make_unique<SpscRing<std::uint64_t, 1024>>();
  std::uint64_t v = 0;
  for (auto _ : st) {
    r->try_push(v);
    r->try_pop(v);
    benchmark::DoNotOptimize(v);
  }
}
BENCHMARK(BM_SpscPushPop);

struct Policy {
  double w[32];
};
void BM_TripleBufferPublishAcquire(benchmark::State& st) {
  TripleBuffer<Policy> tb;
  Policy p{};
  for (auto _ : st) {
    tb.publish(p);
    benchmark::DoNotOptimize(tb.acquire().w[0]);
  }
}
BENCHMARK(BM_TripleBufferPublishAcquire);

void BM_JitterRecord(benchmark::State& st) {
  JitterStats js;
  std::int64_t ns = 0;
  for (auto _ : st) {
    js.record(ns);
    ns = (ns + 7919) % 3'000'000;
  }
}
BENCHMARK(BM_JitterRecord);

}  // namespace
