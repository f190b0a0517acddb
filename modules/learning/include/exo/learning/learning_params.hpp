// Runtime parameters of the learner (config/learning.toml): [pi2cma], [cost], [latent].
#pragma once

#include <cstdint>
#include <string>

#include "exo/core/config.hpp"
#include "exo/learning/cycle_cost.hpp"
#include "exo/learning/pi2cma.hpp"

namespace exo::learning {

enum class LatentKind { kAutoencoder, kPca, kIdentity };

struct LatentParams {
  LatentKind kind = LatentKind::kAutoencoder;  // search space of PI²-CMA
  std::string model = "models/exo_model.bin";  // relative to the config directory
};

struct Pi2CmaConfig {
  Pi2CmaParams params;
  std::uint64_t seed = 1;
};

Pi2CmaConfig load_pi2cma(exo::cfg::Section& s);  // [pi2cma]
CostParams load_cost(exo::cfg::Section& s);      // [cost]
LatentParams load_latent(exo::cfg::Section& s);  // [latent]

struct LearningParams {
  Pi2CmaConfig pi2cma;
  CostParams cost;
  LatentParams latent;
};
// The whole of config/learning.toml (root with the three sections; unknown keys are errors).
LearningParams load_learning(exo::cfg::Section& root);

}  // namespace exo::learning
