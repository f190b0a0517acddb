// One classic CAN frame as the HAL sees it, plus the candump log line format.
//
// The layout is deliberately not `struct can_frame` from <linux/can.h>: the virtual buses and the
// socketcand transport must build where AF_CAN does not exist, and the kernel struct carries
// its flags inside can_id. Conversion happens only inside SocketCanBus.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace exo::hal {

struct CanFrame {
  static constexpr std::uint8_t kEff = 1u << 0;  // 29-bit identifier
  static constexpr std::uint8_t kRtr = 1u << 1;  // remote transmission request
  static constexpr std::uint8_t kErr = 1u << 2;  // error frame (id holds CAN_ERR_* class bits)

  std::uint32_t id = 0;
  std::uint8_t len = 0;  // 0..8
  std::uint8_t flags = 0;
  std::array<std::uint8_t, 8> data{};
  std::int64_t t_ns = 0;  // receive (or transmit) timestamp, bus time base

  bool eff() const noexcept { return (flags & kEff) != 0; }
  bool rtr() const noexcept { return (flags & kRtr) != 0; }
};

// Build a data frame (RT-safe helper used by the protocol encoders).
inline CanFrame make_frame(std::uint32_t id, std::uint8_t len,
                           const std::uint8_t* bytes = nullptr) noexcept {
  CanFrame f;
  f.id = id;
  f.len = len > 8 ? 8 : len;
  if (bytes != nullptr) {
    for (std::size_t i = 0; i < f.len; ++i) f.data[i] = bytes[i];
  }
  return f;
}

// candump log line: "(<sec>.<usec>) <iface> <id>#<data>" (cansend frame syntax: 3 hex digits for
// SFF ids, 8 for EFF, "#R" for RTR). Writes at most `cap` bytes including the terminating NUL and
// returns the length written (0 if it did not fit). No trailing newline. RT-safe.
std::size_t format_candump(char* out, std::size_t cap, const CanFrame& f,
                           std::string_view iface) noexcept;
// Inverse of format_candump; returns false for a malformed line. Accepts '.' data separators.
bool parse_candump(std::string_view line, CanFrame& f, std::string_view* iface = nullptr) noexcept;

}  // namespace exo::hal
