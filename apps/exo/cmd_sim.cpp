// `exo sim SCENARIO.toml --out DIR [--seed N]`: the paper's scenarios in virtual time through the
// same executive and tick code as the board, with logs, plots and a summary beside the paper.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <stdexcept>

#include "command.hpp"
#include "exo/firmware/sim_run.hpp"
#include "exo/firmware/udp_stream.hpp"

namespace {
int cmd_sim(int argc, char** argv) {
  CLI::App app{"Run a scenario in simulation through the firmware's executive and tick", "exo sim"};
  exo::firmware::SimRunOptions opt;
  std::string scenario, out, model, space, law;
  std::uint64_t seed = 0;
  double duration = 0.0;
  bool no_plots = false, quiet = false;
  app.add_option("scenario", scenario, "scenario file (config/scenarios/*.toml)")->required();
  app.add_option("--out", out, "output folder")->required();
  app.add_option("--seed", seed, "seed (default: the scenario's)");
  app.add_option("--duration", duration, "simulated seconds (default: the scenario's)");
  app.add_option("--model", model, "model file (default: config/models/exo_model.bin)");
  app.add_option("--space", space, "override the search space: autoencoder|pca|full|none");
  app.add_option("--law", law, "override the assist law: tde_cfontsm|sac");
  app.add_option("--set", opt.overrides,
                 "override a scenario key, section.key=value in TOML syntax (repeatable), e.g. "
                 "--set human.amplitude_cv=0.10");
  app.add_option("--log-every", opt.log_every, "ticks per logged telemetry record");
  app.add_flag("--realtime", opt.realtime, "run on the monotonic clock at 1 kHz (not lock-step)");
  app.add_flag("--record", opt.record,
               "flight recorder: every tick's inputs and outputs to DIR/replay.bin (exo replay)");
  std::string udp_signals = opt.udp.signals;
  app.add_option("--udp", opt.udp.port, "live view: JSON datagrams to 127.0.0.1:PORT (PlotJuggler)")
      ->check(CLI::Range(1, 65535));
  app.add_option("--udp-signals", udp_signals, "comma-separated TickRecord fields to stream")
      ->capture_default_str();
  app.add_option("--udp-rate", opt.udp.rate_hz, "datagrams per second of record time")
      ->check(CLI::Range(1.0, 500.0))
      ->capture_default_str();
  app.add_flag("--no-plots", no_plots, "skip the PNG plots");
  app.add_flag("--quiet", quiet, "no progress bar");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  opt.scenario = scenario;
  opt.out = out;
  opt.config_dir = exo::app::config_dir();
  opt.model = model;
  if (app.count("--seed") > 0) opt.seed = seed;
  if (app.count("--duration") > 0) opt.duration_s = duration;
  if (!space.empty()) opt.search_space = space;
  if (!law.empty()) opt.assist_law = law;
  opt.udp.signals = udp_signals;
  if (opt.udp.port != 0) {
    try {
      exo::firmware::UdpStream probe(opt.udp);  // names, rate, socket: fail before the run
    } catch (const std::invalid_argument& e) {
      std::fprintf(stderr, "exo sim: %s\n", e.what());
      return 2;
    }
  }
  opt.plots = !no_plots;
  opt.progress = !quiet;
  const auto r = exo::firmware::run_sim(opt);
  exo::firmware::write_sim_outputs(opt, r);
  std::ifstream md(opt.out / "summary.md");
  std::cout << md.rdbuf() << std::flush;
  return r.allocations_in_loop == 0 ? 0 : 3;
}
}  // namespace
EXO_COMMAND("sim", "run a scenario in simulation (virtual time) and write logs, plots, summary",
            cmd_sim);
