// Registers config/train.toml and config/learning.toml ([pi2cma], [cost], [latent]) with
// `exo params`.
#include "exo/learning/learning_params.hpp"
#include "exo/learning/train_params.hpp"
#include "param_registry.hpp"

namespace {
const exo::app::ParamRegistrar reg_train{
    "config/train.toml", [](exo::cfg::Section& root) { (void)exo::learning::load_train(root); }};
const exo::app::ParamRegistrar reg_learning{"config/learning.toml", [](exo::cfg::Section& root) {
                                              (void)exo::learning::load_learning(root);
                                            }};
}  // namespace
