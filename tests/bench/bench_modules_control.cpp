// One TDE-CFONTSM step per iteration (config defaults: GL window 1200 samples = 1.2 s), fed a
// 0.2 Hz knee reference with a small tracking error so every branch does real work.
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <numbers>

#include "exo/control/gl_fractional.hpp"
#include "exo/control/sensitivity_amplification.hpp"
#include "exo/control/tde_cfontsm.hpp"

namespace {
using namespace exo::control;

void run_tde(benchmark::State& state, std::size_t window) {
  TdeCfontsmParams p;
  p.gl_window = window;
  auto ctl = std::make_unique<TdeCfontsm>(p);
  ctl->reset(0.0, 0.0);
  constexpr double a = 0.5236, w = 2.0 * std::numbers::pi * 0.2, h = 1e-3;
  // Precomputed inputs (one cycle) so the benchmark times the controller, not std::cos.
  constexpr std::size_t n = 5000;
  auto in = std::make_unique<ControlInput[]>(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * h;
    const double qd = a * (1 - std::cos(w * t));
    in[k] = {qd, a * w * std::sin(w * t), a * w * w * std::cos(w * t), qd - 1e-3 * std::sin(3 * t),
             a * w * std::sin(w * t)};
  }
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(ctl->step(in[k]));
    k = (k + 1 == n) ? 0 : k + 1;
  }
  state.counters["window"] = static_cast<double>(window);
}

void BM_TdeCfontsmStep(benchmark::State& state) { run_tde(state, TdeCfontsmParams{}.gl_window); }
BENCHMARK(BM_TdeCfontsmStep);

// Window sweep: cost is linear in the GL memory length.
void BM_TdeCfontsmStepWindow(benchmark::State& state) {
  run_tde(state, static_cast<std::size_t>(state.range(0)));
}
BENCHMARK(BM_TdeCfontsmStepWindow)->Arg(500)->Arg(2000)->Arg(4096);

void BM_GlFractionalStep(benchmark::State& state) {
  auto gl = std::make_unique<GlFractional>(-0.2, 1e-3, static_cast<std::size_t>(state.range(0)));
  double x = 0.0;
  for (auto _ : state) {
    x += 1e-4;
    benchmark::DoNotOptimize(gl->step(std::sin(x)));
  }
}
BENCHMARK(BM_GlFractionalStep)->Arg(1200);

void BM_SensitivityAmplificationStep(benchmark::State& state) {
  SensitivityAmplification sac(SacParams{});
  double q = 0.0;
  for (auto _ : state) {
    q += 1e-5;
    benchmark::DoNotOptimize(sac.step(q, 0.3, 0.1));
  }
}
BENCHMARK(BM_SensitivityAmplificationStep);

}  // namespace
