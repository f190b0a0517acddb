// The one declaration of every thread the controller runs: name, rate, priority, CPU, budget.
//
// Kept in one constexpr table (ArduPilot scheduler_tasks[], PX4 wq_configurations) so rates and
// priorities are not scattered over the code. config/executive.toml may override the values
// ([tasks.<name>]); the table below provides the defaults and the names.
//
// Priorities are SCHED_FIFO priorities (1..99); 0 means SCHED_OTHER. cpu -1 means "no pinning".
// budget_us is the compute budget of one activation; a tick that runs longer is a budget breach
// (counted and reported, not an overrun unless it also misses the next deadline).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace exo::core {

struct TaskSpec {
  std::string_view name;
  double rate_hz;          // 0 = event driven
  int priority;            // SCHED_FIFO 1..99, 0 = SCHED_OTHER
  int cpu;                 // -1 = any
  std::int64_t budget_us;  // 0 = no budget
  std::string_view role;
};

enum class TaskId : std::size_t { rt_control = 0, watchdog, background, telemetry, count };

inline constexpr std::size_t kTaskCount = static_cast<std::size_t>(TaskId::count);
using TaskTable = std::array<TaskSpec, kTaskCount>;

// clang-format off
inline constexpr TaskTable kDefaultTasks{{
  // name          rate Hz  prio  cpu  budget µs  role
  {"rt_control",   1000.0,   80,   1,   300, "control tick: HAL read, gait, DMP, controller, safety, HAL write"},
  {"watchdog",       50.0,   90,  -1,     0, "checks the RT heartbeat; above rt_control so a spinning tick cannot starve it"},
  {"background",      0.0,    0,  -1,     0, "learner: runs once per gait cycle when pending (may allocate)"},
  {"telemetry",     100.0,    0,  -1,     0, "drains the telemetry ring into CSV"},
}};
// clang-format on

constexpr const TaskSpec& task(const TaskTable& t, TaskId id) noexcept {
  return t[static_cast<std::size_t>(id)];
}

static_assert(kDefaultTasks[0].name == "rt_control" && kDefaultTasks[1].name == "watchdog" &&
                  kDefaultTasks[2].name == "background" && kDefaultTasks[3].name == "telemetry",
              "kDefaultTasks order must match TaskId");
static_assert(kDefaultTasks[1].priority > kDefaultTasks[0].priority,
              "the watchdog must preempt the RT task it watches");

}  // namespace exo::core
