// Closed-loop harness: TDE-CFONTSM (+ velocity estimator) on the test knee plant.
#pragma once

#include <cmath>
#include <memory>
#include <numbers>
#include <vector>

#include "exo/control/tde_cfontsm.hpp"
#include "exo/control/velocity_estimator.hpp"
#include "knee_plant.hpp"

namespace exo::control::test {

inline constexpr double kRad2Deg = 180.0 / std::numbers::pi;

struct LoopOptions {
  KneeModel plant{};
  KneeTrajectory traj{};
  double duration_s = 20.0;  // 4 cycles at 0.2 Hz
  double dist_on_s = -1.0;   // step disturbance start (< 0: none)
  double dist_nm = 0.0;      // disturbance torque
  bool quantize = true;      // encoder quantization on the measured q
  int substeps = 10;         // RK4 steps per 1 ms tick
};

struct LoopResult {
  std::vector<double> t, e_deg, tau;  // per tick
  double rms_after(double t0) const {
    double s = 0.0;
    int n = 0;
    for (std::size_t i = 0; i < t.size(); ++i) {
      if (t[i] >= t0) {
        s += e_deg[i] * e_deg[i];
        ++n;
      }
    }
    return std::sqrt(s / n);
  }
  double max_abs_between(double t0, double t1) const {
    double m = 0.0;
    for (std::size_t i = 0; i < t.size(); ++i) {
      if (t[i] >= t0 && t[i] < t1) m = std::max(m, std::fabs(e_deg[i]));
    }
    return m;
  }
  // Σ|Δτ| per second over [t0, t1).
  double tv_per_s(double t0, double t1) const {
    double s = 0.0;
    for (std::size_t i = 1; i < t.size(); ++i) {
      if (t[i] >= t0 && t[i] < t1) s += std::fabs(tau[i] - tau[i - 1]);
    }
    return s / (t1 - t0);
  }
  int saturated_ticks = 0;
};

inline LoopResult run_loop(const TdeCfontsmParams& params, const LoopOptions& o) {
  auto ctl = std::make_unique<TdeCfontsm>(params);  // ~100 KB of GL memory: keep it off the stack
  VelocityEstimator vel(VelocityFilterParams{60.0, params.dt_s});
  const double h = params.dt_s;
  KneeState x{o.traj.q(0.0), o.traj.qd(0.0)};
  ctl->reset(x.q, x.qd);
  vel.reset(x.q, x.qd);
  LoopResult r;
  const auto n = static_cast<std::size_t>(std::lround(o.duration_s / h));
  r.t.reserve(n);
  r.e_deg.reserve(n);
  r.tau.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * h;
    const double q_meas = o.quantize ? quantize(x.q) : x.q;
    const double qd_est = vel.step(q_meas);
    const ControlInput in{o.traj.q(t), o.traj.qd(t), o.traj.qdd(t), q_meas, qd_est};
    const double tau = ctl->step(in);
    if (ctl->saturated()) ++r.saturated_ticks;
    r.t.push_back(t);
    r.e_deg.push_back((o.traj.q(t) - x.q) * kRad2Deg);
    r.tau.push_back(tau);
    const double dist = (o.dist_on_s >= 0.0 && t >= o.dist_on_s) ? o.dist_nm : 0.0;
    rk4_hold(o.plant, x, tau + dist, h, o.substeps);
  }
  return r;
}

// Total variation per second of the model-exact inverse-dynamics torque along the reference:
// the least a perfect tracker must vary its torque.
inline double ideal_tv_per_s(const KneeModel& m, const KneeTrajectory& tr, double t0, double t1,
                             double h) {
  double s = 0.0, prev = m.torque(tr.q(t0), tr.qd(t0), tr.qdd(t0));
  for (double t = t0 + h; t < t1; t += h) {
    const double v = m.torque(tr.q(t), tr.qd(t), tr.qdd(t));
    s += std::fabs(v - prev);
    prev = v;
  }
  return s / (t1 - t0);
}

}  // namespace exo::control::test
