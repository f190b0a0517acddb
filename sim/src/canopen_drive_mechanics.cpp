#include <cmath>

#include "exo/sim/canopen_drive_mechanics.hpp"

namespace exo::sim {

void GearedJointMechanics::advance(double dt_s) noexcept {
  const double tau = joint_torque_nm() - p_.damping_nm_s * qd_ - p_.gravity_nm * std::sin(q_) -
                     p_.cuff_k_nm_per_rad * (q_ - p_.angle0_rad);
  qd_ += tau / p_.inertia_kg_m2 * dt_s;
  q_ += qd_ * dt_s;
}

double GearedJointMechanics::cuff_force_n() const noexcept {
  return -p_.cuff_k_nm_per_rad * (q_ - p_.angle0_rad) / p_.cuff_lever_m;
}

double GearedJointMechanics::analog_input_mv() const noexcept {
  return cuff_force_n() / p_.force_n_per_mv + p_.force_offset_mv;
}

}  // namespace exo::sim
