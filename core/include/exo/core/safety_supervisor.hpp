// Safety supervisor: the last stage of every tick before hal.write(). It checks the sensor frame
// and the strategy's proposed command against SafetyLimits, drives the state machine of
// safety_state.hpp, and overrides the command (ramp to zero, then drive disabled) when not safe.
//
// Threading: every member function must be called from the RT thread that calls process();
// operator requests from other threads go through the executive's wait-free exchange. The
// supervisor itself holds no locks and never allocates after construction.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

#include "exo/core/frames.hpp"
#include "exo/core/safety_limits.hpp"
#include "exo/core/safety_state.hpp"

namespace exo::core {

struct SafetyInputs {
  const SensorFrame* sensors = nullptr;    // this tick's frame (null = malformed -> kHalFault)
  std::uint64_t tick = 0;                  // executive tick number (recorded with a fault)
  std::uint32_t hal_status = status::kOk;  // Hal-level status bits (bus, drive, e-stop, overrun)
  bool overrun_limit_tripped = false;      // executive's own overrun budget exhausted
  std::uint64_t learner_heartbeat = 0;     // counter the learner task increments
  bool watchdog_ok = true;                 // external watchdog state
};

// Sliding-window overrun counter: trips when more than `max_per_window` overrun ticks fall within
// any `window_ticks` consecutive ticks. Exact (a ring of the last max+1 overrun ticks), O(1).
class OverrunWindow {
 public:
  OverrunWindow(std::uint32_t window_ticks, std::uint32_t max_per_window) noexcept;
  // Records an overrun at `tick` (ticks must be non-decreasing); true when the budget is exceeded.
  bool record(std::uint64_t tick) noexcept;
  void clear() noexcept;

 private:
  std::array<std::uint64_t, kMaxOverrunsPerWindow + 1> ring_{};
  std::uint32_t cap_;  // max_per_window + 1
  std::uint32_t head_ = 0;
  std::uint32_t count_ = 0;
  std::uint64_t window_;
};

class SafetySupervisor {
 public:
  // Throws std::invalid_argument on invalid limits or dt_s <= 0 (start-up only).
  explicit SafetySupervisor(const SafetyLimits& limits, double dt_s);

  // Checks inputs and the proposed command; overrides cmd (ramp to zero, disable) when not safe.
  // Only cmd.torque_nm and cmd.mode are written. Returns the state after this tick.
  SafetyState process(const SafetyInputs& in, CommandFrame& cmd) noexcept;

  // Operator/strategy requests: IDLE->ZERO_FORCE (needs sane inputs), ZERO_FORCE->ASSIST,
  // ASSIST->ZERO_FORCE (relearn), ZERO_FORCE/ASSIST->IDLE (torque ramps to zero first).
  // Returns true iff the transition happened; everything else (incl. self-transitions) is refused.
  bool request(SafetyState target) noexcept;

  // Leaves SAFE_STOP for IDLE when the last processed inputs were sane (e-stop released, no
  // limit violated, sensors fresh). Returns true iff it did.
  bool reset() noexcept;

  // Raise a fault from outside (strategy: kPolicyRejected; executive: kWatchdog; injection:
  // kExternal). Applied by the next process() call (detection latency 1 tick). Ignored (false)
  // in INIT, FAULT and SAFE_STOP, or when `r` is kNone/kLearnerHeartbeat.
  bool trip(FaultReason r) noexcept;

  SafetyState state() const noexcept { return state_; }
  FaultReason reason() const noexcept { return reason_; }
  std::uint64_t fault_tick() const noexcept { return fault_tick_; }
  std::string_view reason_name() const noexcept { return to_string(reason_); }

  // Learner heartbeat advisory (never a fault): true while in ZERO_FORCE and the heartbeat has
  // not changed for more than learner_heartbeat_timeout_ticks. The strategy must then stop
  // learning and keep the last accepted policy (see docs/safety.md). Clears when it beats again.
  bool learner_stalled() const noexcept { return learner_stalled_; }
  std::uint64_t learner_stalled_tick() const noexcept { return learner_stalled_tick_; }

  // Joint-range excursions while the drive is off (INIT, IDLE after its ramp, SAFE_STOP): the
  // wearer moving a passive link, not a controller fault. Recorded, never latched; torque is
  // only granted again once the joint is back inside the grant range (grant_range_margin_rad).
  std::uint64_t passive_range_excursions() const noexcept { return passive_excursions_; }
  std::uint64_t last_passive_excursion_tick() const noexcept { return passive_excursion_tick_; }
  bool passive_range_excursion() const noexcept { return passive_out_; }
  // Every active joint of the last processed frame inside the grant range.
  bool grant_range_ok() const noexcept { return grant_ok_; }

  // True when the last processed inputs violated nothing (first violated reason otherwise).
  bool inputs_sane() const noexcept { return last_input_issue_ == FaultReason::kNone; }
  FaultReason last_input_issue() const noexcept { return last_input_issue_; }
  bool ramping() const noexcept { return ramp_left_ > 0; }
  // Ticks from detection (inclusive) to zero torque + disabled: floor(ramp_time_s / dt_s).
  std::uint32_t ramp_ticks() const noexcept { return ramp_ticks_; }
  double stated_ramp_time_s() const noexcept { return ramp_ticks_ * dt_s_; }
  const SafetyLimits& limits() const noexcept { return lim_; }

 private:
  FaultReason check_inputs(const SafetyInputs& in) noexcept;
  // No torque can reach the joint this tick: INIT, SAFE_STOP, IDLE once its ramp has ended.
  bool drive_off() const noexcept;
  // Sample older than (stale_ticks_max + 1) periods at the frame's time (both stamps non-zero).
  bool too_old(std::int64_t frame_ns, std::int64_t sample_ns) const noexcept;
  FaultReason check_command(const CommandFrame& cmd) const noexcept;
  void enter_fault(FaultReason r, std::uint64_t tick) noexcept;
  void start_ramp(bool immediate) noexcept;
  // Writes this tick's ramp output into cmd; returns true when the ramp has finished.
  bool step_ramp(CommandFrame& cmd) noexcept;
  void output_disabled(CommandFrame& cmd) noexcept;
  bool apply(SafetyEvent ev) noexcept;

  SafetyLimits lim_;
  double dt_s_;
  std::uint32_t ramp_ticks_;
  std::int64_t age_max_ns_ = 0;

  SafetyState state_ = SafetyState::kInit;
  FaultReason reason_ = FaultReason::kNone;
  std::uint64_t fault_tick_ = 0;
  FaultReason pending_trip_ = FaultReason::kNone;
  FaultReason last_input_issue_ = FaultReason::kHalFault;  // nothing seen yet = not sane
  std::uint64_t last_tick_ = 0;

  // Output stage: last torque written and the ramp that takes it to zero.
  std::array<double, kMaxJoints> last_out_{};
  std::array<double, kMaxJoints> ramp_from_{};
  std::uint32_t ramp_left_ = 0;  // ticks left; 0 = no ramp in progress

  // Staleness per channel: consecutive stale ticks and last timestamp.
  std::array<std::uint32_t, kMaxJoints> joint_stale_{};
  std::array<std::uint32_t, kMaxJoints> cuff_stale_{};
  std::array<std::int64_t, kMaxJoints> joint_t_ns_{};
  std::array<std::int64_t, kMaxJoints> cuff_t_ns_{};
  // Encoder/velocity consistency per joint (leaky sum, previous fresh angle).
  std::array<double, kMaxJoints> joint_cons_{};
  std::array<double, kMaxJoints> joint_prev_angle_{};
  std::array<bool, kMaxJoints> joint_prev_ok_{};
  std::array<std::int64_t, kMaxJoints> joint_prev_t_ns_{};

  // Stuck-at detector (cuff force, shank-IMU angle): consecutive identical fresh samples.
  std::array<std::uint32_t, kMaxJoints> cuff_same_{};
  std::array<double, kMaxJoints> cuff_prev_f_{};
  std::array<std::uint32_t, kMaxJoints> human_same_{};
  std::array<double, kMaxJoints> human_prev_a_{};
  std::array<std::int64_t, kMaxJoints> human_t_ns_{};

  OverrunWindow overruns_;

  // Passive joint-range excursions (drive off): episodes, last tick, currently outside.
  std::uint64_t passive_excursions_ = 0;
  std::uint64_t passive_excursion_tick_ = 0;
  bool passive_out_ = false;
  bool grant_ok_ = false;

  std::uint64_t hb_last_ = 0;
  std::uint64_t hb_since_tick_ = 0;  // tick of the last beat, or of entry into ZERO_FORCE
  bool hb_seen_ = false;
  bool learner_stalled_ = false;
  std::uint64_t learner_stalled_tick_ = 0;
};

}  // namespace exo::core
