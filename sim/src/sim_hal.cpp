#include "exo/sim/sim_hal.hpp"

#include <algorithm>
#include <cmath>

#include "exo/sim/random.hpp"

namespace exo::sim {

using exo::hal::HalStatus;

namespace {
ShankDynamics shank_of(const PlantParams& p) {
  return {p.shank.inertia(), p.shank.viscous_nms_rad,
          p.shank.mass() * p.gravity_m_s2 * p.shank.com()};
}
}  // namespace

SimHal::SimHal(const SimScenario& sc, const exo::core::Clock& clock, std::uint64_t seed)
    : clock_(clock),
      sc_(sc),
      plant_(sc.plant, HumanModel(sc.human, sc.shape, shank_of(sc.plant),
                                  splitmix64(seed ^ 0x68756d616eull))),
      sensors_(sc.sensors, splitmix64(seed ^ 0x73656e736f72ull)) {
  for (const Fault& f : sc.faults) faults_.schedule(f);
}

SimHal::~SimHal() = default;

bool SimHal::start() {
  t0_ns_ = clock_.now_ns();
  const Reference r = plant_.human().reference(0.0);
  const PlantState y0{r.angle, r.velocity, r.angle, r.velocity};
  integ_ = std::make_unique<CvodeIntegrator>(plant_, sc_.integrator, y0, 0.0);
  input_ = TickInput{0.0, 0.0, 0.0, sc_.plant.actuator.lag_s};
  integ_->set_input(input_);
  reads_ = 0;
  tick_ = 0;
  enabled_ = false;
  failed_ = false;
  started_ = true;
  truth_ = plant_truth(plant_, *integ_, input_);
  return true;
}

PlantTruth plant_truth(const KneePlant& plant, const CvodeIntegrator& integ,
                       const TickInput& in) noexcept {
  const PlantState& y = integ.state();
  const double t = integ.t();
  PlantTruth r;
  r.t_s = t;
  r.theta_e = y[0];
  r.omega_e = y[1];
  r.theta_h = y[2];
  r.omega_h = y[3];
  r.tau_m = in.motor_torque(t);
  r.tau_cmd = in.tau_cmd;
  r.f_int = plant.interaction_force(y.data());
  const HumanModel& h = plant.human();
  r.theta_ref = h.reference(t).angle;
  r.cycle = h.cycle_index(t);
  r.cycle_amplitude = h.cycle_amplitude(r.cycle);
  r.frequency_hz = h.frequency_hz();
  return r;
}

HalStatus SimHal::read(SensorFrame& frame) noexcept {
  if (!started_) return HalStatus::kFault;
  tick_ = reads_++;
  const std::int64_t now = clock_.now_ns();
  const double t = static_cast<double>(now - t0_ns_) * 1e-9;
  if (reinit_pending_) {
    integ_->reinit(integ_->t(), integ_->state());
    reinit_pending_ = false;
  }
  if (t > integ_->t() && !failed_) {
    if (!integ_->advance_to(t)) {
      failed_ = true;
      error_ = "CVODE failed";  // set once; no allocation on later ticks (SSO-sized)
    }
  }
  truth_ = plant_truth(plant_, *integ_, input_);

  Truth x{truth_.theta_e, truth_.omega_e, truth_.theta_h,
          truth_.omega_h, truth_.tau_m,   truth_.f_int};
  ring_[tick_ % kRing] = sensors_.measure(x, now);

  const std::uint64_t want =
      static_cast<std::uint64_t>(sc_.sensors.latency_ticks + faults_.extra_delay(tick_));
  const std::uint64_t delay = std::min<std::uint64_t>({want, tick_, kRing - 1});
  Sample s = ring_[(tick_ - delay) % kRing];
  std::array<bool, kSensorChannels> stale{};
  faults_.apply_sensors(tick_, last_delivered_, s, stale);
  last_delivered_ = s;

  auto bits = [&](Channel c, double v) {
    std::uint32_t b = status::kOk;
    if (stale[static_cast<std::size_t>(c)] || want > tick_) b |= status::kStale;
    if (!std::isfinite(v)) b |= status::kInvalid;
    return b;
  };
  JointState& j = frame.joints[0];
  j.angle_rad = s.angle;
  j.velocity_rad_s = s.velocity;
  j.torque_nm = s.torque;
  j.t_ns = s.t_ns;
  j.status = bits(Channel::kJointAngle, s.angle) | bits(Channel::kJointVelocity, s.velocity) |
             bits(Channel::kJointTorque, s.torque);
  if (!enabled_) j.status |= status::kDriveDisabled;
  if (saturated_) j.status |= status::kSaturated;
  if (lost_) j.status |= status::kDriveFault;
  ForceState& c = frame.cuffs[0];
  c.force_n = s.force;
  c.t_ns = s.t_ns;
  c.status = bits(Channel::kCuffForce, s.force);
  HumanState& h = frame.human[0];
  h.angle_rad = s.human_angle;
  h.velocity_rad_s = s.human_velocity;
  h.t_ns = s.t_ns;
  h.status =
      bits(Channel::kHumanAngle, s.human_angle) | bits(Channel::kHumanVelocity, s.human_velocity);
  frame.n_joints = 1;
  frame.tick = tick_;
  frame.t_ns = now;
  frame.status = j.status | c.status | h.status;
  if (failed_) return HalStatus::kFault;
  const std::uint32_t bad = status::kStale | status::kInvalid | status::kDriveFault;
  return (frame.status & bad) != 0 ? HalStatus::kDegraded : HalStatus::kOk;
}

HalStatus SimHal::write(const CommandFrame& cmd) noexcept {
  if (!started_) return HalStatus::kFault;
  const double t = integ_->t();
  double tau_now = input_.motor_torque(t);
  double req =
      (enabled_ && cmd.mode == CommandMode::kTorque && cmd.n_joints >= 1) ? cmd.torque_nm[0] : 0.0;
  HalStatus st = HalStatus::kOk;
  if (!std::isfinite(req)) {  // a real drive would reject it; apply nothing
    req = 0.0;
    st = HalStatus::kDegraded;
  }
  const double lim = faults_.torque_limit(tick_, sc_.plant.actuator.torque_limit_nm);
  double applied = std::clamp(req, -lim, lim);
  saturated_ = applied != req;
  lost_ = faults_.actuator_lost(tick_);
  if (lost_) {
    applied = 0.0;
    if (tau_now != 0.0) {  // current cut at once: τm jumps, a real discontinuity
      tau_now = 0.0;
      reinit_pending_ = true;
    }
  }
  const double lag = sc_.plant.actuator.lag_s;
  if (lag <= 0.0 && std::abs(applied - input_.tau_cmd) > sc_.integrator.reinit_threshold_nm) {
    reinit_pending_ = true;  // zero lag: the torque itself steps
  }
  input_ = TickInput{t, tau_now, applied, lag};
  integ_->set_input(input_);
  truth_.tau_cmd = applied;
  return lost_ ? HalStatus::kDegraded : st;
}

HalStatus SimHal::enable() noexcept {
  if (!started_) return HalStatus::kFault;
  enabled_ = true;
  return HalStatus::kOk;
}

void SimHal::safe_stop() noexcept {
  enabled_ = false;
  if (!started_) return;
  const double t = integ_->t();
  if (input_.motor_torque(t) != 0.0 || input_.tau_cmd != 0.0) reinit_pending_ = true;
  input_ = TickInput{t, 0.0, 0.0, sc_.plant.actuator.lag_s};
  integ_->set_input(input_);
  truth_.tau_cmd = 0.0;
  truth_.tau_m = 0.0;
}

IntegratorStats SimHal::integrator_stats() const noexcept {
  return integ_ ? integ_->stats() : IntegratorStats{};
}

}  // namespace exo::sim
