// Safety envelope (contents of [safety] in config/safety.toml) and pure envelope checks that the
// supervisor and the strategy's rollout screening share, so both use the same definition of
// "inside the limits". All checks return false for NaN/Inf: a non-finite value is never safe.
#pragma once

#include <cmath>
#include <cstdint>
#include <filesystem>

#include "exo/core/safety_state.hpp"

namespace exo::cfg {
class Section;
}

namespace exo::core {

enum class EstopSource : std::uint8_t {
  kFrame,  // SensorFrame::status only (e-stop wired to the drive's digital input)
  kHal,    // SafetyInputs::hal_status only (e-stop read by the HAL, e.g. a GPIO)
  kAny,    // either (default: a bit set anywhere stops)
};

// Limits apply to every active joint (the paper's experiment actuates one knee).
struct SafetyLimits {
  double joint_min_rad = -0.1745;  // -10°: Fukuchi knee cycles reach -4° at heel strike
  double joint_max_rad = 1.9199;   // 110° knee flexion
  double velocity_max_rad_s = 6.0;
  double torque_max_nm = 30.0;           // commanded torque
  double measured_torque_max_nm = 40.0;  // measured/estimated joint torque
  double torque_rate_max_nm_s = 2000.0;  // 2 N·m per 1 ms tick
  double interaction_force_max_n = 40.0;
  std::uint32_t stale_ticks_max = 3;  // consecutive stale ticks tolerated per channel
  std::uint32_t overrun_window_ticks = 1000;
  std::uint32_t overruns_max_per_window = 5;  // trips on the (max+1)-th overrun in the window
  std::uint32_t learner_heartbeat_timeout_ticks = 2000;
  EstopSource estop_source = EstopSource::kAny;
  double ramp_time_s = 0.005;  // torque to zero within this time after detection (<= 10 ms)
  // Cuff-model plausibility (catches silent stuck/spike/drift faults on θe, θh or F_int): trips
  // kImplausibleSensor when |F_int − (k (θh − θe) + b (θ̇h − θ̇e))| > cuff_residual_max_n, checked
  // only while the human channel is fresh (no shank IMU: not checked). 0 disables the check.
  double cuff_stiffness_n_rad = 42.5;  // F_int per rad of θh − θe (paper: 1.05 N / 1.43°)
  double cuff_damping_n_s_rad = 1.0;   // F_int per rad/s of θ̇h − θ̇e
  double cuff_residual_max_n = 2.0;    // tolerated model residual [N]
  // Encoder vs drive velocity: a leaky sum (50-tick time constant) of θe(k) − θe(k−1) − θ̇e(k)·dt
  // beyond this trips kImplausibleSensor (a stuck or jumping angle while the drive reports
  // motion). 0 disables: off by default (synthetic test frames jump), on in config/safety.toml.
  double joint_consistency_max_rad = 0.0;
  // Torque is only granted (IDLE -> ZERO_FORCE) while every joint is at least this far inside
  // [joint_min_rad, joint_max_rad]: a passive exo resting at the limit would trip it at once.
  double grant_range_margin_rad = 0.0349;  // 2°
  // Stuck-at (frozen value) on the cuff force and the shank-IMU angle: a real load cell and IMU
  // always have noise, so a bitwise-identical value on stuck_samples_max consecutive fresh
  // samples while the joint moves (|θ̇e| >= stuck_motion_min_rad_s) trips kImplausibleSensor.
  // The encoder is not checked (a still, quantized encoder repeats legitimately). 0 disables:
  // off by default (synthetic test frames hold values), on in config/safety.toml.
  std::uint32_t stuck_samples_max = 0;
  double stuck_motion_min_rad_s = 0.1;

  // Throws std::invalid_argument naming the field; called by SafetySupervisor's constructor.
  void validate() const;
};

// Hard cap on overruns_max_per_window (the supervisor keeps a fixed ring of overrun ticks).
inline constexpr std::uint32_t kMaxOverrunsPerWindow = 63;
inline constexpr double kMaxRampTimeS = 0.010;

// Reads every key of the [safety] table `s` (defaults from the paper / design), rejects bad
// values and unknown keys with file:line:key (exo::cfg::ConfigError), calls s.finish().
SafetyLimits load_safety(exo::cfg::Section& s);
// Loads a whole file: requires a [safety] table and nothing else at the root.
SafetyLimits load_safety_file(const std::filesystem::path& file);

// ---- pure envelope checks (noexcept, no allocation; usable on the RT path and in screening) --
// `margin` in (0, 1] shrinks the envelope: 0.9 keeps 10 % headroom so that a screened rollout
// plus tracking error does not trip the supervisor. The joint range shrinks about its centre.

constexpr bool finite(double v) noexcept { return v == v && v - v == 0.0; }

inline bool within_joint_range(const SafetyLimits& l, double angle_rad,
                               double margin = 1.0) noexcept {
  // Shrink each end by the same amount; margin = 1 compares against the limits exactly (a
  // centre +- half-width form would round, so a value exactly at the limit could trip).
  const double shrink = 0.5 * (l.joint_max_rad - l.joint_min_rad) * (1.0 - margin);
  return finite(angle_rad) && angle_rad >= l.joint_min_rad + shrink &&
         angle_rad <= l.joint_max_rad - shrink;
}
// Inside the range shrunk by `margin_rad` at each end (the torque-grant check).
inline bool within_grant_range(const SafetyLimits& l, double angle_rad) noexcept {
  return finite(angle_rad) && angle_rad >= l.joint_min_rad + l.grant_range_margin_rad &&
         angle_rad <= l.joint_max_rad - l.grant_range_margin_rad;
}
inline bool within_velocity(const SafetyLimits& l, double v_rad_s, double margin = 1.0) noexcept {
  return finite(v_rad_s) && std::fabs(v_rad_s) <= l.velocity_max_rad_s * margin;
}
inline bool within_force(const SafetyLimits& l, double f_n, double margin = 1.0) noexcept {
  return finite(f_n) && std::fabs(f_n) <= l.interaction_force_max_n * margin;
}
inline bool within_torque(const SafetyLimits& l, double tau_nm, double margin = 1.0) noexcept {
  return finite(tau_nm) && std::fabs(tau_nm) <= l.torque_max_nm * margin;
}
inline bool within_torque_rate(const SafetyLimits& l, double dtau_nm, double dt_s,
                               double margin = 1.0) noexcept {
  return finite(dtau_nm) && std::fabs(dtau_nm) <= l.torque_rate_max_nm_s * dt_s * margin;
}

// The reason the first violated limit would be reported with (kNone when inside). Order matches
// the supervisor's priority: non-finite, range, velocity, force.
inline FaultReason envelope_violation(const SafetyLimits& l, double angle_rad, double v_rad_s,
                                      double f_n, double margin = 1.0) noexcept {
  if (!finite(angle_rad) || !finite(v_rad_s) || !finite(f_n)) return FaultReason::kNonFinite;
  if (!within_joint_range(l, angle_rad, margin)) return FaultReason::kJointRange;
  if (!within_velocity(l, v_rad_s, margin)) return FaultReason::kVelocity;
  if (!within_force(l, f_n, margin)) return FaultReason::kInteractionForce;
  return FaultReason::kNone;
}
inline bool within_envelope(const SafetyLimits& l, double angle_rad, double v_rad_s, double f_n,
                            double margin = 1.0) noexcept {
  return envelope_violation(l, angle_rad, v_rad_s, f_n, margin) == FaultReason::kNone;
}

}  // namespace exo::core
