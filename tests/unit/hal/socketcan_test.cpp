#include <gtest/gtest.h>
#include <linux/can.h>
#include <linux/can/error.h>

#include "exo/hal/socketcan_bus.hpp"

using namespace exo::hal;

TEST(SocketCan, ErrorFramesBecomeStatusBits) {
  std::uint8_t d[8] = {};
  EXPECT_EQ(SocketCanBus::error_bits(CAN_ERR_BUSOFF, d, 8), busstat::kBusOff);
  d[1] = CAN_ERR_CRTL_TX_PASSIVE;
  EXPECT_EQ(SocketCanBus::error_bits(CAN_ERR_CRTL, d, 8), busstat::kErrorPassive);
  d[1] = CAN_ERR_CRTL_RX_WARNING;
  EXPECT_EQ(SocketCanBus::error_bits(CAN_ERR_CRTL, d, 8), busstat::kErrorWarning);
  EXPECT_EQ(SocketCanBus::error_bits(CAN_ERR_LOSTARB, d, 8), busstat::kLostArbitration);
  EXPECT_EQ(SocketCanBus::error_bits(CAN_ERR_PROT, d, 8), busstat::kProtocolError);
}

TEST(SocketCan, OpenFailsCleanlyWithoutAfCanOrInterface) {
  std::string why;
  SocketCanBus bus;
  if (!SocketCanBus::available(&why)) {
    EXPECT_FALSE(bus.open("vcan0"));
    EXPECT_NE(std::string(bus.error()).find("socket"), std::string::npos);
    EXPECT_FALSE(bus.send(make_frame(0x80, 0)));  // closed bus drops, never blocks
    GTEST_SKIP() << "vcan tests skipped: " << why;
  }
  EXPECT_FALSE(bus.open("exo_no_such_if0"));
}

TEST(SocketCan, SpexStartupOverVcan0) {
  std::string why;
  if (!SocketCanBus::available(&why)) GTEST_SKIP() << "needs vcan0: " << why;
  SocketCanBus bus;
  if (!bus.open("vcan0"))
    GTEST_SKIP() << "needs vcan0 (ip link add vcan0 type vcan): " << bus.error();
  // With vcan present the CAN_RAW loop round trip is checked: a second socket sees our frame.
  SocketCanBus peer;
  ASSERT_TRUE(peer.open("vcan0"));
  ASSERT_TRUE(bus.send(make_frame(0x123, 2)));
  std::array<CanFrame, 4> out;
  std::size_t n = 0;
  for (int i = 0; i < 1000 && n == 0; ++i) n = peer.receive(out);
  ASSERT_EQ(n, 1u);
  EXPECT_EQ(out[0].id, 0x123u);
  EXPECT_GT(out[0].t_ns, 0);
}
