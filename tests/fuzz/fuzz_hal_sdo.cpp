// SdoClient (node 5) receiving fuzzed server responses. Input: [0] op (upload, expedited or
// segmented download), [1] download length, then records of 10 bytes: [0] bit 0 = frame from
// another COB-ID, bits 1-7 = ms to advance, [1] dlc, [2..9] data. Checks: the state machine
// only leaves kBusy through kDone/kAborted/kTimeout, data() stays within kMaxData, every
// request the client puts on the bus is an 8-byte frame to 0x600 + node, and a transfer always
// ends (timeout) once responses stop.
#include <array>
#include <cstddef>
#include <cstdint>

#include "exo/hal/canopen/sdo_client.hpp"
#include "exo/hal/virtual_can_bus.hpp"
#include "fuzz_hal_check.hpp"

using namespace exo::hal;
using namespace exo::hal::canopen;

namespace {
void check_requests(VirtualCanPort& server) {
  std::array<CanFrame, 16> out;
  std::size_t k;
  while ((k = server.receive(out)) > 0)
    for (std::size_t i = 0; i < k; ++i) EXO_FUZZ_CHECK(out[i].id == 0x605 && out[i].len == 8);
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* d, std::size_t n) {
  if (n < 2) return 0;
  static VirtualCanNetwork net(256);
  static VirtualCanPort& client_port = net.attach("client");
  static VirtualCanPort& server = net.attach("server");
  check_requests(server);  // drain the previous input's leftovers
  constexpr std::int64_t kTimeout = 50'000'000;
  SdoClient c(&client_port, 5, kTimeout);
  std::int64_t now = 0;
  std::array<std::uint8_t, sdo::kMaxData> payload{};
  for (std::size_t i = 0; i < payload.size(); ++i) payload[i] = static_cast<std::uint8_t>(i * 31);
  bool started = false;
  switch (d[0] % 3) {
    case 0:
      started = c.upload(0x1008, 0, now);
      break;
    case 1:
      started = c.download_u32(0x6060, 0, d[1], 1 + d[1] % 4, now);
      break;
    default:
      started = c.download(0x2000, 1, {payload.data(), 5u + d[1] % (sdo::kMaxData - 4)}, now);
      break;
  }
  EXO_FUZZ_CHECK(started && c.state() == SdoState::kBusy);
  for (std::size_t p = 2; p + 10 <= n; p += 10) {
    now += std::int64_t{d[p] >> 1} * 1'000'000;
    CanFrame f = make_frame((d[p] & 1) ? 0x585u + (d[p] >> 1) % 4 : 0x585u, d[p + 1] % 9);
    for (std::size_t i = 0; i < 8; ++i) f.data[i] = d[p + 2 + i];
    const SdoState before = c.state();
    (void)c.on_frame(f, now);
    c.poll(now);
    const SdoState after = c.state();
    if (before != SdoState::kBusy) EXO_FUZZ_CHECK(after == before);  // terminal states stay
    EXO_FUZZ_CHECK(c.data().size() <= sdo::kMaxData);
    check_requests(server);
  }
  // With the server silent, any transfer still busy must time out.
  c.poll(now + kTimeout + 1);
  EXO_FUZZ_CHECK(c.state() != SdoState::kBusy);
  if (c.state() == SdoState::kTimeout) EXO_FUZZ_CHECK(c.abort_code() == 0x05040000u);
  check_requests(server);
  return 0;
}
