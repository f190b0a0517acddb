// CiA 402 drive profile: statusword decoding, controlword commands and the master-side state
// machine that walks a drive to "operation enabled" (and back) with a timeout on every
// transition.
//
// Power state machine (CiA 402 §6.1): not ready to switch on -> switch on disabled -(shutdown)->
// ready to switch on -(switch on)-> switched on -(enable operation)-> operation enabled.
// Fault -> fault reset on a RISING edge of controlword bit 7 (a level would re-trigger nothing
// on most drives, ros_canopen#138) -> switch on disabled.
#pragma once

#include <cstdint>

namespace exo::hal::cia402 {

enum class State : std::uint8_t {
  kNotReadyToSwitchOn,
  kSwitchOnDisabled,
  kReadyToSwitchOn,
  kSwitchedOn,
  kOperationEnabled,
  kQuickStopActive,
  kFaultReactionActive,
  kFault,
};

State decode(std::uint16_t statusword) noexcept;
const char* state_name(State s) noexcept;

namespace cw {
inline constexpr std::uint16_t kDisableVoltage = 0x0000;
inline constexpr std::uint16_t kQuickStop = 0x0002;
inline constexpr std::uint16_t kShutdown = 0x0006;
inline constexpr std::uint16_t kSwitchOn = 0x0007;  // also "disable operation"
inline constexpr std::uint16_t kEnableOperation = 0x000F;
inline constexpr std::uint16_t kFaultReset = 0x0080;
}  // namespace cw

namespace sw {
inline constexpr std::uint16_t kReadyToSwitchOn = 1u << 0;
inline constexpr std::uint16_t kSwitchedOn = 1u << 1;
inline constexpr std::uint16_t kOperationEnabled = 1u << 2;
inline constexpr std::uint16_t kFault = 1u << 3;
inline constexpr std::uint16_t kVoltageEnabled = 1u << 4;
inline constexpr std::uint16_t kQuickStop = 1u << 5;  // active low: 1 = not in quick stop
inline constexpr std::uint16_t kSwitchOnDisabled = 1u << 6;
inline constexpr std::uint16_t kWarning = 1u << 7;
inline constexpr std::uint16_t kRemote = 1u << 9;
// Statusword for a given state (drive side / tests).
std::uint16_t encode(State s) noexcept;
}  // namespace sw

inline constexpr std::int8_t kModeCyclicSyncTorque = 10;  // 0x6060 value for CST

// Master-side walker. Each control cycle: feed the drive's latest statusword, send the
// returned controlword. RT-safe.
class Master {
 public:
  enum class Target : std::uint8_t { kDisabled, kEnabled };

  void configure(std::int64_t transition_timeout_ns) noexcept {
    timeout_ns_ = transition_timeout_ns;
  }
  void set_target(Target t, std::int64_t now_ns) noexcept;
  Target target() const noexcept { return target_; }
  // Arms one fault reset (rising edge of bit 7) for the next time the drive is in Fault.
  void request_fault_reset() noexcept { reset_pending_ = true; }

  std::uint16_t step(std::uint16_t statusword, std::int64_t now_ns) noexcept;

  State state() const noexcept { return state_; }
  // True when the drive sat in one state longer than the transition timeout while a
  // transition was being commanded (latched until set_target()).
  bool timed_out() const noexcept { return timed_out_; }
  State stuck_in() const noexcept { return stuck_in_; }
  bool settled() const noexcept { return settled_; }

 private:
  std::int64_t timeout_ns_ = 200'000'000;
  Target target_ = Target::kDisabled;
  State state_ = State::kNotReadyToSwitchOn;
  bool have_state_ = false;
  std::int64_t since_ns_ = 0;
  bool reset_pending_ = false;
  bool reset_edge_sent_ = false;
  std::uint16_t last_cw_ = 0;
  bool timed_out_ = false;
  State stuck_in_ = State::kNotReadyToSwitchOn;
  bool settled_ = false;
};

}  // namespace exo::hal::cia402
