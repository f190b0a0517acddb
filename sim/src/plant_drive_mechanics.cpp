#include "exo/sim/plant_drive_mechanics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "exo/sim/random.hpp"

namespace exo::sim {

namespace {
ShankDynamics shank_of(const PlantParams& p) {
  return {p.shank.inertia(), p.shank.viscous_nms_rad,
          p.shank.mass() * p.gravity_m_s2 * p.shank.com()};
}
const PlantDriveParams& checked(const SimScenario& sc, const PlantDriveParams& d) {
  if (!(d.gear_ratio > 0.0) || !(d.gear_efficiency > 0.0) || d.gear_efficiency > 1.0)
    throw std::invalid_argument(
        "plant drive: gear ratio and efficiency must be in (0, ..], (0, 1]");
  if (std::abs(sc.plant.exo.gear_ratio - d.gear_ratio) >
      d.gear_ratio_tolerance * std::max(1.0, d.gear_ratio))
    throw std::invalid_argument(
        "plant drive: scenario [plant] exo_gear_ratio differs from the drive's gear_ratio "
        "(config/spex.toml): both are the same harmonic drive");
  if (d.force_n_per_mv == 0.0 || !std::isfinite(d.force_n_per_mv))
    throw std::invalid_argument("plant drive: force_n_per_mv must be finite and non-zero");
  if (d.direction != 1 && d.direction != -1)
    throw std::invalid_argument("plant drive: direction must be +1 or -1");
  return d;
}
}  // namespace

// The seeds are derived as SimHal derives them, so a scenario and seed give the same wearer
// (amplitude stream) and the same load-cell noise stream on both backends.
PlantDriveMechanics::PlantDriveMechanics(const SimScenario& sc, const PlantDriveParams& d,
                                         std::uint64_t seed)
    : sc_(sc),
      d_(checked(sc, d)),
      plant_(sc.plant, HumanModel(sc.human, sc.shape, shank_of(sc.plant),
                                  splitmix64(seed ^ 0x68756d616eull))),
      sensors_(sc.sensors, splitmix64(seed ^ 0x73656e736f72ull)) {
  const Reference r = plant_.human().reference(0.0);
  const PlantState y0{r.angle, r.velocity, r.angle, r.velocity};
  integ_ = std::make_unique<CvodeIntegrator>(plant_, sc_.integrator, y0, 0.0);
  input_ = TickInput{0.0, 0.0, 0.0, sc_.plant.actuator.lag_s};
  integ_->set_input(input_);
  truth_ = plant_truth(plant_, *integ_, input_);
  force_meas_n_ = truth_.f_int;
}

PlantDriveMechanics::~PlantDriveMechanics() = default;

void PlantDriveMechanics::apply_motor_torque(double nm) noexcept {
  const double t = integ_->t();
  const double tau_now = input_.motor_torque(t);
  // Joint side of the gear; the plant's actuator limit is the joint's mechanical limit.
  double joint = std::isfinite(nm) ? d_.direction * nm * d_.gear_ratio * d_.gear_efficiency : 0.0;
  const double lim = sc_.plant.actuator.torque_limit_nm;
  joint = std::clamp(joint, -lim, lim);
  const double lag = sc_.plant.actuator.lag_s;
  if (lag <= 0.0 && std::abs(joint - input_.tau_cmd) > sc_.integrator.reinit_threshold_nm)
    reinit_pending_ = true;  // zero lag: the torque itself steps
  input_ = TickInput{t, tau_now, joint, lag};
  integ_->set_input(input_);
}

void PlantDriveMechanics::advance(double dt_s) noexcept {
  if (failed_ || !(dt_s > 0.0)) return;
  if (reinit_pending_) {
    integ_->reinit(integ_->t(), integ_->state());
    reinit_pending_ = false;
  }
  if (!integ_->advance_to(integ_->t() + dt_s)) failed_ = true;  // state held at the last good t
  truth_ = plant_truth(plant_, *integ_, input_);
  // The load cell: the same sensor model (offset + seeded noise) as SimHal's cuff channel.
  const Truth x{truth_.theta_e, truth_.omega_e, truth_.theta_h,
                truth_.omega_h, truth_.tau_m,   truth_.f_int};
  force_meas_n_ =
      sensors_.measure(x, static_cast<std::int64_t>(std::llround(truth_.t_s * 1e9))).force;
  if (log_every_s_ > 0.0 && truth_.t_s + 1e-12 >= next_log_s_ && log_.size() < log_.capacity()) {
    log_.push_back({truth_.t_s, truth_.theta_e, truth_.theta_h, truth_.f_int});
    next_log_s_ += log_every_s_;
  }
}

void PlantDriveMechanics::reserve_truth_log(std::size_t capacity, double every_s) {
  log_.clear();
  log_.reserve(capacity);
  log_every_s_ = every_s;
  next_log_s_ = integ_->t();
}

double PlantDriveMechanics::motor_position_rad() const noexcept {
  return d_.direction * (truth_.theta_e - d_.angle_offset_rad) * d_.gear_ratio;
}
double PlantDriveMechanics::motor_velocity_rad_s() const noexcept {
  return d_.direction * truth_.omega_e * d_.gear_ratio;
}
double PlantDriveMechanics::analog_input_mv() const noexcept {
  return force_meas_n_ / d_.force_n_per_mv + d_.force_offset_mv;
}

}  // namespace exo::sim
