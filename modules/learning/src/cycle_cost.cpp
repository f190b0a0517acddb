#include "exo/learning/cycle_cost.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace exo::learning {

void CostParams::validate() const {
  if (!(beta1 >= 0.0) || !(beta2 >= 0.0) || !(beta3 >= 0.0))
    throw std::invalid_argument("cost: β1, β2, β3 must be >= 0");
  if (bins < 1 || bins > kMaxCostBins)
    throw std::invalid_argument("cost: bins must be 1.." + std::to_string(kMaxCostBins));
  if (!(dt_s > 0.0)) throw std::invalid_argument("cost: dt must be > 0");
}

CycleCost::CycleCost(const CostParams& p) : p_(p) { p_.validate(); }

void CycleCost::reset() noexcept {
  bins_.fill(0.0);
  ticks_ = 0;
  rejected_ = 0;
}

void CycleCost::add(double phase01, double th_h, double th_e, double thd_h, double thd_e,
                    double f_int) noexcept {
  const double r = rate(th_h, th_e, thd_h, thd_e, f_int);
  if (!std::isfinite(r) || !std::isfinite(phase01)) {
    ++rejected_;
    return;
  }
  double ph = phase01 - std::floor(phase01);
  if (ph >= 1.0) ph = 0.0;  // floor rounding at -tiny values
  auto b = static_cast<std::size_t>(ph * static_cast<double>(p_.bins));
  if (b >= p_.bins) b = p_.bins - 1;
  bins_[b] += r * p_.dt_s;
  ++ticks_;
}

double CycleCost::total() const noexcept {
  double s = 0.0;
  for (std::size_t i = 0; i < p_.bins; ++i) s += bins_[i];
  return s;
}

}  // namespace exo::learning
