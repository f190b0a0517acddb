// PDO mapping and encode/decode (CiA 301 §7.2.2). A mapping is the list of (index, sub, bits)
// objects packed little-endian into one frame, exactly what the 0x16xx/0x1Axx mapping records
// hold; the master writes the same mapping to the drive over SDO at start-up, so both ends
// agree by construction.
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "exo/hal/can_frame.hpp"

namespace exo::hal::canopen {

struct PdoEntry {
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
  std::uint8_t bits = 0;  // 8, 16 or 32
  bool is_signed = false;
  // The 32-bit mapping record value written to 0x16xx/0x1Axx sub n.
  constexpr std::uint32_t record() const noexcept {
    return (std::uint32_t{index} << 16) | (std::uint32_t{sub} << 8) | bits;
  }
};

struct PdoMapping {
  static constexpr std::size_t kMaxEntries = 8;
  std::uint32_t cob_id = 0;
  std::uint8_t n = 0;
  std::array<PdoEntry, kMaxEntries> entries{};

  // Appends an entry; false if the mapping would exceed 8 entries or 64 bits.
  bool add(PdoEntry e) noexcept;
  std::size_t bytes() const noexcept;
  // Position of index:sub in the mapping, or -1.
  int find(std::uint16_t index, std::uint8_t sub) const noexcept;
};

// values.size() >= n. Values are truncated to the entry width. Returns the frame.
CanFrame pdo_encode(const PdoMapping& m, std::span<const std::int64_t> values) noexcept;
// Decodes into values (sign-extended where is_signed). False if the frame length does not match
// the mapping (a mapping mismatch must not be read as data).
bool pdo_decode(const PdoMapping& m, const CanFrame& f, std::span<std::int64_t> values) noexcept;

}  // namespace exo::hal::canopen
