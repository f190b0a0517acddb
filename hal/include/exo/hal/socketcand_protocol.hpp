// socketcand's ASCII protocol (linux-can/socketcand doc/protocol.md, src/state_raw.c), the subset
// a raw-mode peer needs: every message is "< word args... >", whitespace-separated tokens.
//
//   server -> client: < hi >  < ok >  < echo >  < error ... >
//                     < frame <id> <sec>.<usec> <data> >   data = contiguous hex ("1122"),
//                                                           empty for dlc 0 ("< frame 080 1.000000
//                                                           >")
//                     < rtr <id> <sec>.<usec> <dlc> >
//   client -> server: < open <bus> >  < rawmode >  < bcmmode >  < echo >
//                     < send <id> <dlc> <b0> <b1> ... >     dlc decimal (socketcand: %hhu),
//                                                           bytes hex, one token each
//                     < sendrtr <id> <dlc> >
// Identifiers are hex; 8 digits mean a 29-bit (EFF) identifier, as socketcand decides it.
//
// Everything here is RT-safe (no allocation, bounded loops): the client parses on the RT tick.
// The parsers accept what socketcand and python-can actually send, including the protocol
// document's space-separated data bytes in "< frame >", and reject everything else.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "exo/hal/can_frame.hpp"

namespace exo::hal::socketcand {

// Longest legal message is ~60 chars; anything longer without '>' is garbage.
inline constexpr std::size_t kMaxMessage = 128;

enum class Kind : std::uint8_t {
  kUnknown,  // well-formed "< word ... >" with an unrecognised word
  kHi,
  kOk,
  kEcho,
  kError,  // frame.id = error class bits if numeric (error_numeric), else a textual error
  kFrame,  // frame filled (data frame received in raw mode)
  kRtr,    // frame filled, kRtr flag
  kOpen,   // arg = bus name
  kRawMode,
  kBcmMode,
  kSend,  // frame filled (data frame to transmit)
  kSendRtr,
};

struct Message {
  Kind kind = Kind::kUnknown;
  CanFrame frame{};
  bool error_numeric = false;
  std::string_view arg;  // open: the bus name (points into the parsed text)
};

// Parse one complete message "< ... >" (leading/trailing whitespace allowed). Returns false for a
// malformed message (bad syntax, bad hex, dlc > 8, id out of range, wrong byte count).
bool parse(std::string_view text, Message& m) noexcept;

// "< send 123 2 11 22 >" / "< sendrtr 123 2 >". Returns the length (no NUL counted), 0 if it
// does not fit in cap (cap includes the NUL).
std::size_t format_send(char* out, std::size_t cap, const CanFrame& f) noexcept;
// "< frame 123 12.000345 1122 >" / "< rtr 123 12.000345 2 >" with the stamp f.t_ns.
std::size_t format_frame(char* out, std::size_t cap, const CanFrame& f) noexcept;

// Byte stream -> messages, in a fixed buffer (the TCP receive side of both ends). Write into
// writable(), commit(n), then next() until false. Bytes outside "< ... >" and over-long
// messages are skipped and counted (garbage()).
class Stream {
 public:
  static constexpr std::size_t kCapacity = 8192;

  // Where to write and how much, from one call: compaction moves the end, so a pointer taken
  // before it is stale. (An earlier write_ptr()/write_space() pair was called as two arguments
  // of recv(); their order of evaluation is unspecified, GCC evaluates them left to right on ARM
  // and recv() overran the buffer by the compacted bytes — found by the armhf/aarch64 tests.)
  struct Span {
    char* data;
    std::size_t size;
  };
  Span writable() noexcept;
  void commit(std::size_t n) noexcept { end_ += n; }
  // Copy in (tests, fuzzing); returns bytes accepted.
  std::size_t push(const char* data, std::size_t n) noexcept;
  // Next complete message; the view is valid until the next write/push.
  bool next(std::string_view& msg) noexcept;
  std::size_t buffered() const noexcept { return end_ - begin_; }
  std::uint64_t garbage() const noexcept { return garbage_; }
  void clear() noexcept { begin_ = end_ = 0; }

 private:
  std::array<char, kCapacity> buf_{};
  std::size_t begin_ = 0;
  std::size_t end_ = 0;
  std::uint64_t garbage_ = 0;
};

}  // namespace exo::hal::socketcand
