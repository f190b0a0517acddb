// A sim scenario: the plant, human, sensor, integrator and fault tables of a scenario file.
// The strategy code reads the other tables of the same file ([scenario], [protocol], ...), so
// load_sim_scenario() reads and finish()es only its own sub-tables, never the root:
//   [plant] [cuff] [actuator] [human] [sensors] [integrator] [[faults]]
#pragma once

#include <filesystem>
#include <vector>

#include "exo/sim/cvode_integrator.hpp"
#include "exo/sim/faults.hpp"
#include "exo/sim/human.hpp"
#include "exo/sim/plant.hpp"
#include "exo/sim/sensors.hpp"

namespace exo::cfg {
class Section;
}

namespace exo::sim {

struct SimScenario {
  PlantParams plant;
  HumanParams human;
  FourierShape shape = FourierShape::cosine();  // unit shape of the intended motion
  SensorParams sensors;
  IntegratorParams integrator;
  std::vector<Fault> faults;
};

SimScenario load_sim_scenario(exo::cfg::Section& root);
// Convenience for tools/tests: parse a file and load its sim tables (other tables untouched).
SimScenario load_sim_scenario_file(const std::filesystem::path& file);

// Knee-angle samples (rad) of one gait cycle resampled uniformly at n points on [0, 1).
std::vector<double> load_cycle_samples(const std::string& file, const std::string& column,
                                       const std::string& trial, std::size_t n);

}  // namespace exo::sim
