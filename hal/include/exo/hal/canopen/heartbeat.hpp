// Heartbeat consumer for one producer node (CiA 301 §7.2.8.3.2.2).
#pragma once

#include <cstdint>

#include "exo/hal/canopen/cob.hpp"

namespace exo::hal::canopen {

class HeartbeatConsumer {
 public:
  enum class Event : std::uint8_t { kNone, kBootUp, kStateChange };

  void configure(std::uint8_t node, std::int64_t timeout_ns) noexcept {
    node_ = node;
    timeout_ns_ = timeout_ns;
  }
  // Arms the timeout from now (e.g. when the consumer starts watching).
  void arm(std::int64_t now_ns) noexcept {
    last_ns_ = now_ns;
    armed_ = true;
  }
  void disarm() noexcept { armed_ = false; }

  // Returns kBootUp for a boot-up message (node restarted: power cycle or reset).
  Event on_frame(const CanFrame& f, std::int64_t now_ns) noexcept {
    if (f.id != kHeartbeatBase + node_ || f.len < 1 || f.rtr()) return Event::kNone;
    last_ns_ = now_ns;
    armed_ = true;
    seen_ = true;
    const auto s = static_cast<NmtState>(f.data[0] & 0x7F);
    const NmtState prev = state_;
    state_ = s;
    if (s == NmtState::kBootUp) return Event::kBootUp;
    return s != prev ? Event::kStateChange : Event::kNone;
  }
  bool timed_out(std::int64_t now_ns) const noexcept {
    return armed_ && now_ns - last_ns_ > timeout_ns_;
  }
  NmtState state() const noexcept { return state_; }
  bool seen() const noexcept { return seen_; }
  std::int64_t last_ns() const noexcept { return last_ns_; }

 private:
  std::uint8_t node_ = 0;
  std::int64_t timeout_ns_ = 0;
  std::int64_t last_ns_ = 0;
  bool armed_ = false;
  bool seen_ = false;
  NmtState state_ = NmtState::kUnknown;
};

}  // namespace exo::hal::canopen
