// [protocol] eta: a scenario's own convergence threshold replaces learning.toml's [cost] eta.
#include <gtest/gtest.h>

#include <string>

#include "exo/core/config.hpp"
#include "exo/firmware/firmware_config.hpp"
#include "exo/firmware/strategy_setup.hpp"
#include "exo/strategy/protocol_params.hpp"

namespace {

exo::strategy::ProtocolParams protocol_of(const std::string& text) {
  auto doc = exo::cfg::Document::parse(text, "scenario.toml");
  auto root = doc.root();
  auto pr = root.section("protocol");
  return exo::strategy::load_protocol(pr);
}

TEST(ProtocolEta, ScenarioEtaOverridesTheLearningConfigAndZeroKeepsIt) {
  const auto fc = exo::firmware::load_firmware_config(EXO_CONFIG_DIR);
  const double global = fc.assist.cost.eta;
  ASSERT_GT(global, 0.0);
  const auto keep = protocol_of("[protocol]\nmax_updates = 10\n");
  EXPECT_EQ(keep.eta, 0.0);
  EXPECT_EQ(exo::firmware::learner_config(fc, keep, 1).cost.eta, global);
  const auto own = protocol_of("[protocol]\neta = 0.75\n");
  EXPECT_EQ(own.eta, 0.75);
  const auto lc = exo::firmware::learner_config(fc, own, 1);
  EXPECT_EQ(lc.cost.eta, 0.75);
  EXPECT_EQ(lc.cost.beta1, fc.assist.cost.beta1);  // only η changes
}

TEST(ProtocolEta, OutOfRangeEtaNamesFileLineKeyAndRange) {
  try {
    (void)protocol_of("[protocol]\n\neta = -1.0\n");
    FAIL() << "no error";
  } catch (const exo::cfg::ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("scenario.toml:3"), std::string::npos) << m;
    EXPECT_NE(m.find("eta"), std::string::npos) << m;
    EXPECT_NE(m.find("100"), std::string::npos) << m;  // the allowed range [0, 100]
  }
}

}  // namespace
