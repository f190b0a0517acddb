#include "exo/core/virtual_clock.hpp"

namespace exo::core {

void VirtualClock::sleep_until(std::int64_t deadline_ns) noexcept {
  std::int64_t cur = now_.load(std::memory_order_acquire);
  while (cur < deadline_ns &&
         !now_.compare_exchange_weak(cur, deadline_ns, std::memory_order_acq_rel)) {
  }
}

}  // namespace exo::core
