// Fault injection for tests and fault campaigns, applied inside SimHal to the frame it delivers
// (sensor faults) or to the torque it applies (actuator faults). Faults are raw, as real
// hardware produces them: only a dropout (no fresh sample) and a non-finite value are flagged
// by the HAL (kStale / kInvalid), as a real backend would; stuck, spike and drift are silent,
// so detecting them is the supervisor's job.
//
//   FaultInjector f;
//   f.schedule(Fault{FaultKind::kStuck, Channel::kCuffForce, 5000, 200, 0.0});
//
// Tick k is the k-th read() of the SimHal (0-based). Capacity is fixed; schedule() is init-time.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>
#include <vector>

#include "exo/sim/sensors.hpp"

namespace exo::cfg {
class Section;
}

namespace exo::sim {

enum class FaultKind : std::uint8_t {
  kDropout,             // sensor: no fresh sample, last value repeated, kStale
  kStuck,               // sensor: frozen at the value delivered at start_tick (silent)
  kNaN,                 // sensor: NaN (flagged kInvalid)
  kSpike,               // sensor: + magnitude while active (silent; use duration 1 for a spike)
  kBiasDrift,           // sensor: + magnitude·(tick − start)·1e-3 (magnitude per 1000 ticks)
  kActuatorSaturation,  // actuator: torque limit reduced to magnitude (N·m), kSaturated
  kActuatorLoss,        // actuator: no torque at all (drive fault), kDriveFault
  kDelay,               // frame: samples delivered magnitude ticks later than normal
};

enum class Channel : std::uint8_t {
  kJointAngle,
  kJointVelocity,
  kJointTorque,
  kCuffForce,
  kHumanAngle,
  kHumanVelocity,
  kActuator,
  kFrame,  // every sensor channel (dropout, NaN) or the frame timing (delay)
};
inline constexpr std::size_t kSensorChannels = 6;

struct Fault {
  FaultKind kind = FaultKind::kDropout;
  Channel channel = Channel::kFrame;
  std::uint64_t start_tick = 0;
  std::uint64_t duration_ticks = 1;
  double magnitude = 0.0;
  bool active(std::uint64_t tick) const noexcept {
    return tick >= start_tick && tick - start_tick < duration_ticks;
  }
};

// Parsing helpers for config and CLIs; return false on an unknown name.
bool parse_fault_kind(std::string_view s, FaultKind& out);
bool parse_channel(std::string_view s, Channel& out);
std::string_view to_string(FaultKind k);
std::string_view to_string(Channel c);
// Why a kind/channel pair is invalid ("" if valid).
std::string_view fault_mismatch(const Fault& f);

// Reads [[faults]] entries (kind, channel, start_tick, duration_ticks, magnitude).
std::vector<Fault> load_faults(exo::cfg::Section& root);

class FaultInjector {
 public:
  static constexpr std::size_t kCapacity = 32;
  // Init-time. False if full or the kind/channel pair is invalid.
  bool schedule(const Fault& f) noexcept;
  void clear() noexcept { n_ = 0; }
  std::size_t size() const noexcept { return n_; }

  // RT: applied by SimHal each tick.
  double torque_limit(std::uint64_t tick, double nominal) const noexcept;
  bool actuator_lost(std::uint64_t tick) const noexcept;
  int extra_delay(std::uint64_t tick) const noexcept;
  // Applies sensor faults to `s` (the sample about to be delivered); `last` is the previously
  // delivered sample (dropout repeats it); sets kStale per channel in `stale`.
  void apply_sensors(std::uint64_t tick, const Sample& last, Sample& s,
                     std::array<bool, kSensorChannels>& stale) noexcept;

 private:
  struct Slot {
    Fault f;
    double held = 0.0;
    bool captured = false;
  };
  std::array<Slot, kCapacity> slots_{};
  std::size_t n_ = 0;
};

// Channel value access (for the fault code and tests).
double& channel_ref(Sample& s, Channel c) noexcept;

}  // namespace exo::sim
