// CANopen (CiA 301) predefined connection set and NMT vocabulary.
#pragma once

#include <cstdint>

#include "exo/hal/can_frame.hpp"

namespace exo::hal::canopen {

inline constexpr std::uint32_t kNmt = 0x000;
inline constexpr std::uint32_t kSync = 0x080;
inline constexpr std::uint32_t kEmcyBase = 0x080;                            // + node id
inline constexpr std::uint32_t kTpdoBase[4] = {0x180, 0x280, 0x380, 0x480};  // + node id
inline constexpr std::uint32_t kRpdoBase[4] = {0x200, 0x300, 0x400, 0x500};  // + node id
inline constexpr std::uint32_t kSdoTxBase = 0x580;  // server -> client, + node id
inline constexpr std::uint32_t kSdoRxBase = 0x600;  // client -> server, + node id
inline constexpr std::uint32_t kHeartbeatBase = 0x700;

inline constexpr std::uint8_t kMaxNodeId = 127;

// NMT command specifiers (byte 0 of the NMT frame; byte 1 = node id, 0 = all nodes).
enum class NmtCommand : std::uint8_t {
  kStart = 0x01,
  kStop = 0x02,
  kEnterPreOperational = 0x80,
  kResetNode = 0x81,
  kResetCommunication = 0x82,
};

// NMT states as carried in the heartbeat byte.
enum class NmtState : std::uint8_t {
  kBootUp = 0x00,
  kStopped = 0x04,
  kOperational = 0x05,
  kPreOperational = 0x7F,
  kUnknown = 0xFF,
};

inline CanFrame nmt_frame(NmtCommand cmd, std::uint8_t node) noexcept {
  CanFrame f;
  f.id = kNmt;
  f.len = 2;
  f.data[0] = static_cast<std::uint8_t>(cmd);
  f.data[1] = node;
  return f;
}

inline CanFrame sync_frame() noexcept {
  CanFrame f;
  f.id = kSync;
  f.len = 0;
  return f;
}

inline CanFrame heartbeat_frame(std::uint8_t node, NmtState s) noexcept {
  CanFrame f;
  f.id = kHeartbeatBase + node;
  f.len = 1;
  f.data[0] = static_cast<std::uint8_t>(s);
  return f;
}

const char* nmt_state_name(NmtState s) noexcept;

// Little-endian helpers (CANopen is little-endian on the wire).
inline void put_le(std::uint8_t* p, std::uint64_t v, std::size_t n) noexcept {
  for (std::size_t i = 0; i < n; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
inline std::uint64_t get_le(const std::uint8_t* p, std::size_t n) noexcept {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return v;
}

}  // namespace exo::hal::canopen
