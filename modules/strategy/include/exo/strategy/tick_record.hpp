// One telemetry record per logged tick (fixed binary layout, drained by the logger thread).
#pragma once

#include <cstdint>

namespace exo::strategy {

struct TickRecord {
  std::uint64_t tick;
  double t_s;
  double theta_h;        // human knee angle [rad] (shank IMU / sim truth sensor)
  double theta_e;        // exoskeleton knee angle [rad] (encoder)
  double theta_d;        // desired angle from the DMP [rad]
  double dtheta_h;       // [rad/s]
  double dtheta_e;       // [rad/s]
  double force;          // cuff interaction force F_int [N]
  double torque;         // commanded torque after safety [N·m]
  double phase;          // AFO phase [rad]
  double freq;           // AFO frequency [Hz]
  double amp;            // AFO amplitude [rad]
  double cost;           // eq. (5) immediate cost r [1]
  double amp_scale;      // tracked amplitude scale r of the DMP cycle [1] (1 = untracked or no DMP)
  std::uint32_t mode;    // strategy Mode
  std::uint32_t safety;  // SafetyState
  std::uint32_t cycle;
  std::uint32_t policy_id;
};

}  // namespace exo::strategy
