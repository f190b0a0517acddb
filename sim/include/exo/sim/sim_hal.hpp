// The sim backend of the HAL: the knee plant behind the same interface as the SPEX board.
//
// Lock-step contract: read() integrates the plant from its current time up to clock.now_ns()
// with the torque held from the last write(), samples the sensors and returns the frame from
// `latency_ticks` reads ago. With a VirtualClock the run is deterministic and as fast as the CPU
// allows; with a monotonic clock the same code runs in real time. One read() = one tick (fault
// schedules and latency count reads). No allocation, lock or exception after start().
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include "exo/core/clock.hpp"
#include "exo/hal/hal.hpp"
#include "exo/sim/cvode_integrator.hpp"
#include "exo/sim/faults.hpp"
#include "exo/sim/plant.hpp"
#include "exo/sim/scenario.hpp"
#include "exo/sim/sensors.hpp"

namespace exo::sim {

// Ground truth at the last read (for tests, reports and the cost's reference signals).
struct PlantTruth {
  double t_s = 0.0;
  double theta_e = 0.0, omega_e = 0.0, theta_h = 0.0, omega_h = 0.0;
  double tau_m = 0.0;      // actual motor torque
  double tau_cmd = 0.0;    // command being applied (after limits/faults)
  double f_int = 0.0;      // true cuff force
  double theta_ref = 0.0;  // the human's intended angle
  std::int64_t cycle = 0;
  double cycle_amplitude = 0.0;  // intended A of this cycle (rad, half peak-to-peak)
  double frequency_hz = 0.0;
};

// The truth of a plant integrated to integ.t() under input `in`: the one definition both
// plant-backed backends (SimHal, PlantDriveMechanics behind the simulated CiA 402 drive) report.
PlantTruth plant_truth(const KneePlant& plant, const CvodeIntegrator& integ,
                       const TickInput& in) noexcept;

class SimHal final : public exo::hal::Hal {
 public:
  // `seed` (the scenario's [scenario].seed) derives the human's amplitude stream and the sensor
  // noise stream. The initial state is the human's intended posture at t = 0, exo aligned.
  SimHal(const SimScenario& sc, const exo::core::Clock& clock, std::uint64_t seed);
  ~SimHal() override;

  bool start() override;
  exo::hal::HalStatus read(SensorFrame& frame) noexcept override;
  exo::hal::HalStatus write(const CommandFrame& cmd) noexcept override;
  exo::hal::HalStatus enable() noexcept override;
  bool enabled() const noexcept override { return enabled_; }
  void safe_stop() noexcept override;
  void stop() override {}
  std::uint32_t n_joints() const noexcept override { return 1; }
  std::string_view name() const noexcept override { return "sim"; }
  std::string_view last_error() const noexcept override { return error_; }

  // Init-time (before or after start(), not from the RT thread).
  FaultInjector& faults() noexcept { return faults_; }
  const PlantTruth& truth() const noexcept { return truth_; }
  const KneePlant& plant() const noexcept { return plant_; }
  IntegratorStats integrator_stats() const noexcept;
  std::uint64_t ticks() const noexcept { return reads_; }

 private:
  const exo::core::Clock& clock_;
  SimScenario sc_;
  KneePlant plant_;
  SensorModel sensors_;
  FaultInjector faults_;
  std::unique_ptr<CvodeIntegrator> integ_;
  static constexpr std::size_t kRing = 32;
  std::array<Sample, kRing> ring_{};
  Sample last_delivered_{};
  TickInput input_{};
  PlantTruth truth_{};
  std::int64_t t0_ns_ = 0;
  std::uint64_t reads_ = 0;
  std::uint64_t tick_ = 0;
  bool started_ = false;
  bool enabled_ = false;
  bool saturated_ = false;
  bool lost_ = false;
  bool reinit_pending_ = false;
  bool failed_ = false;
  std::string error_;
};

}  // namespace exo::sim
