// The safety supervisor's vocabulary: its states, the reasons it can trip, the events that move
// it, and the one transition table. Everything here is constexpr so the table can be checked at
// compile time and printed in docs/safety.md; the guards (are the inputs sane? is the ramp done?)
// live in SafetySupervisor, the structure of the state machine lives here only.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>

namespace exo::core {

enum class SafetyState : std::uint8_t {
  kInit,       // power-up: drive disabled, waiting for the first sane inputs
  kIdle,       // drive disabled (after a ramp to zero when coming from an active state)
  kZeroForce,  // learning: the strategy's zero-force (transparent) law drives the joint
  kAssist,     // power augmentation with the last accepted policy
  kFault,      // a limit tripped: torque ramps to zero, commands from the strategy are ignored
  kSafeStop,   // drive disabled, latched until reset() with sane inputs
};
inline constexpr std::size_t kNumSafetyStates = 6;

// Why the supervisor tripped. The first reason detected is latched with its tick; later ones are
// ignored until reset (they are consequences more often than causes).
enum class FaultReason : std::uint8_t {
  kNone,
  kJointRange,        // |angle| outside [joint_min_rad, joint_max_rad]
  kVelocity,          // |θ̇| > velocity_max_rad_s
  kTorque,            // |commanded τ| > torque_max_nm or |measured τ| > measured_torque_max_nm
  kTorqueRate,        // |Δτ_cmd|/dt > torque_rate_max_nm_s
  kInteractionForce,  // |F_int| > interaction_force_max_n
  kStaleSensor,       // a joint or cuff channel stale for more than stale_ticks_max ticks
  kNonFinite,         // NaN/Inf in a sensor field or in the proposed command
  kOverruns,          // executive overrun budget exhausted (flag or kOverrun bits in window)
  kLearnerHeartbeat,  // advisory only (never latched): learner stopped beating while learning
  kEstop,             // status::kEstop asserted
  kHalFault,          // bus-off, comm timeout, invalid sample, or a malformed frame
  kDriveFault,        // drive reports a fault (CiA 402 fault / EMCY)
  kWatchdog,          // external watchdog not OK
  kPolicyRejected,    // raised by the strategy through SafetySupervisor::trip()
  kBadCommand,        // command mode is not a CommandMode value (corrupted command frame)
  kExternal,          // any other trip() by a caller (fault injection, operator)
  // Sensors inconsistent with each other (cuff model, encoder vs velocity): stuck/spike/drift.
  kImplausibleSensor,
};
inline constexpr std::size_t kNumFaultReasons = 18;

// Events that move the state machine. kFault is raised by detection or trip(); the kRequest*
// events by request(); kSane by the first sane tick in INIT; kRampDone when the FAULT ramp has
// reached zero torque; kReset by reset().
enum class SafetyEvent : std::uint8_t {
  kSane,
  kRequestIdle,
  kRequestZeroForce,
  kRequestAssist,
  kFault,
  kRampDone,
  kReset,
};
inline constexpr std::size_t kNumSafetyEvents = 7;

namespace detail {
using S = SafetyState;
inline constexpr std::optional<SafetyState> kNo = std::nullopt;
// Rows: current state; columns: event in SafetyEvent order. nullopt = refused / ignored.
// clang-format off
inline constexpr std::array<std::array<std::optional<SafetyState>, kNumSafetyEvents>, kNumSafetyStates>
    kTransitions{{
  //               kSane     kRequestIdle kRequestZeroForce kRequestAssist kFault     kRampDone     kReset
  /* kInit     */ {S::kIdle, kNo,         kNo,              kNo,           kNo,       kNo,          kNo},
  /* kIdle     */ {kNo,      kNo,         S::kZeroForce,    kNo,           S::kFault, kNo,          kNo},
  /* kZeroForce*/ {kNo,      S::kIdle,    kNo,              S::kAssist,    S::kFault, kNo,          kNo},
  /* kAssist   */ {kNo,      S::kIdle,    S::kZeroForce,    kNo,           S::kFault, kNo,          kNo},
  /* kFault    */ {kNo,      kNo,         kNo,              kNo,           kNo,       S::kSafeStop, kNo},
  /* kSafeStop */ {kNo,      kNo,         kNo,              kNo,           kNo,       kNo,          S::kIdle},
}};
// clang-format on
}  // namespace detail

// The only place that says which state follows which. nullopt: the event is refused in `from`.
constexpr std::optional<SafetyState> transition(SafetyState from, SafetyEvent ev) noexcept {
  const auto s = static_cast<std::size_t>(from);
  const auto e = static_cast<std::size_t>(ev);
  if (s >= kNumSafetyStates || e >= kNumSafetyEvents) return std::nullopt;
  return detail::kTransitions[s][e];
}

// True in the states where the strategy's torque command may reach the drive.
constexpr bool torque_allowed(SafetyState s) noexcept {
  return s == SafetyState::kZeroForce || s == SafetyState::kAssist;
}

const char* to_string(SafetyState s) noexcept;
const char* to_string(FaultReason r) noexcept;
const char* to_string(SafetyEvent e) noexcept;

}  // namespace exo::core
