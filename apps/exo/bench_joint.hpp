// The simulated drive of one SPEX joint as `exo simdrive` (over socketcand) and `exo run --bus
// virtual --law hold` (in process) both build it: its CiA 402 configuration is
// sim::drive_config_for, and this is the bring-up bench mechanics behind it (drive and link,
// gravity, a soft cuff to a resting shank). The plant-backed drive with a walking wearer is
// sim::PlantDriveMechanics.
#pragma once

#include "exo/hal/spex_params.hpp"
#include "exo/sim/canopen_drive.hpp"
#include "exo/sim/canopen_drive_mechanics.hpp"

namespace exo::app {

inline sim::GearedJointParams bench_joint(const hal::SpexJoint& j) {
  sim::GearedJointParams m = sim::geared_joint_for(j);
  m.angle0_rad = 0.5 * (j.angle_min_rad + j.angle_max_rad);
  m.gravity_nm = 2.0;
  m.cuff_k_nm_per_rad = 5.0;
  return m;
}

}  // namespace exo::app
