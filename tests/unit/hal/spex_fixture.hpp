// Test fixture: SpexHal against simulated CiA 402 drives on the in-process virtual bus.
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "exo/hal/recording_bus.hpp"
#include "exo/hal/spex_hal.hpp"
#include "exo/sim/canopen_drive.hpp"

namespace exo::test {

inline hal::SpexParams default_spex(std::size_t n_joints = 1) {
  hal::SpexParams p;
  for (std::size_t j = 0; j < n_joints; ++j) {
    hal::SpexJoint J;
    J.name = "joint" + std::to_string(j);
    J.node_id = static_cast<std::uint8_t>(j + 1);
    J.gear_ratio = 100.0;
    J.gear_efficiency = 0.85;
    J.torque_constant_nm_a = 0.0705;
    J.rated_current_a = 3.21;
    p.joints.push_back(J);
  }
  return p;
}

inline sim::CanopenDriveConfig drive_for(const hal::SpexParams& p, const hal::SpexJoint& J) {
  sim::CanopenDriveConfig c = sim::drive_config_for(p, J);
  c.rated_torque = 100'000;  // deliberately wrong: the master must write the configured value
  return c;
}

struct SpexRig {
  explicit SpexRig(hal::SpexParams p, std::int64_t step_ns = 1'000'000)
      : params(std::move(p)), world(step_ns) {
    for (const auto& J : params.joints) {
      mechs.push_back(std::make_unique<sim::GearedJointMechanics>(sim::geared_joint_for(J)));
      world.add_drive(*mechs.back(), drive_for(params, J));
    }
    port = &world.net().attach("master");
    hal_ = std::make_unique<hal::SpexHal>(params, *port, world);
  }
  // One control tick at the current world time, then advance one period.
  hal::HalStatus tick(const CommandFrame& cmd) {
    last_read = hal_->read(frame);
    const auto w = hal_->write(cmd);
    world.advance_to(world.now_ns() + 1'000'000);
    return last_read == hal::HalStatus::kFault ? last_read : w;
  }
  hal::HalStatus tick() {
    CommandFrame c;
    c.n_joints = static_cast<std::uint32_t>(params.joints.size());
    return tick(c);
  }
  // Ticks until pred() or max ticks; returns ticks used (max+1 if never).
  template <class P>
  int run_until(P pred, int max, const CommandFrame* cmd = nullptr) {
    for (int i = 0; i < max; ++i) {
      if (pred()) return i;
      if (cmd)
        tick(*cmd);
      else
        tick();
    }
    return pred() ? max : max + 1;
  }
  bool has_fault(hal::SpexFaultKind k) const {
    for (const auto& f : hal_->faults())
      if (f.kind == k) return true;
    return false;
  }

  hal::SpexParams params;
  sim::CanopenDriveWorld world;
  std::vector<std::unique_ptr<sim::GearedJointMechanics>> mechs;
  hal::VirtualCanPort* port = nullptr;
  std::unique_ptr<hal::SpexHal> hal_;
  SensorFrame frame;
  hal::HalStatus last_read = hal::HalStatus::kOk;
};

}  // namespace exo::test
