#include "exo/core/safety_state.hpp"

namespace exo::core {

const char* to_string(SafetyState s) noexcept {
  switch (s) {
    case SafetyState::kInit:
      return "INIT";
    case SafetyState::kIdle:
      return "IDLE";
    case SafetyState::kZeroForce:
      return "ZERO_FORCE";
    case SafetyState::kAssist:
      return "ASSIST";
    case SafetyState::kFault:
      return "FAULT";
    case SafetyState::kSafeStop:
      return "SAFE_STOP";
  }
  return "?";
}

const char* to_string(FaultReason r) noexcept {
  switch (r) {
    case FaultReason::kNone:
      return "none";
    case FaultReason::kJointRange:
      return "joint_range";
    case FaultReason::kVelocity:
      return "velocity";
    case FaultReason::kTorque:
      return "torque";
    case FaultReason::kTorqueRate:
      return "torque_rate";
    case FaultReason::kInteractionForce:
      return "interaction_force";
    case FaultReason::kStaleSensor:
      return "stale_sensor";
    case FaultReason::kNonFinite:
      return "non_finite";
    case FaultReason::kOverruns:
      return "overruns";
    case FaultReason::kLearnerHeartbeat:
      return "learner_heartbeat";
    case FaultReason::kEstop:
      return "estop";
    case FaultReason::kHalFault:
      return "hal_fault";
    case FaultReason::kDriveFault:
      return "drive_fault";
    case FaultReason::kWatchdog:
      return "watchdog";
    case FaultReason::kPolicyRejected:
      return "policy_rejected";
    case FaultReason::kBadCommand:
      return "bad_command";
    case FaultReason::kExternal:
      return "external";
    case FaultReason::kImplausibleSensor:
      return "implausible_sensor";
  }
  return "?";
}

const char* to_string(SafetyEvent e) noexcept {
  switch (e) {
    case SafetyEvent::kSane:
      return "sane";
    case SafetyEvent::kRequestIdle:
      return "request_idle";
    case SafetyEvent::kRequestZeroForce:
      return "request_zero_force";
    case SafetyEvent::kRequestAssist:
      return "request_assist";
    case SafetyEvent::kFault:
      return "fault";
    case SafetyEvent::kRampDone:
      return "ramp_done";
    case SafetyEvent::kReset:
      return "reset";
  }
  return "?";
}

}  // namespace exo::core
