// The controller-facing hardware abstraction. The firmware sees only this interface: the SPEX
// board backend (hal/spex, SocketCAN + CANopen CiA 402) and the sim backend (sim/SimHal) both
// implement it, so the same tick code cannot tell them apart (ArduPilot AP_HAL / SITL pattern).
//
// RT contract: read() and write() are called once per tick from the RT thread. They must not
// allocate, lock, throw or block; I/O is bounded (non-blocking sockets, fixed frame budgets).
#pragma once

#include <cstdint>
#include <string_view>

#include "exo/core/frames.hpp"

namespace exo::hal {

enum class HalStatus : std::uint32_t {
  kOk = 0,
  kDegraded = 1,  // data delivered but some channel is stale/invalid (see status bits)
  kFault = 2,     // backend fault: caller must go to the safe state
};

class Hal {
 public:
  virtual ~Hal() = default;
  Hal() = default;
  Hal(const Hal&) = delete;
  Hal& operator=(const Hal&) = delete;

  // Non-RT: bring the backend up (open buses, configure drives). Returns false on failure
  // and leaves a reason in last_error().
  virtual bool start() = 0;
  // Fill the frame with the latest samples (RT).
  virtual HalStatus read(SensorFrame& frame) noexcept = 0;
  // Send the command (RT). Torque is applied only while enabled and mode == kTorque.
  virtual HalStatus write(const CommandFrame& cmd) noexcept = 0;
  // Request drive enable (RT-safe, non-blocking; completes over the following ticks).
  virtual HalStatus enable() noexcept = 0;
  // True once every configured drive accepts torque commands (CiA 402 "operation enabled").
  virtual bool enabled() const noexcept = 0;
  // Zero torque and disable the drives (RT-safe, idempotent). Used by the safety supervisor.
  virtual void safe_stop() noexcept = 0;
  // Non-RT: orderly shutdown.
  virtual void stop() = 0;

  virtual std::uint32_t n_joints() const noexcept = 0;
  virtual std::string_view name() const noexcept = 0;
  virtual std::string_view last_error() const noexcept { return {}; }
};

}  // namespace exo::hal
