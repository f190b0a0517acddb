// Registers config/control.toml with `exo params`.
#include "exo/control/sensitivity_amplification.hpp"
#include "exo/control/tde_cfontsm.hpp"
#include "exo/control/velocity_estimator.hpp"
#include "param_registry.hpp"

namespace {
const exo::app::ParamRegistrar reg_control{"config/control.toml", [](exo::cfg::Section& root) {
                                             auto tde = root.section("tde_cfontsm");
                                             (void)exo::control::load_tde_cfontsm(tde);
                                             auto sac = root.section("sac");
                                             (void)exo::control::load_sac(sac);
                                             auto vel = root.section("velocity_filter");
                                             (void)exo::control::load_velocity_filter(vel);
                                           }};
}  // namespace
