// Fault reasons of the SPEX backend. Any of them puts the backend into its defined fault state:
// zero torque, every drive commanded to "disable voltage" (switch on disabled: motor unpowered,
// the exoskeleton backdrivable), enabled() false, read()/write() return HalStatus::kFault, until
// enable() clears the latch once the cause is gone.
#pragma once

#include <cstdint>

namespace exo::hal {

enum class SpexFaultKind : std::uint8_t {
  kHeartbeatTimeout,   // no heartbeat within heartbeat_timeout_ms
  kEmcy,               // emergency message (code = EMCY error code)
  kSdoAbort,           // configuration SDO aborted (code = abort code)
  kSdoTimeout,         // configuration SDO not answered
  kBusOff,             // CAN controller bus-off / transport disconnected
  kFrameStorm,         // rx budget exhausted storm_ticks ticks in a row
  kPdoTimeout,         // TPDO older than pdo_timeout_ms while operational
  kTransitionTimeout,  // CiA 402 transition not completed (code = stuck state)
  kDriveFault,         // statusword reports Fault (code = statusword)
  kDriveRebooted,      // boot-up message: drive power cycle / reset
  kNmtStateLost,       // drive left NMT operational (code = NMT state)
  kNotCia402,          // device type 0x1000 is not a CiA 402 drive (code = value)
  kStartupTimeout,     // start() deadline passed
};

struct SpexFault {
  SpexFaultKind kind{};
  std::uint8_t node = 0;  // 0 = bus-level
  std::uint32_t code = 0;
  std::int64_t t_ns = 0;
};

const char* spex_fault_name(SpexFaultKind k) noexcept;
// Name of the code for kinds that carry a named code (SDO abort, EMCY, NMT/CiA 402 state).
const char* spex_fault_code_name(const SpexFault& f) noexcept;

}  // namespace exo::hal
