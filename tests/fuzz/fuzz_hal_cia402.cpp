// CiA 402 statusword decode and the master walker on fuzzed statusword sequences.
// Input: [0] flags (bit 0: target enabled, bit 1: fault reset requested), then records of 3
// bytes: statusword (LE) and ms to advance. Safety invariants:
//  * "operation enabled" is decoded only from the pattern xxxx xxxx x01x 0111 (CiA 402 Table 30);
//  * the walker never sends "enable operation" when the target is disabled, nor unless the
//    drive reports switched on / operation enabled;
//  * with the target disabled it always sends disable voltage (the defined safe state);
//  * the fault reset bit (7) is only sent while the drive reports Fault.
#include <cstddef>
#include <cstdint>

#include "exo/hal/cia402.hpp"
#include "fuzz_hal_check.hpp"

using namespace exo::hal::cia402;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* d, std::size_t n) {
  if (n < 1) return 0;
  Master m;
  m.configure(200'000'000);
  const bool enable = (d[0] & 1) != 0;
  m.set_target(enable ? Master::Target::kEnabled : Master::Target::kDisabled, 0);
  if (d[0] & 2) m.request_fault_reset();
  std::int64_t now = 0;
  for (std::size_t p = 1; p + 3 <= n; p += 3) {
    const auto swd = static_cast<std::uint16_t>(d[p] | d[p + 1] << 8);
    now += std::int64_t{d[p + 2]} * 1'000'000;
    const State s = decode(swd);
    if (s == State::kOperationEnabled) EXO_FUZZ_CHECK((swd & 0x6F) == 0x27);
    EXO_FUZZ_CHECK(decode(sw::encode(s)) == s);
    EXO_FUZZ_CHECK(state_name(s) != nullptr);
    const std::uint16_t cwd = m.step(swd, now);
    if ((cwd & 0x0F) == 0x0F)
      EXO_FUZZ_CHECK(enable && (s == State::kSwitchedOn || s == State::kOperationEnabled));
    if (!enable) EXO_FUZZ_CHECK(cwd == cw::kDisableVoltage);
    if (cwd & cw::kFaultReset) EXO_FUZZ_CHECK(s == State::kFault);
  }
  return 0;
}
