// Wall-clock implementation of Clock on CLOCK_MONOTONIC.
//
// sleep_until uses clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME): sleeping to an absolute
// deadline cannot accumulate drift (a relative sleep would add every wake-up latency to the
// schedule). EINTR is retried with the same absolute deadline, so a signal cannot shorten a period.
#pragma once

#include "exo/core/clock.hpp"

namespace exo::core {

class MonotonicClock final : public Clock {
 public:
  std::int64_t now_ns() const noexcept override;
  void sleep_until(std::int64_t deadline_ns) noexcept override;
  bool is_virtual() const noexcept override { return false; }
};

}  // namespace exo::core
