// What the simulated CiA 402 drive needs from the plant: a motor shaft it can put torque on.
// Kept this small so the drive can run against a test-local model now and the full
// exo::sim plant (through an adapter applying the gear) later.
#pragma once

namespace exo::sim {

class DriveMechanics {
 public:
  virtual ~DriveMechanics() = default;
  // Motor-side torque produced by the drive's current loop for the next interval [N·m].
  virtual void apply_motor_torque(double nm) noexcept = 0;
  virtual void advance(double dt_s) noexcept = 0;
  virtual double motor_position_rad() const noexcept = 0;
  virtual double motor_velocity_rad_s() const noexcept = 0;
  // Voltage at the drive's analog input 1 (cuff load-cell amplifier) [mV].
  virtual double analog_input_mv() const noexcept { return 0.0; }
};

// A knee joint behind a gear: joint inertia, viscous damping, a shank pendulum under gravity
// and a cuff spring to a still human shank. Semi-implicit Euler (exact enough at 1 kHz for a
// protocol test double; the real dynamics live in exo::sim).
struct GearedJointParams {
  double gear_ratio = 100.0;
  double gear_efficiency = 0.85;
  double inertia_kg_m2 = 0.05;  // exo shank + reflected rotor
  double damping_nm_s = 0.5;
  double gravity_nm = 0.0;         // m g l of the shank; torque = -gravity_nm * sin(angle)
  double angle0_rad = 0.5;         // initial joint angle
  double cuff_k_nm_per_rad = 0.0;  // cuff stiffness to the human shank held at angle0
  double cuff_lever_m = 0.2;       // force = torque / lever
  double force_n_per_mv = 0.1;     // amplifier gain (inverse gives mV)
  double force_offset_mv = 0.0;
};

class GearedJointMechanics final : public DriveMechanics {
 public:
  explicit GearedJointMechanics(GearedJointParams p) : p_(p), q_(p.angle0_rad) {}
  void apply_motor_torque(double nm) noexcept override { tau_m_ = nm; }
  void advance(double dt_s) noexcept override;
  double motor_position_rad() const noexcept override { return q_ * p_.gear_ratio; }
  double motor_velocity_rad_s() const noexcept override { return qd_ * p_.gear_ratio; }
  double analog_input_mv() const noexcept override;

  double joint_angle_rad() const noexcept { return q_; }
  double joint_velocity_rad_s() const noexcept { return qd_; }
  double joint_torque_nm() const noexcept { return tau_m_ * p_.gear_ratio * p_.gear_efficiency; }
  double cuff_force_n() const noexcept;
  void set_state(double q, double qd) noexcept {
    q_ = q;
    qd_ = qd;
  }

 private:
  GearedJointParams p_;
  double q_ = 0.0, qd_ = 0.0, tau_m_ = 0.0;
};

}  // namespace exo::sim
