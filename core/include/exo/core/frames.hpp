// The firmware's shared vocabulary: what the HAL reads and writes each tick.
// SI units everywhere (rad, rad/s, N·m, N, ns). Conversion to counts/permille happens only at
// the backend edge (hal/spex) or inside the sim's sensor model.
#pragma once

#include <array>
#include <cstdint>

namespace exo {

// Compile-time capacity; the joint set actually used is chosen by config (n_joints <= kMaxJoints).
// SPEX has hip and knee on both legs; the paper's experiment uses one knee.
inline constexpr std::size_t kMaxJoints = 4;

// Per-channel status bits (JointState::status, ForceState::status, SensorFrame::status).
namespace status {
inline constexpr std::uint32_t kOk = 0;
inline constexpr std::uint32_t kStale = 1u << 0;          // no fresh sample this tick
inline constexpr std::uint32_t kInvalid = 1u << 1;        // value not finite / out of sensor range
inline constexpr std::uint32_t kDriveFault = 1u << 2;     // drive reports a fault (CiA 402 / EMCY)
inline constexpr std::uint32_t kDriveDisabled = 1u << 3;  // drive not in operation enabled
inline constexpr std::uint32_t kCommTimeout = 1u << 4;    // heartbeat / PDO timeout
inline constexpr std::uint32_t kBusOff = 1u << 5;         // CAN bus-off / error passive
inline constexpr std::uint32_t kSaturated = 1u << 6;      // actuator at its torque limit
inline constexpr std::uint32_t kEstop = 1u << 7;          // emergency stop input asserted
inline constexpr std::uint32_t kOverrun = 1u << 8;        // executive missed a deadline
// Virtual sensor: computed by the backend from other channels of the same frame (SPEX: θh from
// θe and the cuff force), not an independent measurement. Always set together with kStale, so
// cross-checks between channels (the supervisor's cuff residual) treat it as absent, while the
// strategy, which reads the value regardless of status, uses it as its input.
inline constexpr std::uint32_t kDerived = 1u << 9;
}  // namespace status

struct JointState {
  double angle_rad = 0.0;       // exoskeleton joint angle θe (knee flexion positive)
  double velocity_rad_s = 0.0;  // θ̇e
  double torque_nm = 0.0;       // measured/estimated joint torque (motor side, after gear)
  std::uint32_t status = status::kOk;
  std::int64_t t_ns = 0;  // sample timestamp, same time base as the executive clock
};

struct ForceState {
  double force_n = 0.0;  // cuff interaction force F_int (positive: human pushes toward flexion)
  std::uint32_t status = status::kOk;
  std::int64_t t_ns = 0;
};

// Human-side reference signals. On the real leg these come from a shank IMU (θh, θ̇h); the sim
// fills them from the plant. The cost of eq. (5) and the paper's tracking error need them.
struct HumanState {
  double angle_rad = 0.0;
  double velocity_rad_s = 0.0;
  std::uint32_t status = status::kStale;
  std::int64_t t_ns = 0;
};

struct SensorFrame {
  std::array<JointState, kMaxJoints> joints{};
  std::array<ForceState, kMaxJoints> cuffs{};
  std::array<HumanState, kMaxJoints> human{};
  std::uint32_t n_joints = 1;
  std::uint32_t status = status::kOk;  // frame-level bits (bus, e-stop)
  std::uint64_t tick = 0;
  std::int64_t t_ns = 0;
};

enum class CommandMode : std::uint32_t {
  kDisabled = 0,  // drive off, no torque
  kTorque = 1,    // cyclic synchronous torque
};

struct CommandFrame {
  std::array<double, kMaxJoints> torque_nm{};
  CommandMode mode = CommandMode::kDisabled;
  std::uint32_t n_joints = 1;
  std::uint64_t tick = 0;
};

}  // namespace exo
