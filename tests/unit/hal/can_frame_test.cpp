#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "exo/hal/can_frame.hpp"
#include "exo/hal/recording_bus.hpp"
#include "exo/hal/virtual_can_bus.hpp"

using namespace exo::hal;

// Reference lines: the log2long-verified examples in docs/platform.md §4.
TEST(CanFrame, FormatsCandumpLinesLikeCanUtils) {
  char buf[128];
  CanFrame a = make_frame(0x123, 4, std::array<std::uint8_t, 4>{0xDE, 0xAD, 0xBE, 0xEF}.data());
  a.t_ns = 1700000000'000100'000LL;
  ASSERT_GT(format_candump(buf, sizeof buf, a, "vcan0"), 0u);
  EXPECT_STREQ(buf, "(1700000000.000100) vcan0 123#DEADBEEF");
  CanFrame b =
      make_frame(0x12345678, 8,
                 std::array<std::uint8_t, 8>{0, 0x11, 0x22, 0x33, 0x44, 0x55, 0x66, 0x77}.data());
  b.flags = CanFrame::kEff;
  b.t_ns = 1700000000'001100'000LL;
  ASSERT_GT(format_candump(buf, sizeof buf, b, "vcan0"), 0u);
  EXPECT_STREQ(buf, "(1700000000.001100) vcan0 12345678#0011223344556677");
  CanFrame c;
  c.id = 0x321;
  c.flags = CanFrame::kRtr;
  c.t_ns = 1700000000'002100'000LL;
  ASSERT_GT(format_candump(buf, sizeof buf, c, "vcan0"), 0u);
  EXPECT_STREQ(buf, "(1700000000.002100) vcan0 321#R");
  EXPECT_EQ(format_candump(buf, 10, a, "vcan0"), 0u);  // does not fit: nothing half-written
}

TEST(CanFrame, ParseInvertsFormatForRandomFrames) {
  std::mt19937 rng(7);
  char buf[128];
  for (int i = 0; i < 2000; ++i) {
    CanFrame f;
    f.flags = (rng() & 1) ? CanFrame::kEff : 0;
    f.id = static_cast<std::uint32_t>(rng()) & (f.eff() ? 0x1FFFFFFFu : 0x7FFu);
    f.len = static_cast<std::uint8_t>(rng() % 9);
    for (auto& d : f.data) d = static_cast<std::uint8_t>(rng());
    for (std::size_t k = f.len; k < 8; ++k) f.data[k] = 0;
    f.t_ns = static_cast<std::int64_t>(rng() % 4000000000u) * 1000;
    ASSERT_GT(format_candump(buf, sizeof buf, f, "can0"), 0u);
    CanFrame g;
    std::string_view iface;
    ASSERT_TRUE(parse_candump(buf, g, &iface)) << buf;
    EXPECT_EQ(iface, "can0");
    EXPECT_EQ(g.id, f.id);
    EXPECT_EQ(g.len, f.len);
    EXPECT_EQ(g.flags, f.flags);
    EXPECT_EQ(g.data, f.data);
    EXPECT_EQ(g.t_ns, f.t_ns);
  }
  CanFrame g;
  EXPECT_FALSE(parse_candump("(1.000000) can0 1234#00", g));  // 4-digit id is neither SFF nor EFF
  EXPECT_FALSE(parse_candump("(1.000000) can0 800#00", g));   // SFF id > 0x7FF
  EXPECT_FALSE(parse_candump("(1.0) can0 123#00", g));        // usec must have 6 digits
  EXPECT_FALSE(parse_candump("(1.000000) can0 123#001122334455667788", g));  // 9 bytes
  EXPECT_TRUE(parse_candump("(1.000000) can0 123#00.11.22", g));
  EXPECT_EQ(g.len, 3);
}

TEST(VirtualCan, DeliversToOthersNotSelfAndBoundsQueues) {
  VirtualCanNetwork net(4);
  auto& a = net.attach("a");
  auto& b = net.attach("b");
  auto& c = net.attach("c");
  net.set_time_ns(5000);
  for (int i = 0; i < 6; ++i) ASSERT_TRUE(a.send(make_frame(0x100u + static_cast<unsigned>(i), 0)));
  std::array<CanFrame, 8> out;
  EXPECT_EQ(a.receive(out), 0u);
  ASSERT_EQ(b.receive(out), 4u);  // capacity 4: two dropped
  EXPECT_EQ(out[0].id, 0x100u);
  EXPECT_EQ(out[3].id, 0x103u);
  EXPECT_EQ(out[0].t_ns, 5000);
  EXPECT_EQ(b.counters().rx_dropped, 2u);
  EXPECT_TRUE(b.poll_status() & busstat::kRxOverflow);
  EXPECT_FALSE(b.poll_status() & busstat::kRxOverflow);  // events clear on poll
  EXPECT_EQ(c.receive(out), 4u);
  net.set_bus_off(true);
  EXPECT_FALSE(a.send(make_frame(0x1, 0)));
  EXPECT_TRUE(a.poll_status() & busstat::kBusOff);
}

TEST(CanLog, RecordedLogIsAcceptedByCanUtilsLog2long) {
  if (std::system("command -v log2long >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "can-utils log2long not installed (apt-get install can-utils)";
  VirtualCanNetwork net;
  auto& a = net.attach("a");
  auto& b = net.attach("b");
  RecordingBus rec(a, 16, "can0");
  rec.set_tx_time_ns(1'000'000);
  ASSERT_TRUE(rec.send(make_frame(0x080, 0)));
  const std::uint8_t d[4] = {0x0F, 0x00, 0x04, 0x01};
  ASSERT_TRUE(rec.send(make_frame(0x201, 4, d)));
  net.set_time_ns(2'500'000);
  const std::uint8_t e[8] = {0x37, 0x02, 0x10, 0x27, 0, 0, 0xFF, 0xFF};
  ASSERT_TRUE(b.send(make_frame(0x181, 8, e)));
  std::array<CanFrame, 4> out;
  ASSERT_EQ(rec.receive(out), 1u);
  const auto dir = std::filesystem::temp_directory_path() / "exo_hal_log2long";
  std::filesystem::create_directories(dir);
  ASSERT_TRUE(rec.write_candump(dir / "can.log", 1'700'000'000'000'000'000LL));
  const std::string cmd =
      "log2long < " + (dir / "can.log").string() + " > " + (dir / "long.txt").string();
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::ifstream in(dir / "long.txt");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string txt = ss.str();
  // log2long prints "(ts)  iface  ID   [len]  bytes"
  EXPECT_NE(txt.find("(1700000000.001000)"), std::string::npos) << txt;
  EXPECT_NE(txt.find("080   [0]"), std::string::npos) << txt;
  EXPECT_NE(txt.find("201   [4]  0F 00 04 01"), std::string::npos) << txt;
  EXPECT_NE(txt.find("(1700000000.002500)"), std::string::npos) << txt;
  EXPECT_NE(txt.find("181   [8]  37 02 10 27 00 00 FF FF"), std::string::npos) << txt;
}
