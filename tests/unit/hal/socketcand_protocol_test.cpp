// socketcand protocol text: checked against socketcand's own printf formats (src/state_raw.c)
// and against python-can's socketcand interface functions, as independent references.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>

#include "exo/hal/socketcand_protocol.hpp"

namespace sc = exo::hal::socketcand;
using exo::hal::CanFrame;

namespace {
CanFrame frame(std::uint32_t id, std::initializer_list<std::uint8_t> d, bool eff = false) {
  CanFrame f;
  f.id = id;
  f.flags = eff ? CanFrame::kEff : 0;
  for (auto b : d) f.data[f.len++] = b;
  return f;
}
std::string fmt_frame(const CanFrame& f) {
  char b[96];
  const auto n = sc::format_frame(b, sizeof b, f);
  return std::string(b, n);
}
std::string fmt_send(const CanFrame& f) {
  char b[96];
  const auto n = sc::format_send(b, sizeof b, f);
  return std::string(b, n);
}
// socketcand state_raw.c: sprintf("< frame %03X %ld.%06ld ") + "%02X" per byte + " >".
std::string socketcand_reference(const CanFrame& f, long sec, long usec) {
  char b[128];
  int r = f.eff() ? std::snprintf(b, sizeof b, "< frame %08X %ld.%06ld ", f.id, sec, usec)
                  : std::snprintf(b, sizeof b, "< frame %03X %ld.%06ld ", f.id, sec, usec);
  auto n = static_cast<std::size_t>(r);
  for (std::size_t i = 0; i < f.len; ++i)
    n += static_cast<std::size_t>(std::snprintf(b + n, sizeof b - n, "%02X", f.data[i]));
  std::snprintf(b + n, sizeof b - n, " >");
  return b;
}
bool have_python_can() {
  return std::system(
             "/usr/bin/python3 -c 'import can.interfaces.socketcand.socketcand' "
             "2>/dev/null") == 0;
}
std::string sh(const std::string& cmd) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return out;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  pclose(p);
  return out;
}
}  // namespace

TEST(SocketcandProtocol, FrameTextMatchesSocketcandPrintfFormats) {
  std::mt19937 rng(7);
  for (int k = 0; k < 500; ++k) {
    CanFrame f;
    const bool eff = k % 3 == 0;
    f.flags = eff ? CanFrame::kEff : 0;
    f.id = static_cast<std::uint32_t>(rng()) & (eff ? 0x1FFFFFFFu : 0x7FFu);
    f.len = static_cast<std::uint8_t>(rng() % 9);
    for (auto& b : f.data) b = static_cast<std::uint8_t>(rng());
    const long sec = static_cast<long>(rng() % 2'000'000'000u),
               usec = static_cast<long>(rng() % 1000000);
    f.t_ns = static_cast<std::int64_t>(sec) * 1'000'000'000 + usec * 1000 + 999;  // sub-us dropped
    EXPECT_EQ(fmt_frame(f), socketcand_reference(f, sec, usec));
  }
  // dlc 0 has two spaces before '>' (python-can's parser relies on the empty third field)
  EXPECT_EQ(fmt_frame(frame(0x80, {})), "< frame 080 0.000000  >");
}

TEST(SocketcandProtocol, SendTextIsWhatSocketcandsScanfAccepts) {
  EXPECT_EQ(fmt_send(frame(0x123, {})), "< send 123 0 >");
  EXPECT_EQ(fmt_send(frame(0x201, {0x0F, 0x00, 0xE8, 0x03})), "< send 201 4 0F 00 E8 03 >");
  // socketcand: 8 id digits mean EFF (element_length(buf, 2) == 8)
  EXPECT_EQ(fmt_send(frame(0x1AAAAAAA, {0x01, 0xF1}, true)), "< send 1AAAAAAA 2 01 F1 >");
  EXPECT_EQ(fmt_send(frame(0x5, {}, true)), "< send 00000005 0 >");
  CanFrame r = frame(0x601, {});
  r.flags |= CanFrame::kRtr;
  r.len = 2;
  EXPECT_EQ(fmt_send(r), "< sendrtr 601 2 >");
  // socketcand scans this with "< %*s %x %hhu %hhx ... >": replicate that scan.
  unsigned id = 0, b[8] = {};
  unsigned short dlc = 0;
  const std::string s = fmt_send(frame(0x7FF, {1, 2, 3, 4, 5, 6, 7, 8}));
  const int items = std::sscanf(s.c_str(), "< %*s %x %hu %x %x %x %x %x %x %x %x >", &id, &dlc,
                                &b[0], &b[1], &b[2], &b[3], &b[4], &b[5], &b[6], &b[7]);
  EXPECT_EQ(items, 10);
  EXPECT_EQ(id, 0x7FFu);
  EXPECT_EQ(dlc, 8);
  EXPECT_EQ(b[7], 8u);
}

TEST(SocketcandProtocol, ParsesEveryMessageAPeerSends) {
  sc::Message m;
  ASSERT_TRUE(sc::parse("< hi >", m));
  EXPECT_EQ(m.kind, sc::Kind::kHi);
  ASSERT_TRUE(sc::parse("  < ok >\n", m));
  EXPECT_EQ(m.kind, sc::Kind::kOk);
  ASSERT_TRUE(sc::parse("< open can0 >", m));
  EXPECT_EQ(m.kind, sc::Kind::kOpen);
  EXPECT_EQ(m.arg, "can0");
  ASSERT_TRUE(sc::parse("< rawmode >", m));
  EXPECT_EQ(m.kind, sc::Kind::kRawMode);
  // socketcand's contiguous data and the protocol document's spaced bytes
  ASSERT_TRUE(sc::parse("< frame 123 23.424242 11223344 >", m));
  EXPECT_EQ(m.kind, sc::Kind::kFrame);
  EXPECT_EQ(m.frame.id, 0x123u);
  EXPECT_EQ(m.frame.len, 4);
  EXPECT_EQ(m.frame.data[3], 0x44);
  EXPECT_EQ(m.frame.t_ns, 23'424'242'000);
  ASSERT_TRUE(sc::parse("< frame 123 23.424242 11 22 33 44 >", m));
  EXPECT_EQ(m.frame.len, 4);
  EXPECT_EQ(m.frame.data[1], 0x22);
  ASSERT_TRUE(sc::parse("< frame 080 5.000001  >", m));
  EXPECT_EQ(m.frame.len, 0);
  ASSERT_TRUE(sc::parse("< frame 1AAAAAAA 1.000000 01F1 >", m));
  EXPECT_TRUE(m.frame.eff());
  ASSERT_TRUE(sc::parse("< rtr 123 23.424242 4 >", m));
  EXPECT_TRUE(m.frame.rtr());
  EXPECT_EQ(m.frame.len, 4);
  ASSERT_TRUE(sc::parse("< error 040 1.000000 >", m));  // CAN_ERR_BUSOFF class
  EXPECT_EQ(m.kind, sc::Kind::kError);
  EXPECT_TRUE(m.error_numeric);
  EXPECT_EQ(m.frame.id, 0x40u);
  ASSERT_TRUE(sc::parse("< error unknown command >", m));
  EXPECT_FALSE(m.error_numeric);
  // python-can 4.1: f"< send {id:X} {dlc:X} " + " ".join("{:x}") + " >"
  ASSERT_TRUE(sc::parse("< send 0 2 2 1 >", m));
  EXPECT_EQ(m.kind, sc::Kind::kSend);
  EXPECT_EQ(m.frame.id, 0u);
  EXPECT_EQ(m.frame.data[0], 2);
  EXPECT_EQ(m.frame.data[1], 1);
  ASSERT_TRUE(sc::parse("< send 81 8 10 23 1 0 0 0 0 0 >", m));
  EXPECT_EQ(m.frame.len, 8);
  EXPECT_EQ(m.frame.data[1], 0x23);
}

TEST(SocketcandProtocol, RejectsMalformedMessages) {
  sc::Message m;
  for (const char* bad :
       {"", "<", ">", "< >", "hi", "< hi", "< hi extra >", "< send 123 9 1 2 3 4 5 6 7 8 9 >",
        "< send 123 2 11 >", "< send 123 1 11 22 >", "< send 123 1 111 >", "< send 2FFFFFFF 0 >",
        "< send 123456789 0 >", "< send xyz 0 >", "< send 123 -1 >", "< frame 123 >",
        "< frame 123 1.0000000 11 >", "< frame 123 1 11 >", "< frame 123 1.000000 112 >",
        "< frame 123 1.000000 112233445566778899 >", "< frame 123 1.000000 GG >",
        "< rtr 123 1.000000 9 >", "< open >", "< open averyveryverylongname17 >",
        // fuzz_hal_socketcand: seconds beyond int64 nanoseconds overflowed
        "< frame 080 11765737600.000456 370610270000F401 >", "< frame 080 999999999999.0 >"}) {
    EXPECT_FALSE(sc::parse(bad, m)) << "'" << bad << "'";
  }
  ASSERT_TRUE(sc::parse("< subscribe 0 0 123 >", m));  // well-formed, not ours
  EXPECT_EQ(m.kind, sc::Kind::kUnknown);
}

TEST(SocketcandProtocol, RoundTripsRandomFrames) {
  std::mt19937 rng(11);
  for (int k = 0; k < 2000; ++k) {
    CanFrame f;
    const bool eff = rng() % 2 == 0;
    f.flags = eff ? CanFrame::kEff : 0;
    f.id = static_cast<std::uint32_t>(rng()) & (eff ? 0x1FFFFFFFu : 0x7FFu);
    f.len = static_cast<std::uint8_t>(rng() % 9);
    for (std::size_t i = 0; i < f.len; ++i) f.data[i] = static_cast<std::uint8_t>(rng());
    f.t_ns = static_cast<std::int64_t>(rng() % 1'000'000'000u) * 1000;
    sc::Message a, b;
    ASSERT_TRUE(sc::parse(fmt_send(f), a)) << fmt_send(f);
    ASSERT_TRUE(sc::parse(fmt_frame(f), b)) << fmt_frame(f);
    for (const auto* m : {&a, &b}) {
      EXPECT_EQ(m->frame.id, f.id);
      EXPECT_EQ(m->frame.len, f.len);
      EXPECT_EQ(m->frame.eff(), eff);
      EXPECT_EQ(m->frame.data, f.data);
    }
    EXPECT_EQ(b.frame.t_ns, f.t_ns);
  }
}

TEST(SocketcandProtocol, StreamSplitsAtAnyByteBoundaryAndResyncsAfterGarbage) {
  const std::string text =
      "< hi >< ok >junk< frame 123 1.000000 11 > < frame 080 2.000000  >"
      "<< echo >" +
      std::string(300, 'x') + "<" + std::string(200, 'y') + "< ok >";
  for (std::size_t chunk : {1u, 2u, 3u, 7u, 64u, 4096u}) {
    sc::Stream s;
    std::vector<std::string> got;
    for (std::size_t i = 0; i < text.size(); i += chunk) {
      ASSERT_EQ(s.push(text.data() + i, std::min(chunk, text.size() - i)),
                std::min(chunk, text.size() - i));
      std::string_view m;
      while (s.next(m)) got.emplace_back(m);
    }
    ASSERT_EQ(got.size(), 6u) << "chunk " << chunk;
    EXPECT_EQ(got[0], "< hi >");
    EXPECT_EQ(got[2], "< frame 123 1.000000 11 >");
    EXPECT_EQ(got[4], "< echo >");
    EXPECT_EQ(got[5], "< ok >");
    EXPECT_GT(s.garbage(), 500u);
  }
}

TEST(SocketcandProtocol, PythonCanParsesOurFramesAndWeParseItsSends) {
  if (!have_python_can())
    GTEST_SKIP() << "/usr/bin/python3 has no python-can (Debian python3-can): no independent "
                    "reference for the socketcand text";
  const CanFrame f1 = frame(0x181, {0x37, 0x06, 0x10, 0x27, 0x00, 0x00, 0xF4, 0x01});
  const CanFrame f0 = frame(0x080, {});
  CanFrame fe = frame(0x1ABCDEF0, {0xAA}, true);
  fe.t_ns = 12'000'345'000;
  std::string py =
      "/usr/bin/python3 -c \"import can; from can.interfaces.socketcand.socketcand import *\n"
      "for s in ['" +
      fmt_frame(f1) + "', '" + fmt_frame(f0) + "', '" + fmt_frame(fe) +
      "']:\n"
      "  m = convert_ascii_message_to_can_message(s)\n"
      "  print(hex(m.arbitration_id), m.dlc, m.data.hex(), '%.6f' % m.timestamp)\n"
      "m = can.Message(arbitration_id=0x601, data=[0x40, 0x00, 0x10, 0x00], is_extended_id=False)\n"
      "print(convert_can_message_to_ascii_message(m))\"";
  const std::string out = sh(py);
  EXPECT_NE(out.find("0x181 8 370610270000f401 0.000000"), std::string::npos) << out;
  EXPECT_NE(out.find("0x80 0  0.000000"), std::string::npos) << out;
  EXPECT_NE(out.find("0x1abcdef0 1 aa 12.000345"), std::string::npos) << out;
  const auto lt = out.find("< send");
  ASSERT_NE(lt, std::string::npos) << out;
  sc::Message m;
  ASSERT_TRUE(sc::parse(out.substr(lt, out.find('>', lt) - lt + 1), m)) << out;
  EXPECT_EQ(m.kind, sc::Kind::kSend);
  EXPECT_EQ(m.frame.id, 0x601u);
  EXPECT_EQ(m.frame.len, 4);
  EXPECT_EQ(m.frame.data[0], 0x40);
  EXPECT_EQ(m.frame.data[2], 0x10);
}
