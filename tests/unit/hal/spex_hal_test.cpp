#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>

#include "exo/core/alloc_guard.hpp"
#include "exo/hal/canopen/sdo.hpp"
#include "spex_fixture.hpp"

using namespace exo;
using namespace exo::hal;
using exo::test::SpexRig;

namespace {
CommandFrame torque_cmd(double nm) {
  CommandFrame c;
  c.n_joints = 1;
  c.mode = CommandMode::kTorque;
  c.torque_nm[0] = nm;
  return c;
}
void start_and_enable(SpexRig& r) {
  ASSERT_TRUE(r.hal_->start()) << r.hal_->last_error();
  ASSERT_EQ(r.hal_->enable(), HalStatus::kOk) << r.hal_->last_error();
  ASSERT_LE(r.run_until([&] { return r.hal_->enabled(); }, 20), 10);
}
}  // namespace

TEST(SpexHal, StartupReachesOperationEnabled) {
  SpexRig r(test::default_spex(2));
  ASSERT_TRUE(r.hal_->start()) << r.hal_->last_error();
  // Configuration: ~27 SDO transfers per drive at one per tick plus NMT start.
  EXPECT_LT(r.world.now_ns(), 100'000'000);
  for (std::size_t j = 0; j < 2; ++j) {
    EXPECT_EQ(r.hal_->drive(j).phase(), SpexDriveLink::Phase::kRunning);
    EXPECT_STREQ(r.hal_->drive(j).device_name(), "EPOS4 sim (exo)");
    EXPECT_EQ(r.world.drive(j).mode(), cia402::kModeCyclicSyncTorque);
    EXPECT_EQ(r.world.drive(j).nmt(), canopen::NmtState::kOperational);
    EXPECT_EQ(r.world.drive(j).state(), cia402::State::kSwitchOnDisabled);
  }
  EXPECT_FALSE(r.hal_->enabled());
  ASSERT_EQ(r.hal_->enable(), HalStatus::kOk);
  // SOD -> ready -> switched on -> operation enabled: 3 transitions, each one SYNC plus one
  // tick of TPDO latency.
  const int ticks = r.run_until([&] { return r.hal_->enabled(); }, 50);
  EXPECT_LE(ticks, 8);
  for (std::size_t j = 0; j < 2; ++j)
    EXPECT_EQ(r.world.drive(j).state(), cia402::State::kOperationEnabled);
  EXPECT_EQ(r.tick(), HalStatus::kOk);
}

TEST(SpexHal, TorqueCommandAndPositionRoundTrip) {
  SpexRig r(test::default_spex(1));
  start_and_enable(r);
  const auto& J = r.params.joints[0];
  // Independent conversion: joint N·m -> motor N·m -> permille of kt * I_rated.
  const double rated = J.torque_constant_nm_a * J.rated_current_a;
  const double tau = 5.0;
  const long expect_pm = std::lround(tau / (J.gear_ratio * J.gear_efficiency) / rated * 1000.0);
  const auto cmd = torque_cmd(tau);
  for (int i = 0; i < 3; ++i) r.tick(cmd);
  EXPECT_EQ(r.world.drive(0).target_torque_permille(), expect_pm);
  // The drive applies it using the rated torque the master wrote into 0x6076 (the sim's
  // power-on value is deliberately different).
  EXPECT_NEAR(r.world.drive(0).applied_motor_torque_nm(),
              static_cast<double>(expect_pm) / 1000.0 * rated, 1e-6);
  r.tick(cmd);
  EXPECT_NEAR(r.frame.joints[0].torque_nm, tau, J.gear_ratio * J.gear_efficiency * rated / 1000.0);
  // Position: put the joint at a known angle with zero torque.
  const auto zero = torque_cmd(0.0);
  r.mechs[0]->set_state(1.0, 0.0);
  for (int i = 0; i < 3; ++i) r.tick(zero);
  const double q_lsb = 2 * std::numbers::pi / (J.counts_per_rev * J.gear_ratio);
  EXPECT_NEAR(r.frame.joints[0].angle_rad, 1.0, q_lsb);
  EXPECT_EQ(
      r.frame.joints[0].status & (status::kDriveDisabled | status::kCommTimeout | status::kStale),
      0u);
  // Velocity: 60 rpm at the motor is 2π/100 rad/s at the joint (quantised to 1 rpm).
  r.mechs[0]->set_state(1.0, 2 * std::numbers::pi / J.gear_ratio);
  r.tick(zero);
  r.tick(zero);
  // Tolerance: 1 rpm quantisation plus the damping decay over the 2 ticks of latency.
  EXPECT_NEAR(
      r.frame.joints[0].velocity_rad_s, 2 * std::numbers::pi / J.gear_ratio,
      2 * std::numbers::pi / 60.0 / J.gear_ratio + 0.03 * 2 * std::numbers::pi / J.gear_ratio);
  EXPECT_GT(r.frame.joints[0].velocity_rad_s, 0.9 * 2 * std::numbers::pi / J.gear_ratio);
}

TEST(SpexHal, TorqueIsGatedUntilEnabledAndClamped) {
  SpexRig r(test::default_spex(1));
  ASSERT_TRUE(r.hal_->start()) << r.hal_->last_error();
  for (int i = 0; i < 5; ++i) r.tick(torque_cmd(5.0));
  EXPECT_EQ(r.world.drive(0).target_torque_permille(), 0);  // not enabled: zero torque
  ASSERT_EQ(r.hal_->enable(), HalStatus::kOk);
  r.run_until([&] { return r.hal_->enabled(); }, 20);
  for (int i = 0; i < 3; ++i) r.tick(torque_cmd(1e6));
  const auto& J = r.params.joints[0];
  EXPECT_EQ(r.world.drive(0).target_torque_permille(),
            std::lround(J.max_torque_nm / (J.gear_ratio * J.gear_efficiency) / J.rated_torque_nm() *
                        1000));
  r.tick(torque_cmd(std::nan("")));
  r.tick(torque_cmd(std::nan("")));
  EXPECT_EQ(r.world.drive(0).target_torque_permille(), 0);
}

TEST(SpexHal, RefusesEnableWhenSensorOutOfRange) {
  SpexRig r(test::default_spex(1));
  ASSERT_TRUE(r.hal_->start()) << r.hal_->last_error();
  r.mechs[0]->set_state(3.0, 0.0);  // above angle_max_rad = 2.2
  for (int i = 0; i < 3; ++i) r.tick();
  EXPECT_NE(r.frame.joints[0].status & status::kInvalid, 0u);
  EXPECT_EQ(r.hal_->enable(), HalStatus::kDegraded);
  EXPECT_NE(std::string(r.hal_->last_error()).find("out of range"), std::string::npos);
  for (int i = 0; i < 10; ++i) r.tick(torque_cmd(5.0));
  EXPECT_FALSE(r.hal_->enabled());
  EXPECT_EQ(r.world.drive(0).target_torque_permille(), 0);
}

// Defined fault state: latched fault, zero torque and "disable voltage" in the same tick,
// enabled() false, read() returns kFault, the drive ends in switch on disabled (or Fault).
static void expect_fault_state(SpexRig& r) {
  EXPECT_TRUE(r.hal_->faulted());
  EXPECT_FALSE(r.hal_->enabled());
  r.tick(torque_cmd(5.0));
  EXPECT_EQ(r.last_read, HalStatus::kFault);
  r.tick(torque_cmd(5.0));
  const auto s = r.world.drive(0).state();
  if (r.world.drive(0).nmt() == canopen::NmtState::kOperational) {
    EXPECT_TRUE(s == cia402::State::kSwitchOnDisabled || s == cia402::State::kFault)
        << cia402::state_name(s);
  }
  EXPECT_EQ(r.world.drive(0).applied_motor_torque_nm(), 0.0);
}

TEST(SpexHal, MissedHeartbeatFaultsWithinTimeout) {
  SpexRig r(test::default_spex(1));
  start_and_enable(r);
  r.world.drive(0).set_heartbeat_muted(true);
  // Bound: consumer timeout (35 ms) after the last heartbeat, which is at most one producer
  // period (10 ms) old, plus one tick to read it.
  const int ticks = r.run_until([&] { return r.hal_->faulted(); }, 200, nullptr);
  EXPECT_LE(ticks, 35 + 10 + 1);
  EXPECT_GE(ticks, 35 - 10);
  EXPECT_TRUE(r.has_fault(SpexFaultKind::kHeartbeatTimeout));
  expect_fault_state(r);
}

TEST(SpexHal, EmcyFaultsWithinTwoTicks) {
  SpexRig r(test::default_spex(1));
  start_and_enable(r);
  for (int i = 0; i < 3; ++i) r.tick(torque_cmd(3.0));
  r.world.drive(0).raise_fault(0x2310, r.world.now_ns());
  const int ticks = r.run_until([&] { return r.hal_->faulted(); }, 50);
  EXPECT_LE(ticks, 1);
  ASSERT_FALSE(r.hal_->faults().empty());
  EXPECT_EQ(r.hal_->faults()[0].kind, SpexFaultKind::kEmcy);
  EXPECT_EQ(r.hal_->faults()[0].code, 0x2310u);
  EXPECT_NE(std::string(r.hal_->last_error()).find("continuous over-current"), std::string::npos);
  expect_fault_state(r);
  // Recovery: enable() sends a fault reset (rising edge) and walks the drive back up.
  ASSERT_EQ(r.hal_->enable(), HalStatus::kOk);
  EXPECT_LE(r.run_until([&] { return r.hal_->enabled(); }, 50), 10);
  EXPECT_EQ(r.world.drive(0).state(), cia402::State::kOperationEnabled);
}

TEST(SpexHal, SdoAbortAtStartupFailsWithName) {
  SpexRig r(test::default_spex(1));
  r.world.drive(0).abort_sdo(0x6060, 0, canopen::sdo::kValueRange);
  EXPECT_FALSE(r.hal_->start());
  EXPECT_TRUE(r.has_fault(SpexFaultKind::kSdoAbort));
  EXPECT_NE(std::string(r.hal_->last_error()).find("invalid value for parameter"),
            std::string::npos)
      << r.hal_->last_error();
  // start() returns at the tick the abort arrives: well before the SDO timeout.
  EXPECT_LT(r.world.now_ns(), 20'000'000);
}

TEST(SpexHal, BusOffFaultsInOneTickAndRecovers) {
  SpexRig r(test::default_spex(1));
  start_and_enable(r);
  r.world.net().set_bus_off(true);
  EXPECT_LE(r.run_until([&] { return r.hal_->faulted(); }, 20), 1);
  EXPECT_TRUE(r.has_fault(SpexFaultKind::kBusOff));
  EXPECT_NE(r.frame.status & status::kBusOff, 0u);
  EXPECT_EQ(r.hal_->enable(), HalStatus::kFault);  // refused while bus-off
  r.world.net().set_bus_off(false);
  r.tick();
  r.tick();
  ASSERT_EQ(r.hal_->enable(), HalStatus::kOk) << r.hal_->last_error();
  EXPECT_LE(r.run_until([&] { return r.hal_->enabled(); }, 50), 10);
}

TEST(SpexHal, FrameStormFaultsWithinStormTicks) {
  SpexRig r(test::default_spex(1));
  start_and_enable(r);
  auto& babbler = r.world.net().attach("babbler");
  int ticks = 0;
  for (; ticks < 50 && !r.hal_->faulted(); ++ticks) {
    for (int k = 0; k < 200; ++k) (void)babbler.send(make_frame(0x001, 8));  // top priority
    r.tick(torque_cmd(1.0));
  }
  EXPECT_LE(ticks, static_cast<int>(r.params.storm_ticks) + 1);
  EXPECT_TRUE(r.has_fault(SpexFaultKind::kFrameStorm));
  expect_fault_state(r);
}

TEST(SpexHal, NmtStopFromAnotherNodeFaults) {
  SpexRig r(test::default_spex(1));
  start_and_enable(r);
  auto& other = r.world.net().attach("peer");
  (void)other.send(canopen::nmt_frame(canopen::NmtCommand::kStop, 1));
  // PDOs stop at once (pdo_timeout 5 ms) and the next heartbeat says "stopped" (<= 10 ms).
  EXPECT_LE(r.run_until([&] { return r.hal_->faulted(); }, 50), 10);
  EXPECT_TRUE(r.has_fault(SpexFaultKind::kPdoTimeout) || r.has_fault(SpexFaultKind::kNmtStateLost));
  EXPECT_FALSE(r.hal_->enabled());
}

TEST(SpexHal, RecoversAfterDrivePowerCycle) {
  SpexRig r(test::default_spex(1));
  start_and_enable(r);
  r.world.drive(0).power_off();
  // The PDO timeout (5 ms) sees it first, the heartbeat consumer (35 ms) confirms it.
  EXPECT_LE(r.run_until([&] { return r.hal_->faulted(); }, 100), 5 + 2);
  EXPECT_TRUE(r.has_fault(SpexFaultKind::kPdoTimeout));
  EXPECT_EQ(r.hal_->enable(), HalStatus::kFault);  // no process data: refused
  EXPECT_LE(r.run_until([&] { return r.has_fault(SpexFaultKind::kHeartbeatTimeout); }, 100), 46);
  EXPECT_EQ(r.hal_->enable(), HalStatus::kFault);  // no heartbeat: refused
  r.world.drive(0).power_on(r.world.now_ns());
  // Boot-up message -> automatic re-configuration (PDO mapping was lost with the power).
  EXPECT_LE(
      r.run_until([&] { return r.hal_->drive(0).phase() == SpexDriveLink::Phase::kRunning; }, 200),
      60);
  EXPECT_TRUE(r.has_fault(SpexFaultKind::kHeartbeatTimeout));
  EXPECT_FALSE(r.hal_->enabled());  // never re-enables by itself
  ASSERT_EQ(r.hal_->enable(), HalStatus::kOk) << r.hal_->last_error();
  EXPECT_LE(r.run_until([&] { return r.hal_->enabled(); }, 50), 10);
  for (int i = 0; i < 3; ++i) r.tick(torque_cmd(5.0));
  EXPECT_NE(r.world.drive(0).target_torque_permille(), 0);
}

TEST(SpexHal, StuckTransitionTimesOut) {
  SpexRig r(test::default_spex(1));
  ASSERT_TRUE(r.hal_->start()) << r.hal_->last_error();
  r.world.drive(0).set_controlword_ignored(true);
  ASSERT_EQ(r.hal_->enable(), HalStatus::kOk);
  const int ticks = r.run_until([&] { return r.hal_->faulted(); }, 400);
  EXPECT_GE(ticks, 195);
  EXPECT_LE(ticks, 203);  // transition_timeout_ms = 200
  EXPECT_TRUE(r.has_fault(SpexFaultKind::kTransitionTimeout));
}

TEST(SpexHal, DefinedShutdownLeavesDrivesDisabledAndPreOperational) {
  SpexRig r(test::default_spex(1));
  start_and_enable(r);
  r.hal_->stop();
  r.world.advance_to(r.world.now_ns() + 2'000'000);
  EXPECT_EQ(r.world.drive(0).state(), cia402::State::kSwitchOnDisabled);
  EXPECT_EQ(r.world.drive(0).nmt(), canopen::NmtState::kPreOperational);
  EXPECT_FALSE(r.hal_->faulted());
}

TEST(SpexHal, RtPathAllocatesNothing) {
  ASSERT_TRUE(alloc_guard::installed()) << "exo_alloc_guard not linked";
  SpexRig r(test::default_spex(2));
  start_and_enable(r);
  auto cmd = torque_cmd(2.0);
  cmd.n_joints = 2;
  SensorFrame frame;
  alloc_guard::reset();
  for (int i = 0; i < 3000; ++i) {
    {
      alloc_guard::Scope armed;
      (void)r.hal_->read(frame);
      (void)r.hal_->write(cmd);
      if (i == 1500) (void)r.hal_->enable();
    }
    r.world.advance_to(r.world.now_ns() + 1'000'000);
  }
  EXPECT_EQ(alloc_guard::count(), 0u) << "first size " << alloc_guard::first_size();
  EXPECT_TRUE(r.hal_->enabled());
}
