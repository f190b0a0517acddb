// Test-only allocation guard: counts every heap allocation and deallocation made on a thread
// while that thread is armed. Link the `exo_alloc_guard` library into a test executable to
// install the counting hooks (replacement operator new/delete and, outside sanitizer builds,
// the malloc family). This is how "no allocation in the RT loop" is proven, not asserted.
//
//   exo::alloc_guard::reset();
//   exo::alloc_guard::arm();      // on the RT thread, just before the loop
//   ... 100 000 ticks ...
//   exo::alloc_guard::disarm();
//   EXPECT_EQ(exo::alloc_guard::count(), 0u);
#pragma once

#include <cstddef>
#include <cstdint>

namespace exo::alloc_guard {

// Start/stop counting on the calling thread.
void arm() noexcept;
void disarm() noexcept;
// Allocations + deallocations seen on armed threads since the last reset().
std::uint64_t count() noexcept;
// Size of the first allocation counted since reset() (0 if none): helps find the culprit.
std::size_t first_size() noexcept;
void reset() noexcept;
// True when the counting hooks are linked in (exo_alloc_guard). Without them, count() stays 0,
// so tests must check installed() first or they could not fail.
bool installed() noexcept;
// True when malloc/calloc/realloc/free are hooked too (not in sanitizer builds, whose runtime
// owns those symbols); operator new/delete are always hooked.
bool malloc_hooked() noexcept;

// RAII arm/disarm for a scope.
class Scope {
 public:
  Scope() noexcept { arm(); }
  ~Scope() { disarm(); }
  Scope(const Scope&) = delete;
  Scope& operator=(const Scope&) = delete;
};

}  // namespace exo::alloc_guard
