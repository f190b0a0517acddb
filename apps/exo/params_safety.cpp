// Registers config/safety.toml with `exo params`.
#include "exo/core/safety_limits.hpp"
#include "param_registry.hpp"

namespace {
const exo::app::ParamRegistrar reg_safety{"config/safety.toml", [](exo::cfg::Section& root) {
                                            auto s = root.section("safety");
                                            (void)exo::core::load_safety(s);
                                          }};
}  // namespace
