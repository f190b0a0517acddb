#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "exo/hal/canopen/cob.hpp"
#include "exo/hal/canopen/emcy.hpp"
#include "exo/hal/canopen/pdo.hpp"
#include "exo/hal/canopen/sdo_client.hpp"
#include "exo/hal/virtual_can_bus.hpp"
#include "exo/sim/canopen_drive.hpp"

using namespace exo::hal;
using namespace exo::hal::canopen;

TEST(Pdo, EncodesLittleEndianPerMapping) {
  PdoMapping m;
  m.cob_id = 0x201;
  ASSERT_TRUE(m.add({0x6040, 0, 16, false}));
  ASSERT_TRUE(m.add({0x6071, 0, 16, true}));
  EXPECT_EQ(m.entries[0].record(), 0x60400010u);  // CiA 301 mapping record layout
  const std::int64_t v[2] = {0x000F, -250};
  const CanFrame f = pdo_encode(m, v);
  EXPECT_EQ(f.id, 0x201u);
  ASSERT_EQ(f.len, 4);
  const std::uint8_t expect[4] = {0x0F, 0x00, 0x06, 0xFF};  // -250 = 0xFF06
  EXPECT_EQ(std::memcmp(f.data.data(), expect, 4), 0);
  std::int64_t back[2];
  ASSERT_TRUE(pdo_decode(m, f, back));
  EXPECT_EQ(back[0], 0x000F);
  EXPECT_EQ(back[1], -250);
}

TEST(Pdo, DecodeSignExtendsAndRejectsWrongLength) {
  PdoMapping m;
  ASSERT_TRUE(m.add({0x6041, 0, 16, false}));
  ASSERT_TRUE(m.add({0x6064, 0, 32, true}));
  ASSERT_TRUE(m.add({0x6077, 0, 16, true}));
  EXPECT_FALSE(m.add({0x606C, 0, 32, true}));  // would exceed 64 bits
  const std::uint8_t d[8] = {0x37, 0x02, 0xFF, 0xFF, 0xFF, 0xFF, 0x00, 0x80};
  std::int64_t v[3];
  ASSERT_TRUE(pdo_decode(m, make_frame(0x181, 8, d), v));
  EXPECT_EQ(v[0], 0x0237);
  EXPECT_EQ(v[1], -1);
  EXPECT_EQ(v[2], -32768);
  EXPECT_FALSE(pdo_decode(m, make_frame(0x181, 7, d), v));
}

TEST(Names, AbortAndEmcyCodesAreNamed) {
  EXPECT_STREQ(sdo_abort_name(0x06020000), "object does not exist in the object dictionary");
  EXPECT_STREQ(sdo_abort_name(0x05040000), "SDO protocol timed out");
  EXPECT_STREQ(sdo_abort_name(0x12345678), "unknown abort code");
  EXPECT_STREQ(emcy_code_name(0x2310), "continuous over-current");
  EXPECT_STREQ(emcy_code_name(0x4321), "temperature");
  EXPECT_STREQ(emcy_code_name(0x8130), "life guard or heartbeat error");
}

namespace {
struct SdoRig {
  SdoRig() : mech(exo::sim::GearedJointParams{}) {
    auto& dp = net.attach("drive");
    client_port = &net.attach("client");
    sniff = &net.attach("sniffer");
    exo::sim::CanopenDriveConfig c;
    c.node_id = 5;
    c.boot_delay_ns = 0;
    drive = std::make_unique<exo::sim::CanopenDriveSim>(dp, mech, c);
    client = SdoClient(client_port, 5, 20'000'000);
    step();
    drain();
  }
  void step() {
    now += 1'000'000;
    net.set_time_ns(now);
    drive->step(now);
    std::array<CanFrame, 16> rx;
    std::size_t n = client_port->receive(rx);
    for (std::size_t i = 0; i < n; ++i) client.on_frame(rx[i], now);
    client.poll(now);
  }
  SdoState run() {
    for (int i = 0; i < 100 && client.state() == SdoState::kBusy; ++i) step();
    return client.state();
  }
  std::vector<CanFrame> drain() {
    std::vector<CanFrame> v;
    std::array<CanFrame, 64> rx;
    std::size_t n = sniff->receive(rx);
    v.assign(rx.begin(), rx.begin() + static_cast<long>(n));
    return v;
  }
  VirtualCanNetwork net;
  exo::sim::GearedJointMechanics mech;
  VirtualCanPort* client_port;
  VirtualCanPort* sniff;
  std::unique_ptr<exo::sim::CanopenDriveSim> drive;
  SdoClient client;
  std::int64_t now = 0;
};
}  // namespace

TEST(SdoClient, ExpeditedDownloadFrameMatchesCiA301) {
  SdoRig r;
  ASSERT_TRUE(r.client.download_u32(0x6060, 0, 10, 1, r.now));
  const auto sent = r.drain();
  ASSERT_EQ(sent.size(), 1u);
  EXPECT_EQ(sent[0].id, 0x605u);
  // 0x2F: initiate download, expedited, size indicated, 3 unused bytes.
  const std::uint8_t expect[8] = {0x2F, 0x60, 0x60, 0x00, 0x0A, 0, 0, 0};
  EXPECT_EQ(std::memcmp(sent[0].data.data(), expect, 8), 0);
  EXPECT_EQ(r.run(), SdoState::kDone);
  EXPECT_EQ(r.drive->mode(), 10);
}

TEST(SdoClient, ExpeditedAndSegmentedUpload) {
  SdoRig r;
  ASSERT_TRUE(r.client.upload(0x1000, 0, r.now));
  ASSERT_EQ(r.run(), SdoState::kDone);
  EXPECT_EQ(r.client.data_u32(), 0x00020192u);
  ASSERT_TRUE(r.client.upload(0x1008, 0, r.now));
  ASSERT_EQ(r.run(), SdoState::kDone);
  const auto d = r.client.data();
  EXPECT_EQ(std::string(d.begin(), d.end()), "EPOS4 sim (exo)");  // 15 bytes: 3 segments
}

TEST(SdoClient, SegmentedDownloadRoundTrip) {
  SdoRig r;
  const std::string s = "exo knee drive, segmented SDO transfer of 47 bytes";
  ASSERT_LE(s.size(), sdo::kMaxData);
  ASSERT_TRUE(r.client.download(
      0x2000, 0, {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()}, r.now));
  ASSERT_EQ(r.run(), SdoState::kDone);
  ASSERT_TRUE(r.client.upload(0x2000, 0, r.now));
  ASSERT_EQ(r.run(), SdoState::kDone);
  const auto d = r.client.data();
  EXPECT_EQ(std::string(d.begin(), d.end()), s);
}

TEST(SdoClient, AbortsAreReportedWithCode) {
  SdoRig r;
  ASSERT_TRUE(r.client.download_u32(0x6041, 0, 1, 2, r.now));  // statusword is read-only
  EXPECT_EQ(r.run(), SdoState::kAborted);
  EXPECT_EQ(r.client.abort_code(), sdo::kReadOnly);
  ASSERT_TRUE(r.client.upload(0x5FFF, 0, r.now));
  EXPECT_EQ(r.run(), SdoState::kAborted);
  EXPECT_EQ(r.client.abort_code(), sdo::kNoObject);
  r.drive->abort_sdo(0x1017, 0, sdo::kHardwareError);
  ASSERT_TRUE(r.client.download_u32(0x1017, 0, 10, 2, r.now));
  EXPECT_EQ(r.run(), SdoState::kAborted);
  EXPECT_STREQ(sdo_abort_name(r.client.abort_code()), "access failed due to a hardware error");
}

TEST(SdoClient, TimesOutAndTellsTheServer) {
  SdoRig r;
  r.drive->power_off();
  const std::int64_t t0 = r.now;
  ASSERT_TRUE(r.client.upload(0x1000, 0, r.now));
  (void)r.drain();
  EXPECT_EQ(r.run(), SdoState::kTimeout);
  EXPECT_EQ(r.client.abort_code(), sdo::kTimeout);
  // Deadline 20 ms, polled every 1 ms.
  EXPECT_GE(r.now - t0, 20'000'000);
  EXPECT_LE(r.now - t0, 22'000'000);
  const auto sent = r.drain();
  ASSERT_EQ(sent.size(), 1u);
  EXPECT_EQ(sent[0].data[0], 0x80);
  EXPECT_EQ(get_le(sent[0].data.data() + 4, 4), sdo::kTimeout);
}
