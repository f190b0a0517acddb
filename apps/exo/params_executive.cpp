// Registers config/executive.toml with `exo params`.
#include "exo/core/config.hpp"
#include "exo/core/executive.hpp"
#include "param_registry.hpp"

namespace {
const exo::app::ParamRegistrar reg_executive{"config/executive.toml", [](exo::cfg::Section& root) {
                                               (void)exo::core::load_executive(root);
                                             }};
}  // namespace
