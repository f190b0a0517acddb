// `exo faults --seeds N --out DIR [--scenario S] [--kind K ...] [--state S ...]`: the fault-
// injection campaign of issue 6 in virtual time through the real firmware tick. Writes
// DIR/faults.json (one row per kind x state x seed) and DIR/faults.md; exits 1 when any row
// misses the goal (detected within budget, safe state, no limit exceeded, no NaN at the HAL).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "command.hpp"
#include "exo/firmware/fault_campaign.hpp"

namespace {
int cmd_faults(int argc, char** argv) {
  CLI::App app{"Fault-injection campaign (every fault kind x state x seed, virtual time)",
               "exo faults"};
  exo::firmware::CampaignOptions opt;
  std::string out, scenario, model;
  std::vector<std::string> states;
  bool quiet = false, list = false;
  app.add_option("--seeds", opt.seeds, "seeds per fault kind and state")
      ->check(CLI::Range(1u, 1000u));
  app.add_option("--first-seed", opt.first_seed, "first seed");
  app.add_option("--out", out, "output folder (faults.json, faults.md)");
  app.add_option("--scenario", scenario,
                 "scenario file (default: config/scenarios/exp2_0p2hz.toml)");
  app.add_option("--model", model, "model file (default: config/models/exo_model.bin)");
  app.add_option("--kind", opt.kinds, "only these fault kinds (see --list)");
  app.add_option("--state", states, "only these states")
      ->check(CLI::IsMember({"zero_force_transparent", "zero_force_rollout", "assist", "idle"}));
  app.add_flag("--list", list, "list the fault kinds and exit");
  app.add_flag("--quiet", quiet, "no per-run line on stderr");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  if (list) {
    for (const auto& k : exo::firmware::campaign_kinds()) std::printf("%s\n", k.c_str());
    return 0;
  }
  if (out.empty()) {
    std::fprintf(stderr, "exo faults: --out is required\n");
    return 2;
  }
  for (const auto& s : states) {
    using exo::firmware::CampaignState;
    for (auto c : {CampaignState::kTransparent, CampaignState::kRollout, CampaignState::kAssist,
                   CampaignState::kIdle}) {
      if (s == exo::firmware::to_string(c)) opt.states.push_back(c);
    }
  }
  opt.config_dir = exo::app::config_dir();
  opt.scenario = scenario;
  opt.model = model;
  opt.progress = quiet ? nullptr : stderr;
  exo::firmware::CampaignResult r;
  try {
    r = exo::firmware::run_campaign(opt);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "exo faults: %s\n", e.what());
    return 2;
  }
  std::filesystem::create_directories(out);
  std::ofstream(std::filesystem::path(out) / "faults.json") << exo::firmware::faults_json(r);
  const std::string md = exo::firmware::faults_markdown(r);
  std::ofstream(std::filesystem::path(out) / "faults.md") << md;
  std::cout << md << std::flush;
  return r.failed == 0 ? 0 : 1;
}
}  // namespace
EXO_COMMAND("faults", "fault-injection campaign: kinds x states x seeds -> faults.json, faults.md",
            cmd_faults);
