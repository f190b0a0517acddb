#include "exo/sim/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "exo/core/config.hpp"
#if __has_include("exo/core/gait_file.hpp")
#include "exo/core/gait_file.hpp"
#define EXO_SIM_HAVE_GAIT_FILE 1
#else
#include <fstream>
#include <sstream>
#endif

namespace exo::sim {

namespace {
struct Cycle {
  std::vector<double> pct;
  std::vector<double> angle_rad;
};

#ifdef EXO_SIM_HAVE_GAIT_FILE
Cycle read_cycle(const std::string& file, const std::string& column, const std::string& trial) {
  const auto c = exo::core::load_gait_cycle(file, column, trial);
  Cycle out;
  out.pct.assign(c.pct.begin(), c.pct.end());
  out.angle_rad.assign(c.angle_rad.begin(), c.angle_rad.end());
  return out;
}
#else
// Minimal reader used until core's gait_file lands: tab/comma separated, header row, first
// column percent of cycle, `column` in degrees; for long CSVs a `trial` column filter.
Cycle read_cycle(const std::string& file, const std::string& column, const std::string& trial) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file + ": cannot open gait file");
  std::string line;
  std::getline(in, line);
  const char sep = line.find('\t') != std::string::npos ? '\t' : ',';
  auto split = [sep](const std::string& l) {
    std::vector<std::string> v;
    std::stringstream ss(l);
    std::string tok;
    while (std::getline(ss, tok, sep)) {
      while (!tok.empty() && (tok.back() == '\r' || tok.back() == ' ')) tok.pop_back();
      v.push_back(tok);
    }
    return v;
  };
  const auto head = split(line);
  auto idx = [&](const std::string& name) -> long {
    auto it = std::find(head.begin(), head.end(), name);
    return it == head.end() ? -1 : static_cast<long>(it - head.begin());
  };
  const long ci = idx(column);
  if (ci < 0) throw std::runtime_error(file + ": no column '" + column + "'");
  long pi = idx("Time");
  if (pi < 0) pi = idx("gait_cycle_pct");
  if (pi < 0) pi = 0;
  const long ti = idx("trial");
  Cycle c;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const auto f = split(line);
    if (!trial.empty() && ti >= 0 && f.at(static_cast<std::size_t>(ti)) != trial) continue;
    c.pct.push_back(std::stod(f.at(static_cast<std::size_t>(pi))));
    c.angle_rad.push_back(std::stod(f.at(static_cast<std::size_t>(ci))) * 0.017453292519943295);
  }
  return c;
}
#endif
}  // namespace

std::vector<double> load_cycle_samples(const std::string& file, const std::string& column,
                                       const std::string& trial, std::size_t n) {
  const Cycle c = read_cycle(file, column, trial);
  if (c.pct.size() < 8) throw std::runtime_error(file + ": fewer than 8 samples in the cycle");
  const double p0 = c.pct.front();
  const double span = c.pct.back() - p0;
  if (!(span > 0.0)) throw std::runtime_error(file + ": cycle percent does not increase");
  // If the last row closes the cycle (100 % == 0 %), it is the period; otherwise extend by one
  // mean spacing.
  const bool closed = std::abs(span - 100.0) < 1e-9;
  const double period =
      closed ? span
             : span * static_cast<double>(c.pct.size()) / static_cast<double>(c.pct.size() - 1);
  const std::size_t m = closed ? c.pct.size() - 1 : c.pct.size();
  std::vector<double> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double x = p0 + period * static_cast<double>(i) / static_cast<double>(n);
    // Periodic linear interpolation over the m distinct samples.
    std::size_t j = 0;
    while (j + 1 < m && c.pct[j + 1] <= x) ++j;
    const double xa = c.pct[j];
    const double xb = (j + 1 < m) ? c.pct[j + 1] : p0 + period;
    const double ya = c.angle_rad[j];
    const double yb = (j + 1 < m) ? c.angle_rad[j + 1] : c.angle_rad[0];
    out[i] = ya + (yb - ya) * (x - xa) / (xb - xa);
  }
  return out;
}

SimScenario load_sim_scenario(exo::cfg::Section& root) {
  SimScenario sc;
  auto plant = root.section("plant");
  auto cuff = root.section("cuff");
  auto act = root.section("actuator");
  sc.plant = load_plant_params(plant, cuff, act);
  auto human = root.section("human");
  sc.human = load_human_params(human);
  if (sc.human.motion == "file") {
    try {
      const auto samples = load_cycle_samples(sc.human.file, sc.human.column, sc.human.trial, 200);
      sc.shape = FourierShape::fit(samples, sc.human.harmonics);
    } catch (const exo::cfg::ConfigError&) {
      throw;
    } catch (const std::exception& e) {
      human.fail("file", std::string("could not be used: ") + e.what());
    }
  }
  auto sens = root.section("sensors");
  sc.sensors = load_sensor_params(sens);
  auto integ = root.section("integrator");
  sc.integrator = load_integrator_params(integ);
  sc.faults = load_faults(root);
  return sc;
}

SimScenario load_sim_scenario_file(const std::filesystem::path& file) {
  auto doc = exo::cfg::Document::load(file);
  auto root = doc.root();
  return load_sim_scenario(root);
}

}  // namespace exo::sim
