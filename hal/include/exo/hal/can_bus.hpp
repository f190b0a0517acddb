// The CAN transport seen by the CANopen master and the simulated drive.
//
// Implementations: SocketCanBus (Linux CAN_RAW), VirtualCanPort (in-process, lock-step with
// the virtual clock), SocketcandBus (socketcand raw mode over TCP, also reaches a real socketcand
// daemon), RecordingBus (decorator writing a candump log).
//
// RT contract: send(), receive() and poll_status() MUST NOT block, allocate or throw. receive()
// copies at most out.size() frames, so the caller bounds the work per tick. A full transmit
// queue drops the frame (send() returns false, counters().tx_dropped grows, kTxOverflow is
// reported) rather than waiting: a late torque command is worse than a missing one, the drive's
// PDO timeout then catches it.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>

#include "exo/hal/can_frame.hpp"

namespace exo::hal {

// Bus status bits (CanBus::poll_status()).
namespace busstat {
inline constexpr std::uint32_t kOk = 0;
inline constexpr std::uint32_t kBusOff = 1u << 0;           // controller is bus-off (level)
inline constexpr std::uint32_t kErrorPassive = 1u << 1;     // TEC/REC > 127 (level)
inline constexpr std::uint32_t kErrorWarning = 1u << 2;     // TEC/REC > 96 (level)
inline constexpr std::uint32_t kLostArbitration = 1u << 3;  // event since last poll
inline constexpr std::uint32_t kTxOverflow = 1u << 4;       // a frame was dropped on tx (event)
inline constexpr std::uint32_t kRxOverflow = 1u << 5;       // frames were lost on rx (event)
inline constexpr std::uint32_t kDisconnected = 1u << 6;     // transport gone (level)
inline constexpr std::uint32_t kProtocolError = 1u << 7;    // bit/stuff/form errors (event)
}  // namespace busstat

struct CanBusCounters {
  std::uint64_t tx = 0;
  std::uint64_t rx = 0;
  std::uint64_t tx_dropped = 0;
  std::uint64_t rx_dropped = 0;
  std::uint64_t error_frames = 0;
};

class CanBus {
 public:
  virtual ~CanBus() = default;
  CanBus() = default;
  CanBus(const CanBus&) = delete;
  CanBus& operator=(const CanBus&) = delete;

  // Queue one frame for transmission; false if dropped (queue full, bus-off, disconnected).
  virtual bool send(const CanFrame& f) noexcept = 0;
  // Copy up to out.size() received frames, oldest first; returns the number copied.
  virtual std::size_t receive(std::span<CanFrame> out) noexcept = 0;
  // Level bits plus the events seen since the previous call (events are cleared).
  virtual std::uint32_t poll_status() noexcept = 0;
  virtual const CanBusCounters& counters() const noexcept = 0;
  virtual std::string_view name() const noexcept = 0;
};

}  // namespace exo::hal
