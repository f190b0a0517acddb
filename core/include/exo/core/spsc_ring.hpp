// Wait-free single-producer / single-consumer ring ("every message" channel).
//
// Lamport's ring with free-running 64-bit indices: the producer owns head_, the consumer owns
// tail_; each reads the other's index with acquire and publishes its own with release, so a
// slot's contents are visible before the index that hands it over. Each side also caches the
// other's index to avoid touching the shared cache line on every call. Both try_push and try_pop
// are wait-free (a bounded number of steps, no locks, no allocation), so either side may be the
// RT thread. Exactly one thread may push and exactly one thread may pop.
//
// Capacity N must be a power of two; the storage is inline (allocate the ring itself at init,
// e.g. with std::make_unique, if N * sizeof(T) is large).
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace exo::core {

// 64 bytes on the x86-64 and ARM cores we run on; std::hardware_destructive_interference_size is
// avoided because GCC warns that its value may differ between compilations.
inline constexpr std::size_t kCacheLine = 64;

template <class T, std::size_t N>
class SpscRing {
  static_assert(N >= 2 && (N & (N - 1)) == 0, "SpscRing capacity must be a power of two");
  static_assert(std::is_nothrow_copy_assignable_v<T>,
                "SpscRing elements must copy without throwing");

 public:
  static constexpr std::size_t capacity() noexcept { return N; }

  // Producer side. Returns false (and leaves the ring unchanged) when full.
  bool try_push(const T& v) noexcept {
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_cache_ >= N) {
      tail_cache_ = tail_.load(std::memory_order_acquire);
      if (head - tail_cache_ >= N) return false;
    }
    slots_[head & kMask] = v;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  // Consumer side. Returns false (and leaves `out` unchanged) when empty.
  bool try_pop(T& out) noexcept {
    const std::uint64_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_cache_) {
      head_cache_ = head_.load(std::memory_order_acquire);
      if (tail == head_cache_) return false;
    }
    out = slots_[tail & kMask];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  // Approximate from any thread; exact when called by either side while the other is idle.
  std::size_t size() const noexcept {
    const std::uint64_t tail = tail_.load(std::memory_order_acquire);
    const std::uint64_t head = head_.load(std::memory_order_acquire);
    return static_cast<std::size_t>(head - tail);
  }
  bool empty() const noexcept { return size() == 0; }

 private:
  static constexpr std::uint64_t kMask = N - 1;

  alignas(kCacheLine) std::atomic<std::uint64_t> head_{0};  // written by the producer
  std::uint64_t tail_cache_ = 0;                            // producer's view of tail_
  alignas(kCacheLine) std::atomic<std::uint64_t> tail_{0};  // written by the consumer
  std::uint64_t head_cache_ = 0;                            // consumer's view of head_
  alignas(kCacheLine) std::array<T, N> slots_{};
};

}  // namespace exo::core
