#include "exo/firmware/sim_run.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "exo/core/config.hpp"
#include "exo/core/monotonic_clock.hpp"
#include "exo/core/virtual_clock.hpp"
#include "exo/firmware/firmware_config.hpp"
#include "exo/firmware/firmware_task.hpp"
#include "exo/firmware/learner_task.hpp"
#include "exo/firmware/replay_log.hpp"
#include "exo/firmware/tick_csv.hpp"
#include "exo/learning/model.hpp"
#include "exo/sim/scenario.hpp"
#include "exo/sim/sim_hal.hpp"
#include "exo/strategy/assist_tick.hpp"
#include "exo/strategy/learner.hpp"

namespace exo::firmware {

namespace {
using exo::cfg::Int;
using exo::cfg::Num;
using exo::cfg::Str;
constexpr Str kName{"name", "", "scenario name (output folder, reports)"};
constexpr Str kDesc{"description", "", "what the scenario reproduces"};
constexpr Num kDuration{"duration_s", "s", 1.0, 1.0e6, 600.0, "simulated duration"};
constexpr Int kSeed{"seed", "-", 0, 1'000'000'000, 1, "seed of every random source"};

struct ScenarioFile {
  std::string name, description;
  double duration_s = 0.0;
  std::uint64_t seed = 0;
  exo::strategy::ProtocolParams protocol;
  exo::sim::SimScenario sim;
  double nominal_freq_hz = 0.0;
};

ScenarioFile load_scenario(const std::filesystem::path& file) {
  auto doc = exo::cfg::Document::load(file);
  auto root = doc.root();
  ScenarioFile s;
  auto sc = root.section("scenario", true);
  s.name = sc.get(kName);
  s.description = sc.get(kDesc);
  s.duration_s = sc.get(kDuration);
  s.seed = static_cast<std::uint64_t>(sc.get(kSeed));
  if (s.name.empty()) s.name = file.stem().string();
  sc.finish();
  auto pr = root.section("protocol");
  s.protocol = exo::strategy::load_protocol(pr);
  s.sim = exo::sim::load_sim_scenario(root);
  root.finish();
  s.nominal_freq_hz = s.sim.human.frequency_hz;
  return s;
}

exo::strategy::SearchSpace parse_space(const std::string& v) {
  if (v == "autoencoder" || v == "ae") return exo::strategy::SearchSpace::kAutoencoder;
  if (v == "pca") return exo::strategy::SearchSpace::kPca;
  if (v == "full") return exo::strategy::SearchSpace::kFull;
  if (v == "none") return exo::strategy::SearchSpace::kNone;
  throw std::invalid_argument("search space '" + v + "' is not one of autoencoder|pca|full|none");
}

constexpr double kRadToDeg = 180.0 / std::numbers::pi;
}  // namespace

SimRunResult run_sim(const SimRunOptions& opt) {
  ScenarioFile sf = load_scenario(opt.scenario);
  FirmwareConfig fc = load_firmware_config(opt.config_dir);
  if (opt.search_space) sf.protocol.space = parse_space(*opt.search_space);
  if (opt.assist_law) {
    if (*opt.assist_law == "sac") {
      sf.protocol.law = exo::strategy::AssistLaw::kSac;
    } else if (*opt.assist_law == "tde_cfontsm") {
      sf.protocol.law = exo::strategy::AssistLaw::kTdeCfontsm;
    } else {
      throw std::invalid_argument("assist law '" + *opt.assist_law + "' is not tde_cfontsm|sac");
    }
  }
  const std::uint64_t seed = opt.seed.value_or(sf.seed);
  const double duration = opt.duration_s.value_or(sf.duration_s);
  const std::filesystem::path model_path =
      opt.model.empty() ? opt.config_dir / "models" / "exo_model.bin" : opt.model;
  const exo::learning::Model model = exo::learning::load_model(model_path);

  fc.assist.protocol = sf.protocol;
  fc.assist.omega0_rad_s = 2.0 * std::numbers::pi * fc.assist.afo.f0_hz;
  fc.executive.quiet = !opt.realtime;

  std::unique_ptr<exo::core::Clock> clock;
  if (opt.realtime) {
    clock = std::make_unique<exo::core::MonotonicClock>();
  } else {
    clock = std::make_unique<exo::core::VirtualClock>();
  }
  exo::sim::SimHal hal(sf.sim, *clock, seed);
  if (!hal.start()) throw std::runtime_error("sim HAL: " + std::string(hal.last_error()));

  // SAC needs no trajectory: the baseline assists from the first cycle, nothing is learned.
  if (sf.protocol.law == exo::strategy::AssistLaw::kSac) {
    sf.protocol.space = exo::strategy::SearchSpace::kNone;
    fc.assist.protocol.space = exo::strategy::SearchSpace::kNone;
  }

  auto channels = std::make_unique<exo::strategy::Channels>();
  auto telemetry = std::make_unique<TelemetryRing>();
  // Recording: the tick gets its own channels; the logger forwards (and logs) between them.
  const bool record = opt.record && !opt.out.empty();
  std::unique_ptr<exo::strategy::Channels> tick_channels;
  std::unique_ptr<ReplayRing> replay_ring;
  if (record) {
    tick_channels = std::make_unique<exo::strategy::Channels>();
    replay_ring = std::make_unique<ReplayRing>();
  }
  exo::strategy::AssistTick tick(fc.assist, record ? *tick_channels : *channels);
  exo::strategy::LearnerConfig lc;
  lc.protocol = sf.protocol;
  lc.pi2 = fc.pi2;
  lc.cost = fc.assist.cost;
  lc.dmp = fc.assist.dmp;
  lc.safety = fc.assist.safety;
  lc.seed = seed;
  exo::strategy::Learner learner(lc, model, *channels);

  std::unique_ptr<TickCsvWriter> csv;
  if (!opt.out.empty()) {
    std::filesystem::create_directories(opt.out);
    csv = std::make_unique<TickCsvWriter>(opt.out / "ticks.csv");
  }
  const auto n_ticks = static_cast<std::uint64_t>(
      std::llround(duration / (static_cast<double>(fc.executive.period_ns) * 1e-9)));
  std::unique_ptr<ReplayLogger> replay;
  if (record) {
    std::ostringstream info;
    info << "exo sim flight recorder\nscenario: " << opt.scenario.string()
         << "\nconfig_dir: " << opt.config_dir.string() << "\nseed: " << seed
         << "\nduration_s: " << duration
         << "\nsearch_space: " << exo::strategy::to_string(sf.protocol.space)
         << "\nassist_law: " << exo::strategy::to_string(sf.protocol.law)
         << "\nrealtime: " << opt.realtime << "\ncompiler: " << __VERSION__
         << "\n--- scenario file ---\n"
         << std::ifstream(opt.scenario).rdbuf();
    replay = std::make_unique<ReplayLogger>(opt.out / "replay.bin", fc.assist, info.str(),
                                            opt.log_every, *tick_channels, *channels, *replay_ring);
  }
  std::unique_ptr<UdpStream> udp;
  LearnerTask bg(learner, *telemetry, csv.get(), n_ticks, opt.progress);
  bg.set_replay(replay.get());
  if (opt.udp.port != 0) {
    udp = std::make_unique<UdpStream>(opt.udp);
    const double record_hz = 1e9 / (static_cast<double>(fc.executive.period_ns) *
                                    static_cast<double>(std::max<std::uint32_t>(1, opt.log_every)));
    bg.set_udp(udp.get(), static_cast<std::size_t>(std::max(1.0, record_hz / opt.udp.rate_hz)));
  }
  FirmwareTask fw(hal, tick, *telemetry, opt.log_every);
  fw.set_replay(replay_ring.get());
  fw.set_last_tick(n_ticks - 1);

  exo::core::Executive exec(fc.executive, *clock);
  const auto t0 = std::chrono::steady_clock::now();
  SimRunResult r;
  r.exec = exec.run(fw, &bg, n_ticks);
  fw.finish();
  bg.run_once();  // the last report and records
  bg.drain();
  if (replay) {
    replay->finish(fw.replay_dropped());
    r.replay_ticks = replay->ticks();
    r.replay_policies = replay->policies();
    r.replay_dropped = fw.replay_dropped() + replay->gaps();
  }
  if (udp) {
    r.udp_sent = udp->sent();
    r.udp_errors = udp->errors();
  }
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (opt.progress) std::fprintf(stderr, "\n");
  hal.safe_stop();

  r.scenario = sf.name;
  r.search_space = exo::strategy::to_string(sf.protocol.space);
  r.assist_law = exo::strategy::to_string(sf.protocol.law);
  r.seed = seed;
  r.sim_s = static_cast<double>(r.exec.ticks) * static_cast<double>(fc.executive.period_ns) * 1e-9;
  r.learner = learner.stats();
  r.cycles = learner.cycles();
  r.updates_log = learner.updates();
  r.allocations_in_loop = fw.allocations();
  r.telemetry_dropped = fw.telemetry_dropped();
  r.reports_dropped = tick.dropped_reports();
  r.safety_state = exo::core::to_string(tick.supervisor().state());
  r.fault_reason = exo::core::to_string(tick.supervisor().reason());
  r.fault_tick = tick.supervisor().fault_tick();

  // The first convergence (paper: cycles and updates until R < η), and the ASSIST cycles after it
  // until the run ends or the learner relearns.
  std::uint64_t conv_cycle = 0;
  bool found = false;
  std::uint32_t updates_at_conv = 0;
  for (std::size_t i = 0; i < r.cycles.size(); ++i) {
    if (r.cycles[i].report.mode == exo::strategy::Mode::kAssist) {
      conv_cycle = r.cycles[i].report.cycle;
      found = true;
      break;
    }
  }
  if (found) {
    for (const auto& u : r.updates_log) {
      if (u.cycle < conv_cycle) updates_at_conv = u.update;
    }
  }
  r.converged = found && r.learner.converged_at_cycle > 0 &&
                (r.learner.converged || r.learner.relearn_events > 0);
  r.cycles_to_converge = r.learner.cycles_to_converge;
  r.updates = found ? updates_at_conv : r.learner.updates;
  double ss_track = 0.0, ss_force = 0.0, n = 0.0;
  for (const auto& c : r.cycles) {
    const auto& rep = c.report;
    if (!found || rep.mode != exo::strategy::Mode::kAssist || rep.cycle < conv_cycle) continue;
    const double w = static_cast<double>(rep.n_ticks);
    ss_track += rep.rms_track_rad * rep.rms_track_rad * w;
    ss_force += rep.rms_force_n * rep.rms_force_n * w;
    n += w;
    r.max_abs_force_after_convergence_n =
        std::max(r.max_abs_force_after_convergence_n, rep.max_abs_force_n);
    ++r.assist_cycles;
  }
  if (n > 0.0) {
    r.rms_tracking_deg = std::sqrt(ss_track / n) * kRadToDeg;
    r.rms_force_n = std::sqrt(ss_force / n);
  }
  return r;
}

std::string summary_json(const SimRunResult& r) {
  std::ostringstream o;
  o.precision(10);
  o << "{\n"
    << "  \"scenario\": \"" << r.scenario << "\",\n"
    << "  \"seed\": " << r.seed << ",\n"
    << "  \"search_space\": \"" << r.search_space << "\",\n"
    << "  \"assist_law\": \"" << r.assist_law << "\",\n"
    << "  \"converged\": " << (r.converged ? "true" : "false") << ",\n"
    << "  \"cycles_to_converge\": " << r.cycles_to_converge << ",\n"
    << "  \"updates\": " << r.updates << ",\n"
    << "  \"rms_tracking_deg\": " << r.rms_tracking_deg << ",\n"
    << "  \"rms_force_n\": " << r.rms_force_n << ",\n"
    << "  \"max_abs_force_after_convergence_n\": " << r.max_abs_force_after_convergence_n << ",\n"
    << "  \"assist_cycles_after_convergence\": " << r.assist_cycles << ",\n"
    << "  \"tracking_error_definition\": \"RMS of theta_h - theta_e (human minus exoskeleton knee "
       "angle) over all ASSIST cycles after the first convergence\",\n"
    << "  \"relearn_events\": " << r.learner.relearn_events << ",\n"
    << "  \"rollouts_run\": " << r.learner.rollouts_run << ",\n"
    << "  \"rollouts_rejected_by_screening\": " << r.learner.rollouts_rejected << ",\n"
    << "  \"rollouts_over_force_bound\": " << r.learner.rollouts_unsafe_run << ",\n"
    << "  \"allocations_in_loop\": " << r.allocations_in_loop << ",\n"
    << "  \"telemetry_dropped\": " << r.telemetry_dropped << ",\n"
    << "  \"reports_dropped\": " << r.reports_dropped << ",\n"
    << "  \"replay_ticks\": " << r.replay_ticks << ",\n"
    << "  \"replay_policies\": " << r.replay_policies << ",\n"
    << "  \"replay_dropped\": " << r.replay_dropped << ",\n"
    << "  \"udp_sent\": " << r.udp_sent << ",\n"
    << "  \"udp_errors\": " << r.udp_errors << ",\n"
    << "  \"safety_state\": \"" << r.safety_state << "\",\n"
    << "  \"fault_reason\": \"" << r.fault_reason << "\",\n"
    << "  \"ticks\": " << r.exec.ticks << ",\n"
    << "  \"overruns\": " << r.exec.overruns << ",\n"
    << "  \"wall_s\": " << r.wall_s << ",\n"
    << "  \"sim_s\": " << r.sim_s << "\n"
    << "}\n";
  return o.str();
}

}  // namespace exo::firmware
