// `exo params`: the SPEX backend's keys (config/spex.toml).
#include "exo/hal/spex_params.hpp"
#include "param_registry.hpp"

static const exo::app::ParamRegistrar reg_spex{
    "config/spex.toml", [](exo::cfg::Section& root) { (void)exo::hal::load_spex(root); }};
