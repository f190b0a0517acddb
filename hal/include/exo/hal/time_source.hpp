// How a bus backend sees time. The RT path only calls now_ns(); start()/stop() (non-RT) also
// wait, and in a lock-step simulation waiting is what advances the virtual clock and steps the
// simulated drives (LockstepWorld in sim/, ArduPilot SITL's wait_clock pattern).
#pragma once

#include <cstdint>

namespace exo::hal {

class TimeSource {
 public:
  virtual ~TimeSource() = default;
  virtual std::int64_t now_ns() noexcept = 0;
  // Non-RT: return once now_ns() >= t_ns (real: clock_nanosleep; virtual: step the world).
  virtual void wait_until(std::int64_t t_ns) noexcept = 0;
};

// CLOCK_MONOTONIC with absolute sleeps.
class MonotonicTimeSource final : public TimeSource {
 public:
  std::int64_t now_ns() noexcept override;
  void wait_until(std::int64_t t_ns) noexcept override;
};

}  // namespace exo::hal
