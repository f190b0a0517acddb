// Start-up-time loader for demonstrated gait cycles (knee angle over one stride).
//
// Two formats are accepted, detected from the header row:
//  * Fukuchi et al. (2018) `*ang.txt`: tab-separated, header `Time <channels...>`, Time is percent
//    of the gait cycle (0..100), angles in degrees. The column is selected by name, e.g.
//    "RKneeAngleZ" (right knee flexion, flexion positive; see docs/gait.md).
//  * CSV (long format) with a header holding `gait_cycle_pct` and the named column. The unit is
//    taken from the column suffix (`_deg` or `_rad`). If `trial` is given, rows are filtered on
//    the `trial` column; a file with several trials and no filter is rejected.
// Angles are returned in radians. Errors throw exo::cfg::ConfigError naming the file and column.
// Not for the RT path: allocates and throws.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace exo::core {

struct GaitCycle {
  std::vector<double> pct;        // percent of the gait cycle, strictly increasing, in [0, 100]
  std::vector<double> angle_rad;  // joint angle at pct[i]
  std::string label;              // "<file name>:<column>[:<trial>]"
};

GaitCycle load_gait_cycle(const std::filesystem::path& file, const std::string& column,
                          const std::string& trial = "");

// n samples uniform in phase u_j = j/n, j = 0..n-1 (u in [0, 1) = pct/100), by a periodic cubic
// spline through the samples with pct < 100 (a sample at 100 % duplicates 0 % and is dropped).
std::vector<double> resample_periodic(const GaitCycle& cycle, std::size_t n);

}  // namespace exo::core
