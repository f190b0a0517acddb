#include "exo/core/telemetry.hpp"

#include <charconv>
#include <cstring>

namespace exo::core {
namespace {

template <class T>
T load(const unsigned char* p) noexcept {
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

template <class T>
void put(std::string& out, T v) {
  char buf[40];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, res.ptr);
}

void append_value(std::string& out, FieldKind k, const unsigned char* p) {
  switch (k) {
    case FieldKind::f64:
      put(out, load<double>(p));
      break;
    case FieldKind::f32:
      put(out, load<float>(p));
      break;
    case FieldKind::i64:
      put(out, load<std::int64_t>(p));
      break;
    case FieldKind::u64:
      put(out, load<std::uint64_t>(p));
      break;
    case FieldKind::i32:
      put(out, load<std::int32_t>(p));
      break;
    case FieldKind::u32:
      put(out, load<std::uint32_t>(p));
      break;
    case FieldKind::i16:
      put(out, load<std::int16_t>(p));
      break;
    case FieldKind::u16:
      put(out, load<std::uint16_t>(p));
      break;
    case FieldKind::i8:
      put(out, load<std::int8_t>(p));
      break;
    case FieldKind::u8:
      put(out, load<std::uint8_t>(p));
      break;
    case FieldKind::boolean:
      out += load<bool>(p) ? '1' : '0';
      break;
  }
}

}  // namespace

std::size_t field_size(FieldKind k) noexcept {
  switch (k) {
    case FieldKind::f64:
    case FieldKind::i64:
    case FieldKind::u64:
      return 8;
    case FieldKind::f32:
    case FieldKind::i32:
    case FieldKind::u32:
      return 4;
    case FieldKind::i16:
    case FieldKind::u16:
      return 2;
    case FieldKind::i8:
    case FieldKind::u8:
    case FieldKind::boolean:
      return 1;
  }
  return 0;
}

std::string csv_header(std::span<const FieldDesc> fields) {
  std::string h;
  for (const FieldDesc& f : fields) {
    for (std::size_t i = 0; i < f.count; ++i) {
      if (!h.empty()) h += ',';
      h += f.name;
      if (f.count > 1) h += '[' + std::to_string(i) + ']';
      h += " [";
      h += f.unit.empty() ? std::string_view("-") : f.unit;
      h += ']';
    }
  }
  return h;
}

void append_csv_row(std::string& out, std::span<const FieldDesc> fields, const void* rec) {
  const auto* base = static_cast<const unsigned char*>(rec);
  bool first = true;
  for (const FieldDesc& f : fields) {
    const std::size_t sz = field_size(f.kind);
    for (std::size_t i = 0; i < f.count; ++i) {
      if (!first) out += ',';
      first = false;
      append_value(out, f.kind, base + f.offset + i * sz);
    }
  }
}

bool fields_fit(std::span<const FieldDesc> fields, std::size_t record_size) noexcept {
  for (const FieldDesc& f : fields) {
    if (f.count == 0 || f.offset + f.count * field_size(f.kind) > record_size) return false;
  }
  return true;
}

}  // namespace exo::core
