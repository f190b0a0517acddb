// `exo run --hal spex --bus virtual --duration S --out DIR`: the firmware loop on the SPEX
// backend. With --bus virtual the drives are simulated CiA 402 nodes (sim/canopen_drive) on the
// in-process lock-step bus, so the whole protocol path (SDO configuration, NMT, SYNC, PDOs,
// CiA 402) runs exactly as on the board. --bus socketcan opens a real CAN_RAW interface.
// --bus socketcand --endpoint HOST:PORT speaks socketcand's raw mode over TCP, to a socketcand
// daemon on the board or to `exo canhub` (drives from `exo simdrive`, peers such as python-can).
//
// Writes DIR/summary.json (drives_enabled, frames_tx, frames_rx, faults, allocations_in_loop, ...)
// and DIR/can.log (candump log format, replayable with canplayer).
//
// The controller here is a placeholder hold-position law (PD to the angle at enable, small
// gains); the lead wires the full strategy in later.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "command.hpp"
#include "exo/core/alloc_guard.hpp"
#include "exo/core/clock.hpp"
#include "exo/core/executive.hpp"
#include "exo/firmware/firmware_task.hpp"
#include "exo/firmware/udp_stream.hpp"
#include "exo/hal/recording_bus.hpp"
#include "exo/hal/socketcan_bus.hpp"
#include "exo/hal/socketcand_bus.hpp"
#include "exo/hal/spex_hal.hpp"
#if EXO_HAVE_SIM
#include "exo/sim/canopen_drive.hpp"
#endif

namespace {
namespace fs = std::filesystem;
using namespace exo;

// exo::core::Clock over a hal::TimeSource (the lock-step drive world or the monotonic clock).
class TimeSourceClock final : public core::Clock {
 public:
  TimeSourceClock(hal::TimeSource& t, bool is_virtual) : t_(t), virtual_(is_virtual) {}
  std::int64_t now_ns() const noexcept override { return t_.now_ns(); }
  void sleep_until(std::int64_t d) noexcept override { t_.wait_until(d); }
  bool is_virtual() const noexcept override { return virtual_; }

 private:
  hal::TimeSource& t_;
  bool virtual_;
};

class RunTask final : public core::RtTask {
 public:
  RunTask(hal::SpexHal& h, double kp, double kd) : hal_(h), kp_(kp), kd_(kd) {
    cmd_.n_joints = h.n_joints();
  }
  void tick(const core::TickContext&) noexcept override {
    exo::alloc_guard::Scope armed;
    const auto st = hal_.read(frame_);
    if (st == hal::HalStatus::kFault) {
      hal_.safe_stop();
      holding_ = false;
    }
    const bool en = hal_.enabled();
    if (en && !holding_) {
      for (std::uint32_t j = 0; j < cmd_.n_joints; ++j) hold_[j] = frame_.joints[j].angle_rad;
      holding_ = true;
    }
    if (en) ++enabled_ticks_;
    cmd_.mode = en ? CommandMode::kTorque : CommandMode::kDisabled;
    for (std::uint32_t j = 0; j < cmd_.n_joints; ++j) {
      const auto& js = frame_.joints[j];
      cmd_.torque_nm[j] = en ? -kp_ * (js.angle_rad - hold_[j]) - kd_ * js.velocity_rad_s : 0.0;
    }
    cmd_.tick = frame_.tick = ticks_++;
    (void)hal_.write(cmd_);
    if (tele_ != nullptr) {
      strategy::TickRecord r{};
      r.tick = cmd_.tick;
      r.t_s = static_cast<double>(cmd_.tick) * period_s_;
      r.theta_e = frame_.joints[0].angle_rad;
      r.dtheta_e = frame_.joints[0].velocity_rad_s;
      r.theta_d = hold_[0];
      r.force = frame_.cuffs[0].force_n;
      r.torque = cmd_.torque_nm[0];
      r.mode = static_cast<std::uint32_t>(cmd_.mode);
      (void)tele_->try_push(r);
    }
  }
  void set_period_s(double p) noexcept { period_s_ = p; }
  std::uint64_t enabled_ticks() const { return enabled_ticks_; }
  // Live view: one TickRecord per tick into the ring (wait-free; a full ring drops the record).
  void set_telemetry(firmware::TelemetryRing* ring) noexcept { tele_ = ring; }

 private:
  hal::SpexHal& hal_;
  double kp_, kd_;
  SensorFrame frame_;
  CommandFrame cmd_;
  std::array<double, kMaxJoints> hold_{};
  bool holding_ = false;
  std::uint64_t ticks_ = 0, enabled_ticks_ = 0;
  firmware::TelemetryRing* tele_ = nullptr;
  double period_s_ = 0.001;
};

// Non-RT side of the live view: drains the telemetry ring into the UDP stream.
class UdpTask final : public core::BackgroundTask {
 public:
  UdpTask(firmware::TelemetryRing& ring, firmware::UdpStream& udp, std::size_t batch)
      : ring_(ring), udp_(udp), batch_(batch == 0 ? 1 : batch) {}
  bool pending() const noexcept override { return ring_.size() >= batch_; }
  void run_once() override {
    strategy::TickRecord r;
    while (ring_.try_pop(r)) udp_.offer(r);
  }

 private:
  firmware::TelemetryRing& ring_;
  firmware::UdpStream& udp_;
  std::size_t batch_;
};

std::string json_escape(std::string_view s) {
  std::string o;
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    if (static_cast<unsigned char>(c) >= 0x20) o += c;
  }
  return o;
}

int cmd_run(int argc, char** argv) {
  CLI::App app{"run the firmware loop on a HAL backend"};
  std::string hal_name = "spex", bus_name = "virtual", out = "out/run", config, iface;
  double duration = 1.0, kp = 20.0, kd = 0.5;
  app.add_option("--hal", hal_name, "HAL backend")->check(CLI::IsMember({"spex"}));
  app.add_option("--bus", bus_name, "CAN transport")
      ->check(CLI::IsMember({"virtual", "socketcan", "socketcand"}));
  std::string endpoint = "127.0.0.1:29536";
  app.add_option("--endpoint", endpoint,
                 "socketcand server HOST:PORT for --bus socketcand (bus name: [bus] interface)");
  app.add_option("--duration", duration, "seconds to run")->check(CLI::Range(0.001, 3600.0));
  app.add_option("--out", out, "output directory (summary.json, can.log)");
  app.add_option("--config", config, "SPEX config (default: <config dir>/spex.toml)");
  app.add_option("--iface", iface, "override [bus] interface");
  app.add_option("--kp", kp, "hold-position gain [N·m/rad]");
  app.add_option("--kd", kd, "hold-position damping [N·m·s/rad]");
  firmware::UdpStreamOptions udp_opt;
  udp_opt.signals = "theta_e,dtheta_e,theta_d,force,torque";
  app.add_option("--udp", udp_opt.port, "live view: JSON datagrams to 127.0.0.1:PORT (PlotJuggler)")
      ->check(CLI::Range(1, 65535));
  app.add_option("--udp-signals", udp_opt.signals, "comma-separated TickRecord fields to stream")
      ->capture_default_str();
  app.add_option("--udp-rate", udp_opt.rate_hz, "datagrams per second")
      ->check(CLI::Range(1.0, 500.0))
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  hal::SpexParams p;
  try {
    p = hal::load_spex_file(config.empty() ? exo::app::config_dir() + "/spex.toml" : config);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "exo run: %s\n", e.what());
    return 2;
  }
  if (!iface.empty()) p.interface = iface;
  std::unique_ptr<firmware::UdpStream> udp;
  std::unique_ptr<firmware::TelemetryRing> tele;
  if (udp_opt.port != 0) {
    try {
      udp = std::make_unique<firmware::UdpStream>(udp_opt);
    } catch (const std::invalid_argument& e) {
      std::fprintf(stderr, "exo run: %s\n", e.what());
      return 2;
    }
    tele = std::make_unique<firmware::TelemetryRing>();
  }
  fs::create_directories(out);
  const auto period = static_cast<std::int64_t>(std::llround(1e9 / p.control_rate_hz));
  const auto ticks = static_cast<std::uint64_t>(std::llround(duration * p.control_rate_hz));

  std::unique_ptr<hal::TimeSource> mono;
  hal::TimeSource* time = nullptr;
  hal::CanBus* bus = nullptr;
  std::unique_ptr<hal::SocketCanBus> sock;
  std::unique_ptr<hal::SocketcandBus> scd;
#if EXO_HAVE_SIM
  std::unique_ptr<sim::CanopenDriveWorld> world;
  std::vector<std::unique_ptr<sim::GearedJointMechanics>> mechs;
#endif
  if (bus_name == "virtual") {
#if EXO_HAVE_SIM
    world = std::make_unique<sim::CanopenDriveWorld>(period);
    for (const auto& J : p.joints) {
      sim::GearedJointParams m;
      m.gear_ratio = J.gear_ratio;
      m.gear_efficiency = J.gear_efficiency;
      m.angle0_rad = 0.5 * (J.angle_min_rad + J.angle_max_rad);
      m.gravity_nm = 2.0;
      m.cuff_k_nm_per_rad = 5.0;
      m.force_n_per_mv = J.force_n_per_mv;
      m.force_offset_mv = J.force_offset_mv;
      mechs.push_back(std::make_unique<sim::GearedJointMechanics>(m));
      sim::CanopenDriveConfig c;
      c.node_id = J.node_id;
      c.od = p.od;
      c.counts_per_rev = J.counts_per_rev;
      c.velocity_unit_rpm = J.velocity_unit_rpm;
      world->add_drive(*mechs.back(), c);
    }
    bus = &world->net().attach("master");
    time = world.get();
#else
    std::fprintf(stderr, "exo run: --bus virtual needs the sim build (EXO_BUILD_SIM=ON)\n");
    return 2;
#endif
  } else if (bus_name == "socketcand") {
    hal::SocketcandEndpoint ep;
    std::string err;
    if (!hal::parse_endpoint(endpoint, ep, &err)) {
      std::fprintf(stderr, "exo run: %s\n", err.c_str());
      return 2;
    }
    ep.channel = p.interface;
    scd = std::make_unique<hal::SocketcandBus>();
    if (!scd->open(ep)) {  // connect + handshake here, never in the tick
      std::fprintf(stderr, "exo run: %s\n", std::string(scd->error()).c_str());
      return 2;
    }
    bus = scd.get();
    mono = std::make_unique<hal::MonotonicTimeSource>();
    time = mono.get();
  } else {
    sock = std::make_unique<hal::SocketCanBus>();
    if (!sock->open(p.interface)) {
      std::fprintf(stderr, "exo run: %s\n", std::string(sock->error()).c_str());
      return 2;
    }
    bus = sock.get();
    mono = std::make_unique<hal::MonotonicTimeSource>();
    time = mono.get();
  }
  // Log capacity: SYNC + RPDO + 2 TPDO per drive per tick, plus heartbeats and start-up.
  const std::size_t cap = static_cast<std::size_t>(ticks) * (1 + 3 * p.joints.size()) + 20000;
  hal::RecordingBus rec(*bus, cap, p.interface);
  rec.set_time_source(time);
  hal::SpexHal spex(p, rec, *time);

  bool started = spex.start();
  bool enable_ok = false;
  std::uint64_t alloc = 0;
  bool alloc_hooked = exo::alloc_guard::installed();
  std::uint64_t enabled_ticks = 0;
  core::RunReport rep;
  if (started) {
    enable_ok = spex.enable() == hal::HalStatus::kOk;
    core::ExecutiveConfig ec;
    ec.period_ns = period;
    ec.watchdog_timeout_ns = bus_name == "virtual" ? 0 : 200'000'000;
    ec.quiet = bus_name == "virtual";
    TimeSourceClock clock(*time, bus_name == "virtual");
    core::Executive exec(ec, clock);
    RunTask task(spex, kp, kd);
    task.set_period_s(static_cast<double>(period) * 1e-9);
    task.set_telemetry(tele.get());
    std::unique_ptr<UdpTask> udp_task;
    if (udp) {
      udp_task = std::make_unique<UdpTask>(
          *tele, *udp,
          static_cast<std::size_t>(std::max(1.0, p.control_rate_hz / udp_opt.rate_hz)));
    }
    exo::alloc_guard::reset();
    rep = exec.run(task, udp_task.get(), ticks);
    if (udp_task) udp_task->run_once();
    alloc = exo::alloc_guard::count();
    enabled_ticks = task.enabled_ticks();
    spex.stop();
  }
  const bool log_ok = rec.write_candump(fs::path(out) / "can.log");

  std::ofstream js(fs::path(out) / "summary.json");
  js << "{\n";
  js << "  \"hal\": \"spex\",\n  \"bus\": \"" << bus_name << "\",\n";
  js << "  \"duration_s\": " << duration << ",\n  \"ticks\": " << rep.ticks << ",\n";
  js << "  \"started\": " << (started ? "true" : "false") << ",\n";
  js << "  \"enable_accepted\": " << (enable_ok ? "true" : "false") << ",\n";
  js << "  \"drives_enabled\": " << (enabled_ticks > 0 ? "true" : "false") << ",\n";
  js << "  \"enabled_ticks\": " << enabled_ticks << ",\n";
  js << "  \"frames_tx\": " << bus->counters().tx << ",\n";
  js << "  \"frames_rx\": " << bus->counters().rx << ",\n";
  js << "  \"frames_tx_dropped\": " << bus->counters().tx_dropped << ",\n";
  js << "  \"frames_logged\": " << rec.size() << ",\n  \"log_dropped\": " << rec.dropped() << ",\n";
  js << "  \"allocations_in_loop\": " << alloc << ",\n";
  js << "  \"alloc_guard_installed\": " << (alloc_hooked ? "true" : "false") << ",\n";
  js << "  \"overruns\": " << rep.overruns << ",\n";
  js << "  \"udp_sent\": " << (udp ? udp->sent() : 0) << ",\n";
  js << "  \"udp_errors\": " << (udp ? udp->errors() : 0) << ",\n";
  js << "  \"drives\": [";
  for (std::size_t j = 0; j < p.joints.size(); ++j) {
    const auto& d = spex.drive(j);
    js << (j ? ", " : "") << "{\"joint\": \"" << json_escape(p.joints[j].name)
       << "\", \"node_id\": " << int(d.node()) << ", \"device_name\": \""
       << json_escape(d.device_name()) << "\", \"tpdo1\": " << d.pdo1_count << "}";
  }
  js << "],\n  \"faults\": [";
  bool first = true;
  for (const auto& f : spex.faults()) {
    js << (first ? "" : ", ") << "{\"kind\": \"" << hal::spex_fault_name(f.kind)
       << "\", \"node\": " << int(f.node) << ", \"code\": " << f.code << ", \"detail\": \""
       << json_escape(hal::spex_fault_code_name(f))
       << "\", \"t_s\": " << static_cast<double>(f.t_ns) * 1e-9 << "}";
    first = false;
  }
  js << "],\n  \"last_error\": \"" << json_escape(spex.last_error()) << "\"\n}\n";
  js.close();
  std::printf(
      "exo run: %s, %llu ticks, drives_enabled=%s, frames tx=%llu rx=%llu, faults=%zu, "
      "allocations_in_loop=%llu -> %s\n",
      started ? "started" : "start FAILED", static_cast<unsigned long long>(rep.ticks),
      enabled_ticks > 0 ? "true" : "false", static_cast<unsigned long long>(bus->counters().tx),
      static_cast<unsigned long long>(bus->counters().rx), spex.faults().size(),
      static_cast<unsigned long long>(alloc), out.c_str());
  if (!started)
    std::fprintf(stderr, "exo run: start failed: %s\n", std::string(spex.last_error()).c_str());
  return started && log_ok ? 0 : 1;
}
}  // namespace

EXO_COMMAND("run", "run the firmware loop on the SPEX HAL (--bus virtual: simulated drives)",
            cmd_run);
