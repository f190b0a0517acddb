// pdo_decode with a mapping taken from the input: bytes [0] = entry count, then one byte per
// entry (bits 0-1: width 8/16/32, bit 2: signed), then len + 8 data bytes of the frame.
#include <cstddef>
#include <cstdint>

#include "exo/hal/canopen/pdo.hpp"
#include "fuzz_hal_check.hpp"

using namespace exo::hal;
using namespace exo::hal::canopen;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* d, std::size_t n) {
  if (n < 1) return 0;
  std::size_t p = 0;
  PdoMapping m;
  m.cob_id = 0x181;
  const std::size_t want = d[p++] % 10;
  for (std::size_t i = 0; i < want && p < n; ++i, ++p) {
    static constexpr std::uint8_t kBits[4] = {8, 16, 32, 24};  // 24: must be rejected
    PdoEntry e{static_cast<std::uint16_t>(0x6000 + i), 0, kBits[d[p] & 3], (d[p] & 4) != 0};
    const bool ok = m.add(e);
    if (e.bits == 24) EXO_FUZZ_CHECK(!ok);
  }
  EXO_FUZZ_CHECK(m.bytes() <= 8 && m.n <= PdoMapping::kMaxEntries);
  CanFrame f = make_frame(m.cob_id, 0);
  if (p < n) f.len = d[p++] % 10;  // 9 is an illegal dlc: must not decode
  for (std::size_t i = 0; i < 8 && p < n; ++i) f.data[i] = d[p++];
  std::int64_t v[PdoMapping::kMaxEntries] = {};
  const bool ok = pdo_decode(m, f, v);
  EXO_FUZZ_CHECK(ok == (f.len == m.bytes()));
  if (!ok) return 0;
  for (std::size_t i = 0; i < m.n; ++i) {
    const auto& e = m.entries[i];
    const std::int64_t lim = std::int64_t{1} << e.bits;
    if (e.is_signed)
      EXO_FUZZ_CHECK(v[i] >= -lim / 2 && v[i] < lim / 2);
    else
      EXO_FUZZ_CHECK(v[i] >= 0 && v[i] < lim);
  }
  const CanFrame g = pdo_encode(m, {v, m.n});
  EXO_FUZZ_CHECK(g.len == f.len);
  for (std::size_t i = 0; i < f.len; ++i) EXO_FUZZ_CHECK(g.data[i] == f.data[i]);
  return 0;
}
