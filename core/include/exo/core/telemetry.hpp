// Telemetry: fixed binary records pushed from the RT task into a wait-free ring.
//
// A record is any trivially copyable struct; its layout is described once by an array of
// FieldDesc (name, unit, type, offset, count), in the spirit of ArduPilot's LogStructure and PX4
// ULog formats. The descriptor is what makes the CSV self-describing (header "name [unit]") and
// lets each module (e.g. the strategy) define its own record without touching core/:
//
//   struct CtlRecord { double t_s; double theta_rad[2]; std::uint32_t status; };
//   inline constexpr std::array kCtlFields{EXO_TELEMETRY_FIELD(CtlRecord, t_s, "s"),
//                                          EXO_TELEMETRY_FIELD(CtlRecord, theta_rad, "rad"),
//                                          EXO_TELEMETRY_FIELD(CtlRecord, status, "-")};
//   TelemetryChannel<CtlRecord, 4096> ch;   // RT: ch.push(rec); logger thread: see csv_logger.hpp
//
// push() never blocks: when the logger falls behind the record is dropped and counted.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>

#include "exo/core/spsc_ring.hpp"

namespace exo::core {

enum class FieldKind : std::uint8_t { f64, f32, i64, u64, i32, u32, i16, u16, i8, u8, boolean };

struct FieldDesc {
  std::string_view name;
  std::string_view unit;  // "-" for dimensionless
  FieldKind kind;
  std::size_t offset;
  std::size_t count;  // > 1 for arrays: columns name[0], name[1], ...
};

namespace detail {
template <class T>
struct Elem {
  using type = T;
  static constexpr std::size_t count = 1;
};
template <class T, std::size_t N>
struct Elem<T[N]> {
  using type = T;
  static constexpr std::size_t count = N;
};
template <class T, std::size_t N>
struct Elem<std::array<T, N>> {
  using type = T;
  static constexpr std::size_t count = N;
};

template <class T>
constexpr FieldKind kind_of() {
  using U = std::remove_cv_t<T>;
  if constexpr (std::is_same_v<U, double>)
    return FieldKind::f64;
  else if constexpr (std::is_same_v<U, float>)
    return FieldKind::f32;
  else if constexpr (std::is_same_v<U, bool>)
    return FieldKind::boolean;
  else if constexpr (std::is_enum_v<U>)
    return kind_of<std::underlying_type_t<U>>();
  else if constexpr (std::is_integral_v<U> && std::is_signed_v<U> && sizeof(U) == 8)
    return FieldKind::i64;
  else if constexpr (std::is_integral_v<U> && std::is_signed_v<U> && sizeof(U) == 4)
    return FieldKind::i32;
  else if constexpr (std::is_integral_v<U> && std::is_signed_v<U> && sizeof(U) == 2)
    return FieldKind::i16;
  else if constexpr (std::is_integral_v<U> && std::is_signed_v<U> && sizeof(U) == 1)
    return FieldKind::i8;
  else if constexpr (std::is_integral_v<U> && sizeof(U) == 8)
    return FieldKind::u64;
  else if constexpr (std::is_integral_v<U> && sizeof(U) == 4)
    return FieldKind::u32;
  else if constexpr (std::is_integral_v<U> && sizeof(U) == 2)
    return FieldKind::u16;
  else {
    static_assert(std::is_integral_v<U> && sizeof(U) == 1, "unsupported telemetry field type");
    return FieldKind::u8;
  }
}

template <class M>
constexpr FieldDesc field(std::string_view name, std::string_view unit, std::size_t offset) {
  using E = Elem<std::remove_cv_t<M>>;
  return FieldDesc{name, unit, kind_of<typename E::type>(), offset, E::count};
}
}  // namespace detail

// One FieldDesc for a member (scalar, C array or std::array of arithmetic type).
#define EXO_TELEMETRY_FIELD(Record, member, unit) \
  ::exo::core::detail::field<decltype(Record::member)>(#member, unit, offsetof(Record, member))

std::size_t field_size(FieldKind k) noexcept;
// "t [s],theta_rad[0] [rad],theta_rad[1] [rad],status [-]"
std::string csv_header(std::span<const FieldDesc> fields);
// Appends one CSV row (no newline) of the record at `rec`. Floating point is written in the
// shortest form that reads back to the same bits, so CSV logs of two runs compare exactly.
void append_csv_row(std::string& out, std::span<const FieldDesc> fields, const void* rec);
// Checks that every field lies inside a record of `record_size` bytes (call at init).
bool fields_fit(std::span<const FieldDesc> fields, std::size_t record_size) noexcept;

template <class Record, std::size_t N>
class TelemetryChannel {
  static_assert(std::is_trivially_copyable_v<Record>,
                "telemetry records must be trivially copyable");

 public:
  // RT side: wait-free, drops (and counts) when the logger is behind.
  bool push(const Record& r) noexcept {
    if (ring_.try_push(r)) return true;
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  // Logger side.
  bool pop(Record& r) noexcept { return ring_.try_pop(r); }
  std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }
  std::size_t size() const noexcept { return ring_.size(); }
  static constexpr std::size_t capacity() noexcept { return N; }

 private:
  SpscRing<Record, N> ring_;
  std::atomic<std::uint64_t> dropped_{0};
};

}  // namespace exo::core
