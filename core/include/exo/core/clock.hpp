// Time source of the executive: integer monotonic nanoseconds and an absolute sleep.
//
// The executive and every tick only ever see time through this interface, so the same code runs
// on the wall clock (MonotonicClock) and in lock-step with the simulator (VirtualClock), where a
// run is deterministic and as fast as the CPU allows.
#pragma once

#include <cstdint>

namespace exo::core {

class Clock {
 public:
  virtual ~Clock() = default;
  // Monotonic time in ns. RT-safe (no allocation, no lock).
  virtual std::int64_t now_ns() const noexcept = 0;
  // Blocks until now_ns() >= deadline_ns (absolute). A deadline in the past returns at once.
  virtual void sleep_until(std::int64_t deadline_ns) noexcept = 0;
  // True when time only moves because someone moves it (sim lock-step).
  virtual bool is_virtual() const noexcept = 0;
};

}  // namespace exo::core
