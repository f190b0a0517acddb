// Wait-free triple buffer ("latest value" channel), e.g. the newest policy for the RT task.
//
// Three slots: the writer owns `back`, the reader owns `front`, and the third ("middle") is
// handed over through one atomic byte holding its index plus a "fresh" bit. publish() swaps back
// and middle and sets fresh; acquire() swaps front and middle only when fresh is set. Each call is
// one atomic exchange, so both sides are wait-free and neither ever sees a half-written value.
// Intermediate values the reader did not pick up are overwritten (that is the point: latest wins).
// Exactly one writer thread and one reader thread.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <type_traits>

#include "exo/core/spsc_ring.hpp"  // kCacheLine

namespace exo::core {

template <class T>
class TripleBuffer {
  static_assert(std::is_nothrow_copy_assignable_v<T>,
                "TripleBuffer values must copy without throwing");

 public:
  TripleBuffer() = default;
  explicit TripleBuffer(const T& initial) {
    for (auto& s : slots_) s.value = initial;
  }

  // ---- writer side ----
  // The slot to fill in place; call publish() when done.
  T& write_slot() noexcept { return slots_[back_].value; }
  void publish() noexcept {
    const std::uint8_t prev =
        middle_.exchange(static_cast<std::uint8_t>(back_ | kFresh), std::memory_order_acq_rel);
    back_ = static_cast<std::uint8_t>(prev & kIndex);
  }
  void publish(const T& v) noexcept {
    write_slot() = v;
    publish();
  }

  // ---- reader side ----
  // Takes the newest published value if there is one; returns true when it was new.
  bool update() noexcept {
    if ((middle_.load(std::memory_order_relaxed) & kFresh) == 0) return false;
    const std::uint8_t prev = middle_.exchange(front_, std::memory_order_acq_rel);
    front_ = static_cast<std::uint8_t>(prev & kIndex);
    return true;
  }
  // The latest value (after update()); the initial value until the first publish.
  const T& acquire() noexcept {
    update();
    return slots_[front_].value;
  }
  const T& read() const noexcept { return slots_[front_].value; }
  bool fresh() const noexcept { return (middle_.load(std::memory_order_acquire) & kFresh) != 0; }

 private:
  static constexpr std::uint8_t kIndex = 0x3;
  static constexpr std::uint8_t kFresh = 0x4;
  // One cache line (at least) per slot so writer and reader never share a line.
  struct alignas(kCacheLine) Slot {
    T value{};
  };
  std::array<Slot, 3> slots_{};
  alignas(kCacheLine) std::atomic<std::uint8_t> middle_{1};
  std::uint8_t back_ = 0;                       // writer-owned
  alignas(kCacheLine) std::uint8_t front_ = 2;  // reader-owned
};

}  // namespace exo::core
