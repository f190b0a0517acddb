#include "exo/sim/faults.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "exo/core/config.hpp"

namespace exo::sim {

namespace {
constexpr std::array<std::string_view, 8> kKindNames{
    "dropout",       "stuck", "nan", "spike", "bias_drift", "actuator_saturation",
    "actuator_loss", "delay"};
constexpr std::array<std::string_view, 8> kChannelNames{
    "joint_angle", "joint_velocity", "joint_torque", "cuff_force",
    "human_angle", "human_velocity", "actuator",     "frame"};

bool is_sensor(Channel c) { return static_cast<std::size_t>(c) < kSensorChannels; }
}  // namespace

bool parse_fault_kind(std::string_view s, FaultKind& out) {
  for (std::size_t i = 0; i < kKindNames.size(); ++i) {
    if (kKindNames[i] == s) {
      out = static_cast<FaultKind>(i);
      return true;
    }
  }
  return false;
}

bool parse_channel(std::string_view s, Channel& out) {
  for (std::size_t i = 0; i < kChannelNames.size(); ++i) {
    if (kChannelNames[i] == s) {
      out = static_cast<Channel>(i);
      return true;
    }
  }
  return false;
}

std::string_view to_string(FaultKind k) { return kKindNames[static_cast<std::size_t>(k)]; }
std::string_view to_string(Channel c) { return kChannelNames[static_cast<std::size_t>(c)]; }

std::string_view fault_mismatch(const Fault& f) {
  switch (f.kind) {
    case FaultKind::kDropout:
    case FaultKind::kNaN:
      if (!is_sensor(f.channel) && f.channel != Channel::kFrame) {
        return "needs a sensor channel or frame";
      }
      return "";
    case FaultKind::kStuck:
    case FaultKind::kSpike:
    case FaultKind::kBiasDrift:
      return is_sensor(f.channel) ? "" : "needs a sensor channel";
    case FaultKind::kActuatorSaturation:
      if (f.channel != Channel::kActuator) return "needs channel actuator";
      return f.magnitude >= 0.0 ? "" : "magnitude (torque limit) must be >= 0";
    case FaultKind::kActuatorLoss:
      return f.channel == Channel::kActuator ? "" : "needs channel actuator";
    case FaultKind::kDelay:
      if (f.channel != Channel::kFrame) return "needs channel frame";
      return (f.magnitude >= 0.0 && f.magnitude <= 16.0) ? "" : "magnitude must be 0..16 ticks";
  }
  return "unknown kind";
}

double& channel_ref(Sample& s, Channel c) noexcept {
  switch (c) {
    case Channel::kJointAngle:
      return s.angle;
    case Channel::kJointVelocity:
      return s.velocity;
    case Channel::kJointTorque:
      return s.torque;
    case Channel::kCuffForce:
      return s.force;
    case Channel::kHumanAngle:
      return s.human_angle;
    default:
      return s.human_velocity;
  }
}

bool FaultInjector::schedule(const Fault& f) noexcept {
  if (n_ >= kCapacity || !fault_mismatch(f).empty()) return false;
  slots_[n_++] = Slot{f, 0.0, false};
  return true;
}

double FaultInjector::torque_limit(std::uint64_t tick, double nominal) const noexcept {
  double lim = nominal;
  for (std::size_t i = 0; i < n_; ++i) {
    const Fault& f = slots_[i].f;
    if (f.kind == FaultKind::kActuatorSaturation && f.active(tick))
      lim = std::min(lim, f.magnitude);
  }
  return lim;
}

bool FaultInjector::actuator_lost(std::uint64_t tick) const noexcept {
  for (std::size_t i = 0; i < n_; ++i) {
    const Fault& f = slots_[i].f;
    if (f.kind == FaultKind::kActuatorLoss && f.active(tick)) return true;
  }
  return false;
}

int FaultInjector::extra_delay(std::uint64_t tick) const noexcept {
  int d = 0;
  for (std::size_t i = 0; i < n_; ++i) {
    const Fault& f = slots_[i].f;
    if (f.kind == FaultKind::kDelay && f.active(tick)) {
      d = std::max(d, static_cast<int>(std::lround(f.magnitude)));
    }
  }
  return d;
}

void FaultInjector::apply_sensors(std::uint64_t tick, const Sample& last, Sample& s,
                                  std::array<bool, kSensorChannels>& stale) noexcept {
  for (std::size_t i = 0; i < n_; ++i) {
    Slot& slot = slots_[i];
    const Fault& f = slot.f;
    if (!f.active(tick)) continue;
    const bool all = f.channel == Channel::kFrame;
    for (std::size_t c = 0; c < kSensorChannels; ++c) {
      const auto ch = static_cast<Channel>(c);
      if (!all && ch != f.channel) continue;
      double& v = channel_ref(s, ch);
      switch (f.kind) {
        case FaultKind::kDropout: {
          Sample l = last;
          v = channel_ref(l, ch);
        }
          stale[c] = true;
          break;
        case FaultKind::kStuck:
          if (!slot.captured) {
            slot.held = v;
            slot.captured = true;
          }
          v = slot.held;
          break;
        case FaultKind::kNaN:
          v = std::numeric_limits<double>::quiet_NaN();
          break;
        case FaultKind::kSpike:
          v += f.magnitude;
          break;
        case FaultKind::kBiasDrift:
          v += f.magnitude * static_cast<double>(tick - f.start_tick) * 1e-3;
          break;
        default:
          break;
      }
    }
    if (f.kind == FaultKind::kDropout && all) s.t_ns = last.t_ns;
  }
}

std::vector<Fault> load_faults(exo::cfg::Section& root) {
  using exo::cfg::Int;
  using exo::cfg::Num;
  using exo::cfg::Str;
  static constexpr Str kKind{"kind", "dropout", "fault kind",
                             "dropout|stuck|nan|spike|bias_drift|actuator_saturation|"
                             "actuator_loss|delay"};
  static constexpr Str kChan{"channel", "frame", "affected channel",
                             "joint_angle|joint_velocity|joint_torque|cuff_force|human_angle|"
                             "human_velocity|actuator|frame"};
  static constexpr Int kStart{"start_tick", "tick", 0, INT64_MAX / 2, 0, "first faulty tick"};
  static constexpr Int kDur{"duration_ticks", "ticks", 1, INT64_MAX / 2, 1, "fault length"};
  static constexpr Num kMag{
      "magnitude", "channel unit",
      -1e6,        1e6,
      0.0,         "spike size, drift per 1000 ticks, torque limit or delay ticks"};
  std::vector<Fault> out;
  for (auto& s : root.sections("faults")) {
    Fault f;
    parse_fault_kind(s.get(kKind), f.kind);
    parse_channel(s.get(kChan), f.channel);
    f.start_tick = static_cast<std::uint64_t>(s.get(kStart));
    f.duration_ticks = static_cast<std::uint64_t>(s.get(kDur));
    f.magnitude = s.get(kMag);
    const std::string_view why = fault_mismatch(f);
    if (!why.empty())
      s.fail("channel", std::string(why) + " for kind " + std::string(to_string(f.kind)));
    s.finish();
    out.push_back(f);
  }
  if (out.size() > FaultInjector::kCapacity) {
    root.fail("faults", "has more than " + std::to_string(FaultInjector::kCapacity) + " entries");
  }
  return out;
}

}  // namespace exo::sim
