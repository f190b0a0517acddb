// The two wait-free rings between the RT tick and the learner (one producer, one consumer each).
#pragma once

#include "exo/core/spsc_ring.hpp"
#include "exo/strategy/messages.hpp"

namespace exo::strategy {

struct Channels {
  // Capacity covers one PI²-CMA batch (K ≤ 16) plus a mode change.
  exo::core::SpscRing<PolicyMsg, 32> policies;  // learner -> RT
  // A few cycles of slack: the learner may lag behind in real time without losing a report.
  exo::core::SpscRing<CycleReport, 64> reports;  // RT -> learner
};

}  // namespace exo::strategy
