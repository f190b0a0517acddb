// The shipped config files load and validate; unknown keys and bad values are refused.
#include <gtest/gtest.h>

#include "exo/learning/learning_params.hpp"
#include "exo/learning/train_params.hpp"

namespace el = exo::learning;

TEST(LearningParams, ShippedFilesLoad) {
  auto d = exo::cfg::Document::load(std::string(EXO_CONFIG_DIR) + "/learning.toml");
  auto r = d.root();
  const auto p = el::load_learning(r);
  EXPECT_EQ(p.pi2cma.params.rollouts, 5u);
  EXPECT_EQ(p.cost.bins, 20u);
  EXPECT_EQ(p.latent.kind, el::LatentKind::kAutoencoder);
  auto t = exo::cfg::Document::load(std::string(EXO_CONFIG_DIR) + "/train.toml");
  auto tr = t.root();
  const auto tp = el::load_train(tr);
  EXPECT_EQ(tp.demos.trials.size(), 4u);
  EXPECT_EQ(tp.autoencoder.latent, 4u);
  EXPECT_EQ(tp.autoencoder.hidden, (std::vector<std::size_t>{20, 15, 10}));
}

TEST(LearningParams, RefusesUnknownKeysAndBadValues) {
  auto d = exo::cfg::Document::parse("[pi2cma]\nrolouts = 5\n", "x.toml");
  auto r = d.root();
  EXPECT_THROW(el::load_learning(r), exo::cfg::ConfigError);
  auto d2 = exo::cfg::Document::parse("[pi2cma]\nrollouts = 4\nreuse = 4\n", "y.toml");
  auto r2 = d2.root();
  EXPECT_THROW(el::load_learning(r2), exo::cfg::ConfigError);
  auto d3 = exo::cfg::Document::parse("[demos]\ntrials = \"T01,T03\"\n", "z.toml");
  auto r3 = d3.root();
  EXPECT_THROW(el::load_train(r3), exo::cfg::ConfigError);  // 4 frequencies for 2 trials
}
