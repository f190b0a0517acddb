#include "exo/hal/cia402.hpp"

namespace exo::hal::cia402 {

State decode(std::uint16_t s) noexcept {
  // Masks from CiA 402 Table 30 (x = don't care).
  if ((s & 0x4F) == 0x00) return State::kNotReadyToSwitchOn;
  if ((s & 0x4F) == 0x40) return State::kSwitchOnDisabled;
  if ((s & 0x6F) == 0x21) return State::kReadyToSwitchOn;
  if ((s & 0x6F) == 0x23) return State::kSwitchedOn;
  if ((s & 0x6F) == 0x27) return State::kOperationEnabled;
  if ((s & 0x6F) == 0x07) return State::kQuickStopActive;
  if ((s & 0x4F) == 0x0F) return State::kFaultReactionActive;
  if ((s & 0x4F) == 0x08) return State::kFault;
  // Undefined bit patterns are treated as a fault: never as "enabled".
  return State::kFault;
}

const char* state_name(State s) noexcept {
  switch (s) {
    case State::kNotReadyToSwitchOn:
      return "not ready to switch on";
    case State::kSwitchOnDisabled:
      return "switch on disabled";
    case State::kReadyToSwitchOn:
      return "ready to switch on";
    case State::kSwitchedOn:
      return "switched on";
    case State::kOperationEnabled:
      return "operation enabled";
    case State::kQuickStopActive:
      return "quick stop active";
    case State::kFaultReactionActive:
      return "fault reaction active";
    case State::kFault:
      return "fault";
  }
  return "?";
}

std::uint16_t sw::encode(State s) noexcept {
  switch (s) {
    case State::kNotReadyToSwitchOn:
      return 0x0000;
    case State::kSwitchOnDisabled:
      return 0x0040;
    case State::kReadyToSwitchOn:
      return 0x0021 | kVoltageEnabled;
    case State::kSwitchedOn:
      return 0x0023 | kVoltageEnabled;
    case State::kOperationEnabled:
      return 0x0027 | kVoltageEnabled;
    case State::kQuickStopActive:
      return 0x0007 | kVoltageEnabled;
    case State::kFaultReactionActive:
      return 0x000F;
    case State::kFault:
      return 0x0008;
  }
  return 0x0008;
}

void Master::set_target(Target t, std::int64_t now_ns) noexcept {
  if (t != target_) since_ns_ = now_ns;
  target_ = t;
  timed_out_ = false;
}

std::uint16_t Master::step(std::uint16_t statusword, std::int64_t now_ns) noexcept {
  const State s = decode(statusword);
  if (!have_state_ || s != state_) {
    state_ = s;
    since_ns_ = now_ns;
    have_state_ = true;
  }
  std::uint16_t out = cw::kDisableVoltage;
  bool settled = false;
  if (target_ == Target::kEnabled) {
    switch (s) {
      case State::kNotReadyToSwitchOn:
        out = cw::kDisableVoltage;
        break;  // self-test running
      case State::kSwitchOnDisabled:
        out = cw::kShutdown;
        break;
      case State::kReadyToSwitchOn:
        out = cw::kSwitchOn;
        break;
      case State::kSwitchedOn:
        out = cw::kEnableOperation;
        break;
      case State::kOperationEnabled:
        out = cw::kEnableOperation;
        settled = true;
        break;
      case State::kQuickStopActive:
        out = cw::kDisableVoltage;
        break;
      case State::kFaultReactionActive:
        out = cw::kDisableVoltage;
        break;
      case State::kFault:
        if (reset_pending_) {
          // Rising edge: bit 7 low for one cycle, then high until the drive leaves Fault.
          out = reset_edge_sent_ ? cw::kFaultReset : cw::kDisableVoltage;
          reset_edge_sent_ = true;
        } else {
          out = cw::kDisableVoltage;
          settled = true;  // a drive fault without a reset request is a resting state
        }
        break;
    }
    if (s != State::kFault && reset_edge_sent_) {
      reset_pending_ = false;
      reset_edge_sent_ = false;
    }
  } else {
    // Disable voltage from every state: transition 7/9/10/12 to switch on disabled; the motor
    // is unpowered and the exoskeleton backdrivable.
    out = cw::kDisableVoltage;
    settled =
        s == State::kSwitchOnDisabled || s == State::kNotReadyToSwitchOn || s == State::kFault;
  }
  settled_ = settled;
  if (!settled && now_ns - since_ns_ > timeout_ns_ && !timed_out_) {
    timed_out_ = true;
    stuck_in_ = s;
  }
  last_cw_ = out;
  return out;
}

}  // namespace exo::hal::cia402
