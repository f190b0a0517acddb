#include "exo/core/safety_supervisor.hpp"

#include <cmath>
#include <stdexcept>

namespace exo::core {

namespace {
constexpr std::uint32_t kHalFaultBits = status::kCommTimeout | status::kBusOff | status::kInvalid;

// E-stop and drive faults cut torque at once: the e-stop means "power off now" (the hardware
// STO does so anyway) and a faulted drive no longer follows commands, so a ramp would be a lie.
constexpr bool cuts_immediately(FaultReason r) noexcept {
  return r == FaultReason::kEstop || r == FaultReason::kDriveFault;
}
}  // namespace

// ---- OverrunWindow ------------------------------------------------------------------------

OverrunWindow::OverrunWindow(std::uint32_t window_ticks, std::uint32_t max_per_window) noexcept
    : cap_((max_per_window < kMaxOverrunsPerWindow ? max_per_window : kMaxOverrunsPerWindow) + 1),
      window_(window_ticks) {}

bool OverrunWindow::record(std::uint64_t tick) noexcept {
  ring_[head_] = tick;
  head_ = (head_ + 1) % cap_;
  if (count_ < cap_) ++count_;
  // With cap_ entries stored, ring_[head_] is the oldest of the last max+1 overruns: if it lies
  // inside the window ending at `tick`, the window holds max+1 overruns.
  return count_ == cap_ && tick - ring_[head_] < window_;
}

void OverrunWindow::clear() noexcept {
  head_ = 0;
  count_ = 0;
}

// ---- SafetySupervisor ---------------------------------------------------------------------

SafetySupervisor::SafetySupervisor(const SafetyLimits& limits, double dt_s)
    : lim_(limits),
      dt_s_(dt_s),
      ramp_ticks_(0),
      overruns_(limits.overrun_window_ticks, limits.overruns_max_per_window) {
  lim_.validate();
  if (!finite(dt_s) || dt_s <= 0.0 || dt_s > 1.0) {
    throw std::invalid_argument("SafetySupervisor: dt_s must be in (0, 1] s");
  }
  // floor(): the stated time N*dt must not exceed ramp_time_s. The epsilon absorbs the binary
  // representation of e.g. 0.005 / 0.001 = 4.999999999999999.
  ramp_ticks_ = static_cast<std::uint32_t>(std::floor(lim_.ramp_time_s / dt_s + 1e-9));
  age_max_ns_ = static_cast<std::int64_t>(
      std::llround(static_cast<double>(lim_.stale_ticks_max + 1) * dt_s * 1e9));
}

bool SafetySupervisor::apply(SafetyEvent ev) noexcept {
  const auto next = transition(state_, ev);
  if (!next) return false;
  const SafetyState from = state_;
  state_ = *next;
  if (state_ == SafetyState::kZeroForce) {
    // Learning (re)starts: the heartbeat timeout counts from here, not from the last beat seen
    // in ASSIST/IDLE where the learner may legitimately have been quiet.
    hb_since_tick_ = last_tick_;
    learner_stalled_ = false;
    ramp_left_ = 0;  // a request during an IDLE ramp takes over from the current torque
  }
  if (state_ == SafetyState::kIdle && torque_allowed(from)) start_ramp(false);
  if (state_ == SafetyState::kIdle && from == SafetyState::kSafeStop) {
    reason_ = FaultReason::kNone;
    fault_tick_ = 0;
    overruns_.clear();
  }
  return true;
}

bool SafetySupervisor::request(SafetyState target) noexcept {
  SafetyEvent ev{};
  switch (target) {
    case SafetyState::kIdle:
      ev = SafetyEvent::kRequestIdle;
      break;
    case SafetyState::kZeroForce:
      ev = SafetyEvent::kRequestZeroForce;
      break;
    case SafetyState::kAssist:
      ev = SafetyEvent::kRequestAssist;
      break;
    default:
      return false;  // INIT/FAULT/SAFE_STOP are never requested
  }
  // Guard: torque may only be switched on from IDLE when the last tick was clean and every joint
  // is inside the grant range (a passive excursion is not a fault, but no reason to power up).
  if (state_ == SafetyState::kIdle && ev == SafetyEvent::kRequestZeroForce &&
      (!inputs_sane() || !grant_ok_ || pending_trip_ != FaultReason::kNone)) {
    return false;
  }
  return apply(ev);
}

bool SafetySupervisor::reset() noexcept {
  if (state_ != SafetyState::kSafeStop || !inputs_sane()) return false;
  pending_trip_ = FaultReason::kNone;
  return apply(SafetyEvent::kReset);
}

bool SafetySupervisor::trip(FaultReason r) noexcept {
  if (r == FaultReason::kNone || r == FaultReason::kLearnerHeartbeat) return false;
  if (!transition(state_, SafetyEvent::kFault)) return false;
  if (pending_trip_ == FaultReason::kNone) pending_trip_ = r;
  return true;
}

bool SafetySupervisor::drive_off() const noexcept {
  return state_ == SafetyState::kInit || state_ == SafetyState::kSafeStop ||
         (state_ == SafetyState::kIdle && ramp_left_ == 0);
}

bool SafetySupervisor::too_old(std::int64_t frame_ns, std::int64_t sample_ns) const noexcept {
  return frame_ns != 0 && sample_ns != 0 && frame_ns - sample_ns > age_max_ns_;
}

FaultReason SafetySupervisor::check_inputs(const SafetyInputs& in) noexcept {
  const SensorFrame* f = in.sensors;
  if (f == nullptr || f->n_joints == 0 || f->n_joints > kMaxJoints) return FaultReason::kHalFault;
  const std::size_t n = f->n_joints;

  // Bookkeeping first (every tick, whatever else is wrong), so counters never skip a tick.
  bool stale_trip = false;
  bool cons_trip = false;
  bool stuck_trip = false;
  for (std::size_t j = 0; j < n; ++j) {
    const JointState& js = f->joints[j];
    const bool js_stale =
        (js.status & status::kStale) != 0 || (js.t_ns != 0 && js.t_ns == joint_t_ns_[j]);
    joint_stale_[j] = js_stale ? joint_stale_[j] + 1 : 0;
    joint_t_ns_[j] = js.t_ns;
    // Encoder vs reported velocity: between two fresh samples the angle must move by θ̇·dt. A
    // stuck angle while the drive reports motion (or a jump) accumulates here within ticks.
    const bool js_fresh = !js_stale && (js.status & status::kInvalid) == 0 &&
                          finite(js.angle_rad) && finite(js.velocity_rad_s);
    if (js_fresh && joint_prev_ok_[j]) {
      constexpr double kLeak = 0.98;  // 50-tick time constant bounds slow model mismatch
      // The time between the two samples: their stamps when both have one (an overrun skips
      // periods), else one period.
      const double h = (js.t_ns != 0 && joint_prev_t_ns_[j] != 0 && js.t_ns > joint_prev_t_ns_[j])
                           ? static_cast<double>(js.t_ns - joint_prev_t_ns_[j]) * 1e-9
                           : dt_s_;
      joint_cons_[j] =
          kLeak * joint_cons_[j] + (js.angle_rad - joint_prev_angle_[j] - js.velocity_rad_s * h);
      cons_trip = cons_trip || (lim_.joint_consistency_max_rad > 0.0 &&
                                std::fabs(joint_cons_[j]) > lim_.joint_consistency_max_rad);
    } else if (!js_fresh) {
      joint_cons_[j] = 0.0;
    }
    joint_prev_ok_[j] = js_fresh;
    joint_prev_angle_[j] = js.angle_rad;
    joint_prev_t_ns_[j] = js.t_ns;
    const ForceState& cs = f->cuffs[j];
    const bool cs_stale =
        (cs.status & status::kStale) != 0 || (cs.t_ns != 0 && cs.t_ns == cuff_t_ns_[j]);
    cuff_stale_[j] = cs_stale ? cuff_stale_[j] + 1 : 0;
    cuff_t_ns_[j] = cs.t_ns;
    // Stuck-at: a load cell and an IMU always have noise, so a bitwise-identical fresh sample
    // while the joint moves is implausible; N of them in a row trip. A still joint holds the
    // count (a quantized channel may repeat at rest); any change restarts it.
    const bool moving =
        finite(js.velocity_rad_s) && std::fabs(js.velocity_rad_s) >= lim_.stuck_motion_min_rad_s;
    if (!cs_stale && (cs.status & status::kInvalid) == 0 && finite(cs.force_n)) {
      if (cs.force_n != cuff_prev_f_[j]) {
        cuff_same_[j] = 0;
      } else if (moving) {
        ++cuff_same_[j];
      }
      cuff_prev_f_[j] = cs.force_n;
    }
    const HumanState& hs = f->human[j];
    const bool hs_fresh = (hs.status & (status::kStale | status::kInvalid)) == 0 &&
                          !(hs.t_ns != 0 && hs.t_ns == human_t_ns_[j]) && finite(hs.angle_rad);
    human_t_ns_[j] = hs.t_ns;
    if (hs_fresh) {
      if (hs.angle_rad != human_prev_a_[j]) {
        human_same_[j] = 0;
      } else if (moving) {
        ++human_same_[j];
      }
      human_prev_a_[j] = hs.angle_rad;
    }
    stuck_trip =
        stuck_trip || (lim_.stuck_samples_max > 0 && (cuff_same_[j] >= lim_.stuck_samples_max ||
                                                      human_same_[j] >= lim_.stuck_samples_max));
    stale_trip = stale_trip || joint_stale_[j] > lim_.stale_ticks_max ||
                 cuff_stale_[j] > lim_.stale_ticks_max;
    // A sample that is new to us but old (delayed frames): older than the staleness tolerance
    // plus the one period of nominal latency is stale, with the same budget as repeated samples.
    stale_trip = stale_trip || too_old(f->t_ns, js.t_ns) || too_old(f->t_ns, cs.t_ns);
  }
  // Joint range: with the drive off the exo is a passive link the wearer moves (on a soft cuff
  // it overshoots at heel strike), so an excursion is recorded, not latched. INIT still waits for
  // an in-range reading before IDLE: out of range at power-up is more likely a bad calibration.
  bool range_out = false;
  bool grant_ok = true;
  for (std::size_t j = 0; j < n; ++j) {
    const double a = f->joints[j].angle_rad;
    range_out = range_out || (finite(a) && !within_joint_range(lim_, a));
    grant_ok = grant_ok && within_grant_range(lim_, a);
  }
  grant_ok_ = grant_ok;
  const bool passive = drive_off();
  const bool range_trips = range_out && (!passive || state_ == SafetyState::kInit);
  if (range_out && passive) {
    if (!passive_out_) ++passive_excursions_;
    passive_out_ = true;
    passive_excursion_tick_ = in.tick;
  } else {
    passive_out_ = false;
  }

  const std::uint32_t bits_all = f->status | in.hal_status;
  const bool overrun_trip =
      ((bits_all & status::kOverrun) != 0 && overruns_.record(in.tick)) || in.overrun_limit_tripped;

  if (!hb_seen_ || in.learner_heartbeat != hb_last_) {
    hb_seen_ = true;
    hb_last_ = in.learner_heartbeat;
    hb_since_tick_ = in.tick;
    learner_stalled_ = false;
  } else if (state_ == SafetyState::kZeroForce && !learner_stalled_ &&
             in.tick - hb_since_tick_ > lim_.learner_heartbeat_timeout_ticks) {
    learner_stalled_ = true;
    learner_stalled_tick_ = in.tick;
  }

  // Checks in priority order: the first one found is the reason reported.
  std::uint32_t estop_bits = 0;
  if (lim_.estop_source != EstopSource::kHal) estop_bits |= f->status;
  if (lim_.estop_source != EstopSource::kFrame) estop_bits |= in.hal_status;
  if ((estop_bits & status::kEstop) != 0) return FaultReason::kEstop;

  std::uint32_t ch_bits = bits_all;
  for (std::size_t j = 0; j < n; ++j) ch_bits |= f->joints[j].status | f->cuffs[j].status;
  if ((ch_bits & status::kDriveFault) != 0) return FaultReason::kDriveFault;
  if ((ch_bits & kHalFaultBits) != 0) return FaultReason::kHalFault;
  if (!in.watchdog_ok) return FaultReason::kWatchdog;

  for (std::size_t j = 0; j < n; ++j) {
    const JointState& js = f->joints[j];
    const HumanState& hs = f->human[j];
    if (!finite(js.angle_rad) || !finite(js.velocity_rad_s) || !finite(js.torque_nm) ||
        !finite(f->cuffs[j].force_n) || !finite(hs.angle_rad) || !finite(hs.velocity_rad_s)) {
      return FaultReason::kNonFinite;
    }
  }
  if (overrun_trip) return FaultReason::kOverruns;
  if (stale_trip) return FaultReason::kStaleSensor;
  for (std::size_t j = 0; j < n; ++j) {
    const JointState& js = f->joints[j];
    if (range_trips && !within_joint_range(lim_, js.angle_rad)) return FaultReason::kJointRange;
    if (!within_velocity(lim_, js.velocity_rad_s)) return FaultReason::kVelocity;
    if (std::fabs(js.torque_nm) > lim_.measured_torque_max_nm) return FaultReason::kTorque;
    if (!within_force(lim_, f->cuffs[j].force_n)) return FaultReason::kInteractionForce;
  }
  // Cuff-model plausibility: the three sensors of one cuff (θe, θh, F_int) must agree with the
  // spring-damper between them. A stuck, spiking or drifting channel breaks the agreement as soon
  // as its error exceeds the tolerance, before the real force can grow past it unseen.
  if (cons_trip || stuck_trip) return FaultReason::kImplausibleSensor;
  if (lim_.cuff_residual_max_n > 0.0) {
    constexpr std::uint32_t kNotFresh = status::kStale | status::kInvalid;
    for (std::size_t j = 0; j < n; ++j) {
      const JointState& js = f->joints[j];
      const HumanState& hs = f->human[j];
      const ForceState& cs = f->cuffs[j];
      if (((js.status | hs.status | cs.status) & kNotFresh) != 0) continue;
      const double pred = lim_.cuff_stiffness_n_rad * (hs.angle_rad - js.angle_rad) +
                          lim_.cuff_damping_n_s_rad * (hs.velocity_rad_s - js.velocity_rad_s);
      if (std::fabs(cs.force_n - pred) > lim_.cuff_residual_max_n) {
        return FaultReason::kImplausibleSensor;
      }
    }
  }
  return FaultReason::kNone;
}

FaultReason SafetySupervisor::check_command(const CommandFrame& cmd) const noexcept {
  if (cmd.mode != CommandMode::kTorque && cmd.mode != CommandMode::kDisabled) {
    return FaultReason::kBadCommand;
  }
  // Every slot, used or not: a NaN anywhere in the command is a bug upstream.
  for (double t : cmd.torque_nm) {
    if (!finite(t)) return FaultReason::kNonFinite;
  }
  if (cmd.mode == CommandMode::kDisabled) return FaultReason::kNone;  // output will be zero
  for (std::size_t j = 0; j < kMaxJoints; ++j) {
    if (!within_torque(lim_, cmd.torque_nm[j])) return FaultReason::kTorque;
    if (!within_torque_rate(lim_, cmd.torque_nm[j] - last_out_[j], dt_s_)) {
      return FaultReason::kTorqueRate;
    }
  }
  return FaultReason::kNone;
}

void SafetySupervisor::start_ramp(bool immediate) noexcept {
  ramp_from_ = last_out_;
  bool any = false;
  for (double t : last_out_) any = any || t != 0.0;
  ramp_left_ = (immediate || !any) ? 0 : ramp_ticks_;
  if (ramp_left_ == 0) last_out_.fill(0.0);
}

void SafetySupervisor::enter_fault(FaultReason r, std::uint64_t tick) noexcept {
  if (!apply(SafetyEvent::kFault)) return;
  reason_ = r;
  fault_tick_ = tick;
  pending_trip_ = FaultReason::kNone;
  start_ramp(cuts_immediately(r));
}

bool SafetySupervisor::step_ramp(CommandFrame& cmd) noexcept {
  if (ramp_left_ == 0) {
    output_disabled(cmd);
    return true;
  }
  --ramp_left_;
  // Linear in ticks: τ_i = τ_0 (N - i)/N for i = 1..N, so |τ| never grows and is exactly 0 at
  // i = N, the N-th tick counted from the detection tick.
  const double k = static_cast<double>(ramp_left_) / static_cast<double>(ramp_ticks_);
  for (std::size_t j = 0; j < kMaxJoints; ++j) last_out_[j] = ramp_from_[j] * k;
  if (ramp_left_ == 0) {
    output_disabled(cmd);
    return true;
  }
  cmd.torque_nm = last_out_;
  cmd.mode = CommandMode::kTorque;
  return false;
}

void SafetySupervisor::output_disabled(CommandFrame& cmd) noexcept {
  last_out_.fill(0.0);
  cmd.torque_nm.fill(0.0);
  cmd.mode = CommandMode::kDisabled;
}

SafetyState SafetySupervisor::process(const SafetyInputs& in, CommandFrame& cmd) noexcept {
  last_tick_ = in.tick;
  FaultReason r = check_inputs(in);
  last_input_issue_ = r;

  switch (state_) {
    case SafetyState::kInit:
      if (r == FaultReason::kNone) apply(SafetyEvent::kSane);
      pending_trip_ = FaultReason::kNone;
      output_disabled(cmd);
      return state_;
    case SafetyState::kFault:
      if (cuts_immediately(r)) ramp_left_ = 0;  // e-stop during the ramp cuts it short
      break;
    case SafetyState::kSafeStop:
      output_disabled(cmd);
      return state_;
    case SafetyState::kIdle:
    case SafetyState::kZeroForce:
    case SafetyState::kAssist:
      if (r == FaultReason::kNone && torque_allowed(state_)) r = check_command(cmd);
      if (r == FaultReason::kNone) r = pending_trip_;
      if (r != FaultReason::kNone) enter_fault(r, in.tick);
      break;
  }

  switch (state_) {
    case SafetyState::kFault:
      if (step_ramp(cmd)) apply(SafetyEvent::kRampDone);
      break;
    case SafetyState::kIdle:
      step_ramp(cmd);  // graceful stop after request(kIdle); disabled once at zero
      break;
    case SafetyState::kZeroForce:
    case SafetyState::kAssist:
      if (cmd.mode == CommandMode::kDisabled) {
        output_disabled(cmd);
      } else {
        last_out_ = cmd.torque_nm;
      }
      break;
    default:
      output_disabled(cmd);
      break;
  }
  return state_;
}

}  // namespace exo::core
