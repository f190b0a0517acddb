// [safety] loader: every key declared once with unit, range, default and source.
#include <stdexcept>
#include <string>

#include "exo/core/config.hpp"
#include "exo/core/safety_limits.hpp"

namespace exo::core {

namespace {
using exo::cfg::Int;
using exo::cfg::Num;
using exo::cfg::Str;

constexpr Num kJointMin{"joint_min_rad",
                        "rad",
                        -1.0,
                        0.5,
                        -0.1745,
                        "lowest allowed joint angle (knee: -10 deg hyperextension)",
                        "design default; Fukuchi 2018 knee cycles reach -4 deg at heel strike"};
constexpr Num kJointMax{"joint_max_rad",
                        "rad",
                        0.1,
                        2.6,
                        1.9199,
                        "highest allowed joint angle (knee: 110 deg flexion)",
                        "design default; knee ROM 0..140 deg (Winter 2009)"};
constexpr Num kVelMax{"velocity_max_rad_s",
                      "rad/s",
                      0.1,
                      20.0,
                      6.0,
                      "largest allowed absolute joint velocity",
                      "design default; walking knee peaks ~5-6 rad/s (Fukuchi 2018 data)"};
constexpr Num kTorqueMax{"torque_max_nm",
                         "N*m",
                         0.1,
                         200.0,
                         30.0,
                         "largest allowed absolute commanded torque (trips, not clamped)",
                         "design default; 2.5x max shank gravity torque 11.7 N*m"};
constexpr Num kMeasTorqueMax{"measured_torque_max_nm",
                             "N*m",
                             0.1,
                             300.0,
                             40.0,
                             "largest allowed absolute measured joint torque",
                             "design default"};
constexpr Num kRateMax{"torque_rate_max_nm_s",
                       "N*m/s",
                       1.0,
                       1.0e5,
                       2000.0,
                       "largest allowed absolute change of commanded torque per second",
                       "design default (2 N*m per 1 ms tick)"};
constexpr Num kForceMax{
    "interaction_force_max_n",
    "N",
    1.0,
    1000.0,
    40.0,
    "largest allowed absolute cuff interaction force",
    "design default; paper keeps abs(F_int) <= 2 N in normal use (Fig. 10, 14)"};
constexpr Int kStale{"stale_ticks_max",
                     "ticks",
                     0,
                     100,
                     3,
                     "consecutive stale ticks tolerated per joint/cuff channel",
                     "design default"};
constexpr Int kOvWindow{"overrun_window_ticks",
                        "ticks",
                        1,
                        1000000,
                        1000,
                        "sliding window for the overrun budget",
                        "design default (1 s at 1 kHz)"};
constexpr Int kOvMax{
    "overruns_max_per_window", "count", 0,
    kMaxOverrunsPerWindow,     5,       "overrun ticks tolerated per window (the next one trips)",
    "design default"};
constexpr Int kHbTimeout{"learner_heartbeat_timeout_ticks",
                         "ticks",
                         1,
                         600000,
                         2000,
                         "learner silence (ZERO_FORCE only) before the stall advisory",
                         "design default (2 s; one PI2 update takes < 1 s)"};
constexpr Str kEstop{"estop_source", "any",
                     "where the status::kEstop bit is read: frame, hal, or any", "frame|hal|any"};
constexpr Num kRamp{"ramp_time_s",
                    "s",
                    0.0,
                    kMaxRampTimeS,
                    0.005,
                    "time from detection to zero torque and drive disabled (0 = cut at once)",
                    "design default; issue 6 requires <= 10 ms"};

constexpr Num kCuffK{
    "cuff_stiffness_n_rad",
    "N/rad",
    0.0,
    1000.0,
    42.5,
    "cuff model: F_int per rad of (human - exo) angle, for the plausibility check",
    "paper exp. 1/2: RMS F / RMS error = 1.05 N / 1.43 deg = 42 N/rad (docs/sim.md)"};
constexpr Num kCuffB{"cuff_damping_n_s_rad",
                     "N*s/rad",
                     0.0,
                     100.0,
                     1.0,
                     "cuff model: F_int per rad/s of (human - exo) velocity",
                     "assumed cuff damping B_c r = 5 N*s/m * 0.2 m (docs/sim.md)"};
constexpr Num kCuffTol{"cuff_residual_max_n",
                       "N",
                       0.0,
                       1000.0,
                       2.0,
                       "largest tolerated cuff-model residual (stuck/spike/drift sensor); 0 = off",
                       "design: paper keeps abs(F_int) <= 2 N (Fig. 10, 14); 2 N / k = 2.7 deg "
                       "keeps a wrong encoder inside the -10 deg joint limit; noise ~0.1 N"};
constexpr Num kJointCons{
    "joint_consistency_max_rad",
    "rad",
    0.0,
    1.0,
    0.0,
    "largest leaky sum of encoder step minus velocity*dt (stuck angle); 0 = off",
    "design default (sim: exactly 0 without faults; tune for the drive's "
    "velocity filter)"};

constexpr Num kGrantMargin{
    "grant_range_margin_rad",
    "rad",
    0.0,
    0.5,
    0.0349,
    "torque is granted (IDLE -> ZERO_FORCE) only with every joint this far inside the range",
    "design default (2 deg): a passive exo resting at the limit must not trip on the first "
    "powered tick"};

constexpr Int kStuckN{"stuck_samples_max",
                      "ticks",
                      0,
                      100000,
                      0,
                      "consecutive bitwise-identical fresh cuff-force / IMU-angle samples while "
                      "the joint moves that trip kImplausibleSensor (stuck-at); 0 = off",
                      "design: a real load cell/IMU always has noise (sim: 0.05 N, 0.001 rad 1 "
                      "sigma, no quantization); 50 ticks = 50 ms"};
constexpr Num kStuckMotion{"stuck_motion_min_rad_s",
                           "rad/s",
                           0.0,
                           10.0,
                           0.1,
                           "joint speed above which a repeated cuff/IMU sample counts as stuck",
                           "design default: at rest a quantized channel may repeat"};

EstopSource parse_estop(const std::string& s) {
  if (s == "frame") return EstopSource::kFrame;
  if (s == "hal") return EstopSource::kHal;
  return EstopSource::kAny;
}

[[noreturn]] void bad(const char* field, const std::string& why) {
  throw std::invalid_argument(std::string("SafetyLimits.") + field + ": " + why);
}
}  // namespace

void SafetyLimits::validate() const {
  auto pos = [](double v) { return finite(v) && v > 0.0; };
  if (!finite(joint_min_rad) || !finite(joint_max_rad) || !(joint_min_rad < joint_max_rad)) {
    bad("joint_min_rad", "must be finite and below joint_max_rad");
  }
  if (!pos(velocity_max_rad_s)) bad("velocity_max_rad_s", "must be > 0");
  if (!pos(torque_max_nm)) bad("torque_max_nm", "must be > 0");
  if (!pos(measured_torque_max_nm)) bad("measured_torque_max_nm", "must be > 0");
  if (!pos(torque_rate_max_nm_s)) bad("torque_rate_max_nm_s", "must be > 0");
  if (!pos(interaction_force_max_n)) bad("interaction_force_max_n", "must be > 0");
  if (overrun_window_ticks == 0) bad("overrun_window_ticks", "must be >= 1");
  if (overruns_max_per_window > kMaxOverrunsPerWindow) {
    bad("overruns_max_per_window", "must be <= " + std::to_string(kMaxOverrunsPerWindow));
  }
  if (learner_heartbeat_timeout_ticks == 0) bad("learner_heartbeat_timeout_ticks", "must be >= 1");
  if (!finite(ramp_time_s) || ramp_time_s < 0.0 || ramp_time_s > kMaxRampTimeS) {
    bad("ramp_time_s", "must be in [0, 0.010] s");
  }
  if (!finite(cuff_stiffness_n_rad) || cuff_stiffness_n_rad < 0.0) {
    bad("cuff_stiffness_n_rad", "must be finite and >= 0");
  }
  if (!finite(cuff_damping_n_s_rad) || cuff_damping_n_s_rad < 0.0) {
    bad("cuff_damping_n_s_rad", "must be finite and >= 0");
  }
  if (!finite(joint_consistency_max_rad) || joint_consistency_max_rad < 0.0) {
    bad("joint_consistency_max_rad", "must be finite and >= 0 (0 = off)");
  }
  if (!finite(cuff_residual_max_n) || cuff_residual_max_n < 0.0) {
    bad("cuff_residual_max_n", "must be finite and >= 0 (0 = off)");
  }
  if (!finite(stuck_motion_min_rad_s) || stuck_motion_min_rad_s < 0.0) {
    bad("stuck_motion_min_rad_s", "must be finite and >= 0");
  }
  if (!finite(grant_range_margin_rad) || grant_range_margin_rad < 0.0 ||
      !(2.0 * grant_range_margin_rad < joint_max_rad - joint_min_rad)) {
    bad("grant_range_margin_rad", "must be finite, >= 0 and leave a non-empty grant range");
  }
}

SafetyLimits load_safety(exo::cfg::Section& s) {
  SafetyLimits l;
  l.joint_min_rad = s.get(kJointMin);
  l.joint_max_rad = s.get(kJointMax);
  l.velocity_max_rad_s = s.get(kVelMax);
  l.torque_max_nm = s.get(kTorqueMax);
  l.measured_torque_max_nm = s.get(kMeasTorqueMax);
  l.torque_rate_max_nm_s = s.get(kRateMax);
  l.interaction_force_max_n = s.get(kForceMax);
  l.stale_ticks_max = static_cast<std::uint32_t>(s.get(kStale));
  l.overrun_window_ticks = static_cast<std::uint32_t>(s.get(kOvWindow));
  l.overruns_max_per_window = static_cast<std::uint32_t>(s.get(kOvMax));
  l.learner_heartbeat_timeout_ticks = static_cast<std::uint32_t>(s.get(kHbTimeout));
  l.estop_source = parse_estop(s.get(kEstop));
  l.ramp_time_s = s.get(kRamp);
  l.cuff_stiffness_n_rad = s.get(kCuffK);
  l.cuff_damping_n_s_rad = s.get(kCuffB);
  l.cuff_residual_max_n = s.get(kCuffTol);
  l.joint_consistency_max_rad = s.get(kJointCons);
  l.grant_range_margin_rad = s.get(kGrantMargin);
  l.stuck_samples_max = static_cast<std::uint32_t>(s.get(kStuckN));
  l.stuck_motion_min_rad_s = s.get(kStuckMotion);
  // Cross-field checks that the per-key ranges cannot express.
  if (!(l.joint_min_rad < l.joint_max_rad)) {
    s.fail("joint_max_rad", "must be greater than joint_min_rad");
  }
  if (!(2.0 * l.grant_range_margin_rad < l.joint_max_rad - l.joint_min_rad)) {
    s.fail("grant_range_margin_rad", "leaves no joint range in which torque may be granted");
  }
  if (l.measured_torque_max_nm < l.torque_max_nm) {
    s.fail("measured_torque_max_nm",
           "must be >= torque_max_nm (a legal command must not trip the measured limit)");
  }
  s.finish();
  return l;
}

SafetyLimits load_safety_file(const std::filesystem::path& file) {
  auto doc = exo::cfg::Document::load(file);
  auto root = doc.root();
  auto s = root.section("safety", true);
  SafetyLimits l = load_safety(s);
  root.finish();
  return l;
}

}  // namespace exo::core
