// exo_bench_sim [--scenario FILE] [--sim-s SECONDS] [--no-reference]
// Lock-step loop: VirtualClock +1 ms, SimHal::read, PD on the measured frame, SimHal::write.
// Wall time covers that loop only. The applied torques are recorded and replayed through the
// test-only RK4 reference (10 µs) on the same plant, to report the accuracy kept at that speed.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <string>
#include <utility>
#include <vector>

#include "exo/core/virtual_clock.hpp"
#include "exo/sim/scenario.hpp"
#include "exo/sim/sim_hal.hpp"
#include "rk4_reference.hpp"

int main(int argc, char** argv) {
  std::string scenario = std::string(EXO_CONFIG_DIR) + "/scenarios/exp1_0p1hz.toml";
  double sim_s = 200.0;
  bool reference = true;
  std::vector<std::pair<std::string, double>> overrides;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--set") && i + 1 < argc) {
      const std::string kv = argv[++i];
      const auto eq = kv.find('=');
      if (eq == std::string::npos) return 2;
      overrides.emplace_back(kv.substr(0, eq), std::stod(kv.substr(eq + 1)));
    } else if (!std::strcmp(argv[i], "--scenario") && i + 1 < argc)
      scenario = argv[++i];
    else if (!std::strcmp(argv[i], "--sim-s") && i + 1 < argc)
      sim_s = std::stod(argv[++i]);
    else if (!std::strcmp(argv[i], "--no-reference"))
      reference = false;
    else {
      std::fprintf(stderr, "usage: exo_bench_sim [--scenario FILE] [--sim-s S] [--no-reference]\n");
      return 2;
    }
  }
  exo::sim::SimScenario sc = exo::sim::load_sim_scenario_file(scenario);
  for (const auto& [k, v] : overrides) {
    auto& ip = sc.integrator;
    if (k == "rtol")
      ip.rtol = v;
    else if (k == "atol")
      ip.atol = v;
    else if (k == "max_order")
      ip.max_order = static_cast<int>(v);
    else if (k == "max_step_s")
      ip.max_step_s = v;
    else if (k == "input_filter_rate_s")
      ip.input_filter_rate_s = v;
    else if (k == "max_nonlin_iters")
      ip.max_nonlin_iters = static_cast<int>(v);
    else if (k == "nonlin_conv_coef")
      ip.nonlin_conv_coef = v;
    else if (k == "fixed_step_eta_max")
      ip.fixed_step_eta_max = v;
    else if (k == "fixed_length_kernels")
      ip.fixed_length_kernels = v != 0.0;
    else if (k == "bdf")
      ip.method = v != 0.0 ? "bdf" : "adams";
    else {
      std::fprintf(stderr, "unknown --set key %s\n", k.c_str());
      return 2;
    }
  }
  constexpr std::int64_t kTickNs = 1'000'000;
  const long n = std::lround(sim_s * 1000.0);
  std::vector<double> u(static_cast<std::size_t>(n)), th_e(u.size()), th_h(u.size());

  // One lock-step run of the sim HAL with the PD in the loop; the traces feed the RK4 check.
  struct Run {
    double wall = 0.0, cpu = 0.0;
    exo::sim::IntegratorStats st;
  };
  auto run = [&](const exo::sim::SimScenario& scn, bool record) {
    exo::core::VirtualClock clock;
    exo::sim::SimHal hal(scn, clock, 1);
    hal.start();
    hal.enable();
    exo::SensorFrame f;
    exo::CommandFrame c;
    c.mode = exo::CommandMode::kTorque;
    timespec c0{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c0);
    const auto w0 = std::chrono::steady_clock::now();
    for (long k = 0; k < n; ++k) {
      clock.advance_ns(kTickNs);
      hal.read(f);
      const auto i = static_cast<std::size_t>(k);
      if (record) {
        const auto& t = hal.truth();
        th_e[i] = t.theta_e;
        th_h[i] = t.theta_h;
      }
      c.torque_nm[0] = 30.0 * (f.human[0].angle_rad - f.joints[0].angle_rad) +
                       1.5 * (f.human[0].velocity_rad_s - f.joints[0].velocity_rad_s);
      hal.write(c);
      if (record) u[i] = hal.truth().tau_cmd;
    }
    Run r;
    r.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    timespec c1{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c1);
    r.cpu = static_cast<double>(c1.tv_sec - c0.tv_sec) +
            static_cast<double>(c1.tv_nsec - c0.tv_nsec) * 1e-9;
    r.st = hal.integrator_stats();
    return r;
  };
  // Same run with SUNDIALS' generic serial kernels, measured in the same process first: the
  // ratio says what the fixed-length kernels buy on this machine, whatever its load.
  double rtf_generic = 0.0;
  if (sc.integrator.fixed_length_kernels) {
    exo::sim::SimScenario generic = sc;
    generic.integrator.fixed_length_kernels = false;
    rtf_generic = sim_s / run(generic, false).wall;
  }
  const Run main_run = run(sc, true);
  const double wall = main_run.wall;
  const double cpu = main_run.cpu;
  const auto& st = main_run.st;

  double max_err = -1.0;
  if (reference) {
    exo::core::VirtualClock ref_clock;  // a fresh HAL only for its plant (same scenario and seed)
    const exo::sim::SimHal ref_hal(sc, ref_clock, 1);
    const exo::sim::KneePlant& plant = ref_hal.plant();
    const exo::sim::Reference r0 = plant.human().reference(0.0);
    exo::sim::test::Rk4Reference rk(plant, {r0.angle, r0.velocity, r0.angle, r0.velocity}, 0.0);
    const double lag = sc.plant.actuator.lag_s;
    exo::sim::TickInput in{0.0, 0.0, 0.0, lag};
    max_err = 0.0;
    for (long k = 0; k < n; ++k) {
      const double tk = static_cast<double>(k + 1) * 1e-3;
      rk.set_input(in);
      rk.advance_to(tk);
      const auto i = static_cast<std::size_t>(k);
      max_err =
          std::max({max_err, std::abs(rk.state()[0] - th_e[i]), std::abs(rk.state()[2] - th_h[i])});
      in = exo::sim::TickInput{tk, in.motor_torque(tk), u[i], lag};
    }
  }
  const double rtf = sim_s / wall;
  const double dn = static_cast<double>(n);
  const auto& ip = sc.integrator;
  std::printf("scenario %s, %s rtol %g atol %g max_order %d input_filter_rate %g 1/s\n",
              scenario.c_str(), ip.method.c_str(), ip.rtol, ip.atol, ip.max_order,
              ip.input_filter_rate_s);
  std::printf(
      "%.0f s simulated in %.3f s wall (%.3f s thread CPU): %.0fx real time wall, %.0fx CPU; "
      "%.3f steps, %.3f rhs per tick; %ld error-test fails, %ld conv fails, last order %d\n",
      sim_s, wall, cpu, rtf, sim_s / cpu, static_cast<double>(st.steps) / dn,
      static_cast<double>(st.rhs_evals) / dn, st.err_test_fails, st.conv_fails, st.last_order);
  if (reference) std::printf("max |theta - RK4(10 us)| = %.3g rad over %.0f s\n", max_err, sim_s);
  if (rtf_generic > 0.0) {
    std::printf(
        "generic SUNDIALS serial kernels, same run: %.0fx real time wall (fixed-length "
        "kernels %.2fx faster)\n",
        rtf_generic, rtf / rtf_generic);
  }
  std::printf(
      "{\"realtime_factor\": %.1f, \"sim_s\": %.3f, \"wall_s\": %.6f, \"cpu_s\": %.6f, "
      "\"realtime_factor_cpu\": %.1f, \"us_per_tick\": %.4f, \"cpu_us_per_tick\": %.4f, "
      "\"max_err_rad\": %.3g, \"steps_per_tick\": %.4f, \"rhs_per_tick\": %.4f, "
      "\"err_test_fails\": %ld, \"method\": \"%s\", \"rtol\": %g, \"atol\": %g, "
      "\"max_order\": %d, \"input_filter_rate_s\": %g, \"fixed_length_kernels\": %s, "
      "\"realtime_factor_generic_kernels\": %.1f}\n",
      rtf, sim_s, wall, cpu, sim_s / cpu, wall / dn * 1e6, cpu / dn * 1e6, max_err,
      static_cast<double>(st.steps) / dn, static_cast<double>(st.rhs_evals) / dn, st.err_test_fails,
      ip.method.c_str(), ip.rtol, ip.atol, ip.max_order, ip.input_filter_rate_s,
      ip.fixed_length_kernels ? "true" : "false", rtf_generic);
  return 0;
}
