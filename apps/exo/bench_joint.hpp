// The simulated drive of one SPEX joint as `exo simdrive` (over socketcand) and `exo run --bus
// virtual --law hold` (in process) both build it: its CiA 402 configuration from spex.toml, and
// the bring-up bench mechanics behind it (drive and link, gravity, a soft cuff to a resting
// shank). The plant-backed drive with a walking wearer is sim::PlantDriveMechanics.
#pragma once

#include "exo/hal/spex_params.hpp"
#include "exo/sim/canopen_drive.hpp"
#include "exo/sim/canopen_drive_mechanics.hpp"

namespace exo::app {

inline sim::GearedJointParams bench_joint(const hal::SpexJoint& j) {
  sim::GearedJointParams m;
  m.gear_ratio = j.gear_ratio;
  m.gear_efficiency = j.gear_efficiency;
  m.angle0_rad = 0.5 * (j.angle_min_rad + j.angle_max_rad);
  m.gravity_nm = 2.0;
  m.cuff_k_nm_per_rad = 5.0;
  m.force_n_per_mv = j.force_n_per_mv;
  m.force_offset_mv = j.force_offset_mv;
  return m;
}

inline sim::CanopenDriveConfig drive_config(const hal::SpexParams& p, const hal::SpexJoint& j) {
  sim::CanopenDriveConfig c;
  c.node_id = j.node_id;
  c.od = p.od;
  c.counts_per_rev = j.counts_per_rev;
  c.velocity_unit_rpm = j.velocity_unit_rpm;
  return c;
}

}  // namespace exo::app
