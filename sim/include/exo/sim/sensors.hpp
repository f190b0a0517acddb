// Sensor models (seeded, deterministic): joint encoder quantization with a backward-difference
// velocity (what a drive reports), cuff load-cell offset + Gaussian noise, shank-IMU noise on the
// human angle/velocity, motor torque as the drive estimates it. Latency is applied by SimHal
// (a ring of past samples), so it composes with the "delayed frames" fault.
#pragma once

#include <cstdint>

#include "exo/sim/random.hpp"

namespace exo::cfg {
class Section;
}

namespace exo::sim {

struct SensorParams {
  double encoder_counts_per_rev = 131072.0;  // 17-bit joint-side absolute encoder
  int latency_ticks = 1;
  double force_noise_n = 0.05;
  double force_offset_n = 0.02;
  double human_angle_noise_rad = 0.001;
  double human_velocity_noise_rad_s = 0.01;
  double torque_noise_nm = 0.0;
  void validate() const;
};

SensorParams load_sensor_params(exo::cfg::Section& s);

// What the plant really does at a sampling instant.
struct Truth {
  double theta_e = 0.0, omega_e = 0.0, theta_h = 0.0, omega_h = 0.0;
  double tau_m = 0.0, f_int = 0.0;
};

// One measured sample of every channel (SI units).
struct Sample {
  double angle = 0.0, velocity = 0.0, torque = 0.0, force = 0.0;
  double human_angle = 0.0, human_velocity = 0.0;
  std::int64_t t_ns = 0;
};

class SensorModel {
 public:
  SensorModel(const SensorParams& p, std::uint64_t seed);
  Sample measure(const Truth& x, std::int64_t t_ns) noexcept;
  double quantize(double angle) const noexcept;
  const SensorParams& params() const noexcept { return p_; }

 private:
  SensorParams p_;
  Rng rng_;
  double lsb_;
  double prev_q_ = 0.0;
  std::int64_t prev_t_ns_ = 0;
  bool has_prev_ = false;
};

}  // namespace exo::sim
