// `exo params`: the sim tables of a scenario file ([plant] [cuff] [actuator] [human] [sensors]
// [integrator] [[faults]]). Sim-only: the board build has no exo_sim.
#ifdef EXO_HAVE_SIM
#include "exo/sim/scenario.hpp"
#include "param_registry.hpp"

namespace {
const exo::app::ParamRegistrar reg_sim{
    "config/scenarios/*.toml (sim tables)",
    [](exo::cfg::Section& root) { (void)exo::sim::load_sim_scenario(root); }};
}  // namespace
#endif
