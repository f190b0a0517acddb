#include "exo/firmware/firmware_task.hpp"

#include "exo/core/alloc_guard.hpp"

namespace exo::firmware {

FirmwareTask::FirmwareTask(exo::hal::Hal& hal, exo::strategy::AssistTick& strategy,
                           TelemetryRing& telemetry, std::uint32_t log_every)
    : hal_(hal),
      strategy_(strategy),
      telemetry_(telemetry),
      log_every_(log_every == 0 ? 1 : log_every) {}

void FirmwareTask::tick(const exo::core::TickContext& ctx) noexcept {
  const exo::hal::HalStatus hs = hal_.read(frame_);
  if (!started_) {
    started_ = true;
    strategy_.start(frame_);
    (void)hal_.enable();
    // Everything from here on runs on the RT thread and must not allocate.
    exo::alloc_guard::reset();
    exo::alloc_guard::arm();
  }
  if (hs == exo::hal::HalStatus::kFault) ++hal_faults_;
  exo::strategy::AssistTick::TickInputs ti;
  ti.tick = ctx.index;
  // The supervisor takes status bits: a HAL-level fault reads as a communication timeout.
  ti.hal_status = (hs == exo::hal::HalStatus::kFault ? status::kCommTimeout : status::kOk) |
                  (ctx.overrun ? status::kOverrun : status::kOk);
  ti.overrun_limit_tripped = ctx.overrun_limit_tripped;
  ti.watchdog_ok = !ctx.watchdog_tripped;
  strategy_.step(frame_, ti, cmd_, rec_);
  (void)hal_.write(cmd_);
  if (ctx.index % log_every_ == 0 && !telemetry_.try_push(rec_)) ++dropped_;
  if (ctx.index == last_tick_) {
    exo::alloc_guard::disarm();
    allocations_ = exo::alloc_guard::count();
  }
}

void FirmwareTask::finish() noexcept {
  exo::alloc_guard::disarm();
  if (allocations_ == 0) allocations_ = exo::alloc_guard::count();
}

}  // namespace exo::firmware
