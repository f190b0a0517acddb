// Lock-step clock: time moves only when someone moves it.
//
// sleep_until(deadline) jumps time to the deadline at once, so the executive runs its ticks
// back-to-back and a run is a pure function of its inputs (PX4 lockstep, ArduPilot SITL). A tick
// that "takes" time (e.g. an injected 1.5 ms overrun in a test, or a simulator charging compute
// time) calls advance_ns(). The value is atomic so non-RT threads (logger, watchdog, tests) may
// read it; only the executive's thread and the tick are expected to move it.
#pragma once

#include <atomic>
#include <cstdint>

#include "exo/core/clock.hpp"

namespace exo::core {

class VirtualClock final : public Clock {
 public:
  explicit VirtualClock(std::int64_t start_ns = 0) noexcept : now_(start_ns) {}

  std::int64_t now_ns() const noexcept override { return now_.load(std::memory_order_acquire); }
  // Never moves time backwards: a deadline in the past leaves the time unchanged.
  void sleep_until(std::int64_t deadline_ns) noexcept override;
  bool is_virtual() const noexcept override { return true; }

  void set_ns(std::int64_t t_ns) noexcept { now_.store(t_ns, std::memory_order_release); }
  void advance_ns(std::int64_t dt_ns) noexcept { now_.fetch_add(dt_ns, std::memory_order_acq_rel); }

 private:
  std::atomic<std::int64_t> now_;
};

}  // namespace exo::core
