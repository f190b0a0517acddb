// socketcand text from an untrusted peer: the Stream splitter fed in fuzzed chunk sizes, every
// message parsed. Invariants: messages are "<...>" within kMaxMessage; a parsed frame/send
// formats back to text that parses to the same frame; the buffer never overflows.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "exo/hal/socketcand_protocol.hpp"
#include "fuzz_hal_check.hpp"

namespace sc = exo::hal::socketcand;
using exo::hal::CanFrame;

namespace {
void same(const CanFrame& a, const CanFrame& b) {
  EXO_FUZZ_CHECK(a.id == b.id && a.len == b.len && a.eff() == b.eff() && a.rtr() == b.rtr());
  if (!a.rtr())
    for (std::size_t i = 0; i < a.len; ++i) EXO_FUZZ_CHECK(a.data[i] == b.data[i]);
}
void check(std::string_view msg) {
  sc::Message m;
  if (!sc::parse(msg, m)) return;
  char buf[96];
  sc::Message r;
  if (m.kind == sc::Kind::kFrame || m.kind == sc::Kind::kRtr) {
    EXO_FUZZ_CHECK(m.frame.len <= 8 && m.frame.id <= 0x1FFFFFFFu);
    const std::size_t k = sc::format_frame(buf, sizeof buf, m.frame);
    EXO_FUZZ_CHECK(k > 0 && k < sizeof buf);
    EXO_FUZZ_CHECK(sc::parse({buf, k}, r));
    same(m.frame, r.frame);
    EXO_FUZZ_CHECK(r.frame.t_ns == m.frame.t_ns / 1000 * 1000);
  } else if (m.kind == sc::Kind::kSend || m.kind == sc::Kind::kSendRtr) {
    const std::size_t k = sc::format_send(buf, sizeof buf, m.frame);
    EXO_FUZZ_CHECK(k > 0 && k < sizeof buf);
    EXO_FUZZ_CHECK(sc::parse({buf, k}, r));
    same(m.frame, r.frame);
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* d, std::size_t n) {
  if (n < 1) return 0;
  // Whole input as one message, then streamed in chunks of 1 + d[0] % 64 bytes.
  check({reinterpret_cast<const char*>(d + 1), n - 1});
  static sc::Stream s;
  s.clear();
  const std::size_t chunk = 1 + d[0] % 64;
  for (std::size_t p = 1; p < n; p += chunk) {
    const std::size_t k = std::min(chunk, n - p);
    const std::size_t took = s.push(reinterpret_cast<const char*>(d + p), k);
    EXO_FUZZ_CHECK(took <= k && s.buffered() <= sc::Stream::kCapacity);
    std::string_view msg;
    while (s.next(msg)) {
      EXO_FUZZ_CHECK(msg.size() >= 2 && msg.size() <= sc::kMaxMessage);
      EXO_FUZZ_CHECK(msg.front() == '<' && msg.back() == '>');
      check(msg);
    }
  }
  return 0;
}
