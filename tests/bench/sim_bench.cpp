// exo_bench_sim [--scenario FILE] [--sim-s SECONDS] [--no-reference]
// Lock-step loop: VirtualClock +1 ms, SimHal::read, PD on the measured frame, SimHal::write.
// Wall time covers that loop only. The applied torques are recorded and replayed through the
// test-only RK4 reference (10 µs) on the same plant, to report the accuracy kept at that speed.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "exo/core/virtual_clock.hpp"
#include "exo/sim/scenario.hpp"
#include "exo/sim/sim_hal.hpp"
#include "rk4_reference.hpp"

int main(int argc, char** argv) {
  std::string scenario = std::string(EXO_CONFIG_DIR) + "/scenarios/exp1_0p1hz.toml";
  double sim_s = 200.0;
  bool reference = true;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--scenario") && i + 1 < argc)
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
  const exo::sim::SimScenario sc = exo::sim::load_sim_scenario_file(scenario);
  constexpr std::int64_t kTickNs = 1'000'000;
  const long n = std::lround(sim_s * 1000.0);
  std::vector<double> u(static_cast<std::size_t>(n)), th_e(u.size()), th_h(u.size());

  exo::core::VirtualClock clock;
  exo::sim::SimHal hal(sc, clock, 1);
  hal.start();
  hal.enable();
  exo::SensorFrame f;
  exo::CommandFrame c;
  c.mode = exo::CommandMode::kTorque;
  const auto w0 = std::chrono::steady_clock::now();
  for (long k = 0; k < n; ++k) {
    clock.advance_ns(kTickNs);
    hal.read(f);
    const auto& t = hal.truth();
    th_e[static_cast<std::size_t>(k)] = t.theta_e;
    th_h[static_cast<std::size_t>(k)] = t.theta_h;
    c.torque_nm[0] = 30.0 * (f.human[0].angle_rad - f.joints[0].angle_rad) +
                     1.5 * (f.human[0].velocity_rad_s - f.joints[0].velocity_rad_s);
    hal.write(c);
    u[static_cast<std::size_t>(k)] = hal.truth().tau_cmd;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  const auto st = hal.integrator_stats();

  double max_err = -1.0;
  if (reference) {
    const exo::sim::KneePlant& plant = hal.plant();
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
  std::printf("scenario %s, %s rtol %g max_order %d\n", scenario.c_str(),
              sc.integrator.method.c_str(), sc.integrator.rtol, sc.integrator.max_order);
  std::printf("%.0f s simulated in %.3f s wall: %.0fx real time; %.3f steps, %.3f rhs per tick\n",
              sim_s, wall, rtf, static_cast<double>(st.steps) / static_cast<double>(n),
              static_cast<double>(st.rhs_evals) / static_cast<double>(n));
  if (reference) std::printf("max |theta - RK4(10 us)| = %.3g rad\n", max_err);
  std::printf(
      "{\"realtime_factor\": %.1f, \"sim_s\": %.3f, \"wall_s\": %.6f, \"us_per_tick\": %.4f, "
      "\"max_err_rad\": %.3g, \"steps_per_tick\": %.4f, \"rhs_per_tick\": %.4f, "
      "\"method\": \"%s\", \"rtol\": %g}\n",
      rtf, sim_s, wall, wall / static_cast<double>(n) * 1e6, max_err,
      static_cast<double>(st.steps) / static_cast<double>(n),
      static_cast<double>(st.rhs_evals) / static_cast<double>(n), sc.integrator.method.c_str(),
      sc.integrator.rtol);
  return 0;
}
