#include "exo/learning/demo_dataset.hpp"

#include <algorithm>
#include <numeric>

#include "exo/core/gait_file.hpp"
#include "exo/gait/phase_anchor.hpp"

namespace exo::learning {

Dataset build_demo_dataset(const DemoParams& p, const exo::primitives::RhythmicDmp& dmp,
                           const std::filesystem::path& base_dir) {
  const std::filesystem::path file = std::filesystem::path(p.file).is_absolute()
                                         ? std::filesystem::path(p.file)
                                         : base_dir / p.file;
  const auto d = static_cast<Eigen::Index>(dmp.n_basis());
  const std::size_t n = p.trials.size() * p.columns.size() * p.amplitude_scales.size();
  Dataset D;
  D.query.resize(static_cast<Eigen::Index>(n), 2);
  D.theta.resize(static_cast<Eigen::Index>(n), d);
  D.goal.resize(static_cast<Eigen::Index>(n));
  Eigen::Index row = 0;
  for (std::size_t t = 0; t < p.trials.size(); ++t) {
    for (const auto& col : p.columns) {
      const auto cycle = exo::core::load_gait_cycle(file, col, p.trials[t]);
      // Rotate the cycle onto the AFO's phase origin (the fundamental's minimum): the DMP is
      // evaluated at the AFO phase at run time, whatever gait event the recording started at.
      const std::vector<double> y0 = exo::gait::anchor_to_fundamental(
          exo::core::resample_periodic(cycle, p.samples_per_cycle));
      const double mean =
          std::accumulate(y0.begin(), y0.end(), 0.0) / static_cast<double>(y0.size());
      for (double a : p.amplitude_scales) {
        std::vector<double> y(y0.size());
        for (std::size_t i = 0; i < y.size(); ++i) y[i] = mean + a * (y0[i] - mean);
        const auto [mn, mx] = std::minmax_element(y.begin(), y.end());
        const auto pol = dmp.fit(y);
        D.query(row, 0) = 0.5 * (*mx - *mn);
        D.query(row, 1) = p.frequencies_hz[t];
        for (Eigen::Index j = 0; j < d; ++j) D.theta(row, j) = pol.w[static_cast<std::size_t>(j)];
        D.goal(row) = pol.goal;
        D.labels.push_back(cycle.label + " x" + std::to_string(a));
        ++row;
      }
    }
  }
  return D;
}

}  // namespace exo::learning
