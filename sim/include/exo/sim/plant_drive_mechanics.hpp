// DriveMechanics over the exo::sim knee plant: the simulated CiA 402 drive (canopen_drive.hpp)
// puts its motor torque on the CVODE plant of a scenario (exo link + human shank + cuff + the
// simulated wearer) through the gear, reads the motor shaft back, and sees the cuff load cell
// (seeded noise and offset of the scenario's [sensors]) as the voltage at its analog input.
// With it `exo run --hal spex --bus virtual` runs the same plant and wearer as `exo sim`, but
// through the real CAN protocol (SDO set-up, SYNC, PDOs, CiA 402, unit scalings).
//
// Assembly as SimHal does it: KneePlant(scenario plant, HumanModel(scenario human, shape,
// shank, seed)), SensorModel(scenario sensors, seed), initial state = the wearer's intended
// posture at t = 0 with the exo aligned. The drive calls apply_motor_torque() then advance(dt)
// at each SYNC; advance() integrates the plant over dt with the torque held (first-order
// actuator lag of the scenario). RT-safe after construction: no allocation, no exception.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "exo/sim/canopen_drive_mechanics.hpp"
#include "exo/sim/cvode_integrator.hpp"
#include "exo/sim/plant.hpp"
#include "exo/sim/scenario.hpp"
#include "exo/sim/sensors.hpp"
#include "exo/sim/sim_hal.hpp"

namespace exo::sim {

// The drive side of the joint (from config/spex.toml's [[joint]]).
struct PlantDriveParams {
  double gear_ratio = 100.0;      // motor rev per joint rev
  double gear_efficiency = 0.85;  // joint torque = motor torque · N · η
  int direction = 1;              // motor sign vs knee flexion
  double angle_offset_rad = 0.0;  // joint angle at encoder zero
  double force_n_per_mv = 0.1;    // load-cell amplifier gain
  double force_offset_mv = 0.0;   // amplifier output at zero force
  // The plant's exo_gear_ratio (reflected rotor inertia) and the drive's gear ratio describe
  // the same harmonic drive: the constructor refuses a mismatch beyond this relative tolerance.
  double gear_ratio_tolerance = 1e-9;
};

// One decimated ground-truth sample (plant time).
struct PlantTruthSample {
  double t_s = 0.0, theta_e = 0.0, theta_h = 0.0, f_int = 0.0;
};

class PlantDriveMechanics final : public DriveMechanics {
 public:
  // Throws std::invalid_argument on inconsistent parameters (gear ratio, non-positive gain).
  PlantDriveMechanics(const SimScenario& sc, const PlantDriveParams& d, std::uint64_t seed);
  ~PlantDriveMechanics() override;

  void apply_motor_torque(double nm) noexcept override;
  void advance(double dt_s) noexcept override;
  double motor_position_rad() const noexcept override;
  double motor_velocity_rad_s() const noexcept override;
  double analog_input_mv() const noexcept override;

  // Ground truth at the last advance() (tests, reports).
  const PlantTruth& truth() const noexcept { return truth_; }
  double measured_force_n() const noexcept { return force_meas_n_; }
  bool failed() const noexcept { return failed_; }
  const KneePlant& plant() const noexcept { return plant_; }
  IntegratorStats integrator_stats() const noexcept { return integ_->stats(); }
  // Init-time: keep a ground-truth sample every `every_s` of plant time, at most `capacity`
  // (reserved here; advance() never grows the vector beyond it). For independent checks of the
  // strategy's figures and of SpexHal's θh estimate.
  void reserve_truth_log(std::size_t capacity, double every_s);
  const std::vector<PlantTruthSample>& truth_log() const noexcept { return log_; }

 private:
  SimScenario sc_;
  PlantDriveParams d_;
  KneePlant plant_;
  SensorModel sensors_;
  std::unique_ptr<CvodeIntegrator> integ_;
  TickInput input_{};
  PlantTruth truth_{};
  double force_meas_n_ = 0.0;
  bool reinit_pending_ = false;
  bool failed_ = false;
  std::vector<PlantTruthSample> log_;
  double log_every_s_ = 0.0, next_log_s_ = 0.0;
};

}  // namespace exo::sim
