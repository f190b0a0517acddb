// `exo ablation --scenario S --seeds N --out DIR`: the paper's claim tested on our plant.
// PI²-CMA in the AE latent space vs the full DMP weight space vs a PCA latent space of the same
// size vs no learning (GPR estimate only) vs the model-based SAC baseline, over N seeds.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

#include "command.hpp"
#include "exo/firmware/json_escape.hpp"
#include "exo/firmware/sim_run.hpp"

namespace {
struct Variant {
  const char* name;
  const char* space;
  const char* law;
};
constexpr Variant kVariants[] = {
    {"AE latent (paper)", "autoencoder", "tde_cfontsm"},
    {"PCA latent", "pca", "tde_cfontsm"},
    {"full DMP weights", "full", "tde_cfontsm"},
    {"no learning (GPR only)", "none", "tde_cfontsm"},
    {"SAC (model-based)", "none", "sac"},
};

struct Stat {
  double mean = 0.0, sd = 0.0;
};
Stat stat(const std::vector<double>& v) {
  Stat s;
  if (v.empty()) return s;
  s.mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  double ss = 0.0;
  for (double x : v) ss += (x - s.mean) * (x - s.mean);
  s.sd = v.size() > 1 ? std::sqrt(ss / static_cast<double>(v.size() - 1)) : 0.0;
  return s;
}

int cmd_ablation(int argc, char** argv) {
  CLI::App app{"Ablation: search spaces and the SAC baseline over several seeds", "exo ablation"};
  std::string scenario, out;
  std::uint64_t seeds = 10;
  double duration = 0.0;
  app.add_option("--scenario", scenario, "scenario file")->required();
  app.add_option("--seeds", seeds, "number of seeds (1..N)");
  app.add_option("--out", out, "output folder")->required();
  app.add_option("--duration", duration, "simulated seconds per run (default: the scenario's)");
  std::vector<std::string> overrides;
  app.add_option("--set", overrides,
                 "override a scenario key, section.key=value in TOML syntax (repeatable)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  std::filesystem::create_directories(out);
  std::ofstream js(std::filesystem::path(out) / "ablation.json");
  js << "{\n  \"scenario\": \"" << exo::firmware::json_escape(scenario)
     << "\",\n  \"overrides\": [";
  for (std::size_t i = 0; i < overrides.size(); ++i) {
    js << (i > 0 ? ", " : "") << '"' << exo::firmware::json_escape(overrides[i]) << '"';
  }
  js << "],\n  \"seeds\": " << seeds << ",\n  \"variants\": [\n";
  std::ofstream md(std::filesystem::path(out) / "ablation.md");
  md << "| variant | converged | cycles to converge | RMS θh−θe [deg] | RMS F_int [N] | "
        "max abs F_int [N] | rollouts refused by screening / run | rollouts over force bound / "
        "run |\n"
        "|---|---|---|---|---|---|---|---|\n";
  std::ofstream csv(std::filesystem::path(out) / "ablation.csv");
  csv << "variant,seed,converged,cycles_to_converge,rms_tracking_deg,rms_force_n,max_force_n,"
         "rejected,unsafe\n";
  bool first = true;
  for (const auto& v : kVariants) {
    std::vector<double> cyc, rms, frc, mx, rej, uns;
    std::size_t conv = 0;
    for (std::uint64_t s = 1; s <= seeds; ++s) {
      exo::firmware::SimRunOptions opt;
      opt.scenario = scenario;
      opt.config_dir = exo::app::config_dir();
      opt.seed = s;
      opt.overrides = overrides;
      if (duration > 0.0) opt.duration_s = duration;
      opt.search_space = v.space;
      opt.assist_law = v.law;
      opt.progress = false;
      opt.plots = false;
      std::fprintf(stderr, "\r%-24s seed %3llu/%llu", v.name, static_cast<unsigned long long>(s),
                   static_cast<unsigned long long>(seeds));
      const auto r = exo::firmware::run_sim(opt);
      // Tracking and force are measured over the ASSIST cycles after convergence, so they
      // exist only for converged runs (a non-converged run would enter as a 0 and flatter it).
      if (r.fig.converged) {
        ++conv;
        cyc.push_back(static_cast<double>(r.fig.cycles_to_converge));
        rms.push_back(r.fig.rms_tracking_deg);
        frc.push_back(r.fig.rms_force_n);
        mx.push_back(r.fig.max_abs_force_after_convergence_n);
      }
      rej.push_back(r.fig.learner.rollouts_rejected);
      uns.push_back(r.fig.learner.rollouts_unsafe_run);
      csv << v.name << ',' << s << ',' << r.fig.converged << ',' << r.fig.cycles_to_converge << ','
          << r.fig.rms_tracking_deg << ',' << r.fig.rms_force_n << ','
          << r.fig.max_abs_force_after_convergence_n << ',' << r.fig.learner.rollouts_rejected
          << ',' << r.fig.learner.rollouts_unsafe_run << '\n';
    }
    const Stat c = stat(cyc), t = stat(rms), f = stat(frc), m = stat(mx), j = stat(rej),
               u = stat(uns);
    md.precision(3);
    const auto pm = [&](const Stat& x) {
      std::ostringstream o;
      if (conv == 0) {
        o << "—";
      } else {
        o << x.mean << " ± " << x.sd;
      }
      return o.str();
    };
    md << "| " << v.name << " | " << conv << "/" << seeds << " | " << pm(c) << " | " << pm(t)
       << " | " << pm(f) << " | " << pm(m) << " | " << j.mean << " | " << u.mean << " |\n";
    js << (first ? "" : ",\n") << "    {\"name\": \"" << v.name << "\", \"space\": \"" << v.space
       << "\", \"law\": \"" << v.law << "\", \"converged\": " << conv
       << ", \"cycles_to_converge_mean\": " << c.mean << ", \"cycles_to_converge_sd\": " << c.sd
       << ", \"rms_tracking_deg_mean\": " << t.mean << ", \"rms_tracking_deg_sd\": " << t.sd
       << ", \"rms_force_n_mean\": " << f.mean << ", \"rms_force_n_sd\": " << f.sd
       << ", \"max_abs_force_n_mean\": " << m.mean << ", \"rollouts_rejected_mean\": " << j.mean
       << ", \"rollouts_over_force_bound_mean\": " << u.mean << "}";
    first = false;
  }
  js << "\n  ]\n}\n";
  std::fprintf(stderr, "\n");
  md << "\nMean ± sd over the converged seeds (tracking and force over the ASSIST cycles after "
        "convergence; — when no seed converged). Scenario "
     << scenario << ", " << seeds << " seeds";
  for (const auto& o : overrides) md << ", --set " << o;
  md << ".\n";
  md.close();
  csv.close();
  std::string cmd = "/usr/bin/python3 '";  // appended: see sim_outputs.cpp (GCC 12 false positive)
  cmd += EXO_SOURCE_DIR_STR;
  cmd += "/apps/plots/plot_ablation.py' '";
  cmd += out;
  cmd += "'";
  if (std::system(cmd.c_str()) != 0) std::fprintf(stderr, "warning: ablation plot failed\n");
  std::ifstream in(std::filesystem::path(out) / "ablation.md");
  std::printf("%s", std::string(std::istreambuf_iterator<char>(in), {}).c_str());
  return 0;
}
}  // namespace
EXO_COMMAND("ablation", "compare search spaces and the SAC baseline over seeds", cmd_ablation);
