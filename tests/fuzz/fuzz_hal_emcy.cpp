// decode_emcy on arbitrary frames: only 8-byte frames decode, and encode(decode(f)) == f.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "exo/hal/canopen/emcy.hpp"
#include "fuzz_hal_check.hpp"

using namespace exo::hal;
using namespace exo::hal::canopen;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* d, std::size_t n) {
  if (n < 2) return 0;
  const std::uint8_t node = static_cast<std::uint8_t>(1 + d[0] % 127);
  CanFrame f = make_frame(0x80u + node, static_cast<std::uint8_t>(d[1] % 9));
  for (std::size_t i = 0; i < 8 && i + 2 < n; ++i) f.data[i] = d[i + 2];
  Emcy e;
  const bool ok = decode_emcy(f, e);
  if (!ok) return 0;
  EXO_FUZZ_CHECK(f.len == 8);
  EXO_FUZZ_CHECK(emcy_code_name(e.code) != nullptr && std::strlen(emcy_code_name(e.code)) > 0);
  const CanFrame g = encode_emcy(node, e);
  EXO_FUZZ_CHECK(g.id == f.id && g.len == 8);
  for (std::size_t i = 0; i < 8; ++i) EXO_FUZZ_CHECK(g.data[i] == f.data[i]);
  return 0;
}
