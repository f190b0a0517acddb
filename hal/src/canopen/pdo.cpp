#include "exo/hal/canopen/pdo.hpp"

#include "exo/hal/canopen/cob.hpp"

namespace exo::hal::canopen {

bool PdoMapping::add(PdoEntry e) noexcept {
  if (n >= kMaxEntries) return false;
  if (e.bits != 8 && e.bits != 16 && e.bits != 32) return false;
  if (bytes() + e.bits / 8u > 8) return false;
  entries[n++] = e;
  return true;
}

std::size_t PdoMapping::bytes() const noexcept {
  std::size_t b = 0;
  for (std::size_t i = 0; i < n; ++i) b += entries[i].bits / 8u;
  return b;
}

int PdoMapping::find(std::uint16_t index, std::uint8_t sub) const noexcept {
  for (std::size_t i = 0; i < n; ++i) {
    if (entries[i].index == index && entries[i].sub == sub) return static_cast<int>(i);
  }
  return -1;
}

CanFrame pdo_encode(const PdoMapping& m, std::span<const std::int64_t> values) noexcept {
  CanFrame f;
  f.id = m.cob_id;
  std::size_t pos = 0;
  for (std::size_t i = 0; i < m.n && i < values.size(); ++i) {
    const std::size_t w = m.entries[i].bits / 8u;
    put_le(f.data.data() + pos, static_cast<std::uint64_t>(values[i]), w);
    pos += w;
  }
  f.len = static_cast<std::uint8_t>(pos);
  return f;
}

bool pdo_decode(const PdoMapping& m, const CanFrame& f, std::span<std::int64_t> values) noexcept {
  if (f.rtr() || f.len != m.bytes() || values.size() < m.n) return false;
  std::size_t pos = 0;
  for (std::size_t i = 0; i < m.n; ++i) {
    const PdoEntry& e = m.entries[i];
    const std::size_t w = e.bits / 8u;
    std::uint64_t raw = get_le(f.data.data() + pos, w);
    pos += w;
    if (e.is_signed && w < 8) {
      const std::uint64_t sign = std::uint64_t{1} << (8 * w - 1);
      raw = (raw ^ sign) - sign;  // sign-extend
    }
    values[i] = static_cast<std::int64_t>(raw);
  }
  return true;
}

}  // namespace exo::hal::canopen
