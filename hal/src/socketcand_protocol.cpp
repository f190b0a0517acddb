#include "exo/hal/socketcand_protocol.hpp"

#include <cstring>

namespace exo::hal::socketcand {
namespace {
constexpr char kHex[] = "0123456789ABCDEF";

bool is_space(char c) noexcept { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

int hexval(char c) noexcept {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// Whitespace tokenizer over the inside of "< ... >".
struct Tokens {
  std::string_view s;
  std::size_t pos = 0;
  bool next(std::string_view& t) noexcept {
    while (pos < s.size() && is_space(s[pos])) ++pos;
    if (pos >= s.size()) return false;
    const std::size_t b = pos;
    while (pos < s.size() && !is_space(s[pos])) ++pos;
    t = s.substr(b, pos - b);
    return true;
  }
};

bool parse_hex(std::string_view t, std::uint32_t max_digits, std::uint64_t& v) noexcept {
  if (t.empty() || t.size() > max_digits) return false;
  v = 0;
  for (char c : t) {
    const int h = hexval(c);
    if (h < 0) return false;
    v = (v << 4) | static_cast<std::uint64_t>(h);
  }
  return true;
}

bool parse_dec(std::string_view t, std::uint32_t max_digits, std::uint64_t& v) noexcept {
  if (t.empty() || t.size() > max_digits) return false;
  v = 0;
  for (char c : t) {
    if (c < '0' || c > '9') return false;
    v = v * 10 + static_cast<std::uint64_t>(c - '0');
  }
  return true;
}

// socketcand: 8 id digits mean EFF; a value that does not fit 11 bits is EFF too.
bool parse_id(std::string_view t, CanFrame& f) noexcept {
  std::uint64_t v = 0;
  if (!parse_hex(t, 8, v) || v > 0x1FFFFFFFu) return false;
  f.id = static_cast<std::uint32_t>(v);
  if (t.size() == 8 || v > 0x7FFu) f.flags |= CanFrame::kEff;
  return true;
}

// "<sec>.<usec>" (usec exactly 6 digits as socketcand prints %06ld; 1..6 accepted).
bool parse_stamp(std::string_view t, std::int64_t& ns) noexcept {
  const auto dot = t.find('.');
  if (dot == std::string_view::npos) return false;
  std::uint64_t sec = 0, usec = 0;
  const std::string_view us = t.substr(dot + 1);
  if (!parse_dec(t.substr(0, dot), 12, sec) || !parse_dec(us, 6, usec)) return false;
  // int64 ns holds 9.2e9 s (year 2262); larger stamps are malformed (fuzz finding: 11765737600 s
  // overflowed the multiplication).
  if (sec > 9'000'000'000u) return false;
  for (std::size_t i = us.size(); i < 6; ++i) usec *= 10;
  ns = static_cast<std::int64_t>(sec) * 1'000'000'000 + static_cast<std::int64_t>(usec) * 1000;
  return true;
}

// Data of "< frame >": contiguous hex (socketcand) or one token per byte (protocol.md example).
// A token of 1-2 digits is one byte; a longer token must have an even digit count.
bool parse_frame_data(Tokens& tk, CanFrame& f) noexcept {
  std::string_view t;
  std::size_t n = 0;
  while (tk.next(t)) {
    if (t.size() <= 2) {
      std::uint64_t v = 0;
      if (n >= 8 || !parse_hex(t, 2, v)) return false;
      f.data[n++] = static_cast<std::uint8_t>(v);
      continue;
    }
    if (t.size() % 2 != 0 || n + t.size() / 2 > 8) return false;
    for (std::size_t i = 0; i < t.size(); i += 2) {
      const int hi = hexval(t[i]), lo = hexval(t[i + 1]);
      if (hi < 0 || lo < 0) return false;
      f.data[n++] = static_cast<std::uint8_t>(hi << 4 | lo);
    }
  }
  f.len = static_cast<std::uint8_t>(n);
  return true;
}

bool word_is(std::string_view w, const char* s) noexcept { return w == std::string_view(s); }

std::size_t put_hex(char* out, std::size_t pos, std::uint32_t v, int digits) noexcept {
  for (int d = digits - 1; d >= 0; --d) out[pos++] = kHex[(v >> (4 * d)) & 0xF];
  return pos;
}

std::size_t put_dec(char* out, std::size_t pos, std::uint64_t v) noexcept {
  char tmp[24];
  std::size_t n = 0;
  do {
    tmp[n++] = static_cast<char>('0' + v % 10);
    v /= 10;
  } while (v != 0 && n < sizeof tmp);
  while (n > 0) out[pos++] = tmp[--n];
  return pos;
}

std::size_t put_str(char* out, std::size_t pos, const char* s) noexcept {
  while (*s != '\0') out[pos++] = *s++;
  return pos;
}

std::size_t put_id(char* out, std::size_t pos, const CanFrame& f) noexcept {
  return f.eff() ? put_hex(out, pos, f.id & 0x1FFFFFFFu, 8) : put_hex(out, pos, f.id & 0x7FFu, 3);
}
}  // namespace

bool parse(std::string_view text, Message& m) noexcept {
  m = Message{};
  while (!text.empty() && is_space(text.front())) text.remove_prefix(1);
  while (!text.empty() && is_space(text.back())) text.remove_suffix(1);
  if (text.size() < 2 || text.front() != '<' || text.back() != '>') return false;
  Tokens tk{text.substr(1, text.size() - 2)};
  std::string_view w, t;
  if (!tk.next(w)) return false;
  CanFrame& f = m.frame;
  if (word_is(w, "hi") || word_is(w, "ok") || word_is(w, "echo") || word_is(w, "rawmode") ||
      word_is(w, "bcmmode")) {
    if (tk.next(t)) return false;
    m.kind = word_is(w, "hi")        ? Kind::kHi
             : word_is(w, "ok")      ? Kind::kOk
             : word_is(w, "echo")    ? Kind::kEcho
             : word_is(w, "rawmode") ? Kind::kRawMode
                                     : Kind::kBcmMode;
    return true;
  }
  if (word_is(w, "open")) {
    if (!tk.next(t) || t.size() > 16) return false;
    m.arg = t;
    m.kind = Kind::kOpen;
    return !tk.next(t);
  }
  if (word_is(w, "error")) {
    // "< error <class-hex> [<sec>.<usec>] >" (raw mode) or a textual error.
    m.kind = Kind::kError;
    std::uint64_t v = 0;
    std::int64_t ns = 0;
    if (tk.next(t) && parse_hex(t, 8, v) && v <= 0x1FFFFFFFu) {
      std::string_view s;
      const bool more = tk.next(s);
      if (!more || (parse_stamp(s, ns) && !tk.next(s))) {
        m.error_numeric = true;
        f.id = static_cast<std::uint32_t>(v);
        f.flags = CanFrame::kErr;
        f.t_ns = ns;
      }
    }
    return true;
  }
  if (word_is(w, "frame") || word_is(w, "rtr")) {
    if (!tk.next(t) || !parse_id(t, f)) return false;
    if (!tk.next(t) || !parse_stamp(t, f.t_ns)) return false;
    if (word_is(w, "rtr")) {
      std::uint64_t dlc = 0;
      if (!tk.next(t) || !parse_dec(t, 1, dlc) || dlc > 8 || tk.next(t)) return false;
      f.len = static_cast<std::uint8_t>(dlc);
      f.flags |= CanFrame::kRtr;
      m.kind = Kind::kRtr;
      return true;
    }
    if (!parse_frame_data(tk, f)) return false;
    m.kind = Kind::kFrame;
    return true;
  }
  if (word_is(w, "send") || word_is(w, "sendrtr")) {
    std::uint64_t dlc = 0;
    if (!tk.next(t) || !parse_id(t, f)) return false;
    if (!tk.next(t) || !parse_dec(t, 1, dlc) || dlc > 8) return false;
    f.len = static_cast<std::uint8_t>(dlc);
    if (word_is(w, "sendrtr")) {
      f.flags |= CanFrame::kRtr;
      m.kind = Kind::kSendRtr;
      return !tk.next(t);
    }
    for (std::size_t i = 0; i < f.len; ++i) {
      std::uint64_t v = 0;
      if (!tk.next(t) || !parse_hex(t, 2, v)) return false;
      f.data[i] = static_cast<std::uint8_t>(v);
    }
    m.kind = Kind::kSend;
    return !tk.next(t);
  }
  m.kind = Kind::kUnknown;
  return true;
}

std::size_t format_send(char* out, std::size_t cap, const CanFrame& f) noexcept {
  // Longest: "< sendrtr 12345678 8 >" / "< send 12345678 8 " + 8 * "XX " + ">" = 43.
  if (out == nullptr || cap < 48) return 0;
  const std::size_t len = f.len > 8 ? 8 : f.len;
  std::size_t p = put_str(out, 0, f.rtr() ? "< sendrtr " : "< send ");
  p = put_id(out, p, f);
  out[p++] = ' ';
  out[p++] = static_cast<char>('0' + len);
  out[p++] = ' ';
  if (!f.rtr()) {
    for (std::size_t i = 0; i < len; ++i) {
      p = put_hex(out, p, f.data[i], 2);
      out[p++] = ' ';
    }
  }
  out[p++] = '>';
  out[p] = '\0';
  return p;
}

std::size_t format_frame(char* out, std::size_t cap, const CanFrame& f) noexcept {
  // "< frame 12345678 " + up to 20 stamp digits + ".000000 " + 16 hex + " >" < 72.
  if (out == nullptr || cap < 72) return 0;
  const std::int64_t t = f.t_ns < 0 ? 0 : f.t_ns;
  const auto sec = static_cast<std::uint64_t>(t / 1'000'000'000);
  const auto usec = static_cast<std::uint32_t>((t % 1'000'000'000) / 1000);
  const std::size_t len = f.len > 8 ? 8 : f.len;
  std::size_t p = put_str(out, 0, f.rtr() ? "< rtr " : "< frame ");
  p = put_id(out, p, f);
  out[p++] = ' ';
  p = put_dec(out, p, sec);
  out[p++] = '.';
  for (std::uint32_t d = 100000; d > 0; d /= 10) out[p++] = static_cast<char>('0' + usec / d % 10);
  out[p++] = ' ';
  if (f.rtr()) {
    out[p++] = static_cast<char>('0' + len);
    out[p++] = ' ';
  } else {
    for (std::size_t i = 0; i < len; ++i) p = put_hex(out, p, f.data[i], 2);
    out[p++] = ' ';  // socketcand: "%02X..." then " >", so dlc 0 gives two spaces
  }
  out[p++] = '>';
  out[p] = '\0';
  return p;
}

Stream::Span Stream::writable() noexcept {
  if (begin_ > 0) {
    std::memmove(buf_.data(), buf_.data() + begin_, end_ - begin_);
    end_ -= begin_;
    begin_ = 0;
  }
  return {buf_.data() + end_, buf_.size() - end_};
}

std::size_t Stream::push(const char* data, std::size_t n) noexcept {
  const Span w = writable();
  const std::size_t k = n < w.size ? n : w.size;
  if (k > 0) std::memcpy(w.data, data, k);
  commit(k);
  return k;
}

bool Stream::next(std::string_view& msg) noexcept {
  for (;;) {
    // Skip to the next '<'; non-whitespace on the way is garbage.
    while (begin_ < end_ && buf_[begin_] != '<') {
      if (!is_space(buf_[begin_])) ++garbage_;
      ++begin_;
    }
    if (begin_ >= end_) {
      begin_ = end_ = 0;
      return false;
    }
    // Find the closing '>' within kMaxMessage; a second '<' restarts (resync after garbage).
    std::size_t i = begin_ + 1;
    const std::size_t lim = end_ < begin_ + kMaxMessage ? end_ : begin_ + kMaxMessage;
    bool restart = false;
    for (; i < lim; ++i) {
      if (buf_[i] == '>') {
        msg = std::string_view(buf_.data() + begin_, i + 1 - begin_);
        begin_ = i + 1;
        return true;
      }
      if (buf_[i] == '<') {
        garbage_ += i - begin_;
        begin_ = i;
        restart = true;
        break;
      }
    }
    if (restart) continue;
    if (end_ - begin_ >= kMaxMessage) {  // over-long: drop this '<' and resync
      ++garbage_;
      ++begin_;
      continue;
    }
    return false;  // incomplete, wait for more bytes
  }
}

}  // namespace exo::hal::socketcand
