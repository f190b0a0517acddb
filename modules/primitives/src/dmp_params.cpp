#include <cmath>
#include <string>

#include "exo/primitives/dmp_params.hpp"

namespace exo::primitives {
namespace {
constexpr exo::cfg::Int kNBasis{"n_basis",
                                "-",
                                2,
                                static_cast<std::int64_t>(kMaxBasis),
                                25,
                                "number of von Mises basis functions N",
                                "paper Table II"};
constexpr exo::cfg::Num kAlphaZ{
    "alpha_z", "-", 0.1, 100.0, 4.0, "transformation-system gain alpha_z", "paper Table II"};
constexpr exo::cfg::Num kBetaZ{
    "beta_z",        "-", 0.01,
    100.0,           1.0, "transformation-system gain beta_z (alpha_z/4: critical damping)",
    "paper Table II"};
constexpr exo::cfg::Num kWidth{
    "width",
    "-",
    0.5,
    50.0,
    5.0,
    "von Mises concentration h = width * N (pydmps 1, Gams 2009 2.5; 5 keeps the LWR "
    "reproduction of the knee cycles below 1 deg RMS, docs/dmp.md)",
    "design default (docs/dmp.md)"};
constexpr exo::cfg::Num kDt{"dt_s", "s", 1e-5, 0.1, 0.001, "tick period", "paper (1 kHz loop)"};
}  // namespace

void DmpParams::validate() const {
  auto bad = [](const std::string& m) { throw exo::cfg::ConfigError("dmp: " + m); };
  if (n_basis < 2 || n_basis > kMaxBasis) {
    bad("n_basis = " + std::to_string(n_basis) + " outside [2, " + std::to_string(kMaxBasis) + "]");
  }
  if (!(alpha_z > 0.0)) bad("alpha_z must be > 0");
  if (!(beta_z > 0.0)) bad("beta_z must be > 0");
  if (!(width > 0.0)) bad("width must be > 0");
  if (!(dt_s > 0.0)) bad("dt_s must be > 0");
  // Between two centres psi of the nearest one is exp(-h (1 - cos(pi/N))); keep it far above
  // the e^-40 skip threshold of the per-tick evaluation (and above underflow).
  const double n = static_cast<double>(n_basis);
  if (width * n * (1.0 - std::cos(3.141592653589793 / n)) > 20.0) {
    bad("width too large for n_basis: basis functions no longer overlap");
  }
}

DmpParams load_dmp(exo::cfg::Section& s) {
  DmpParams p;
  p.n_basis = static_cast<std::size_t>(s.get(kNBasis));
  p.alpha_z = s.get(kAlphaZ);
  p.beta_z = s.get(kBetaZ);
  p.width = s.get(kWidth);
  p.dt_s = s.get(kDt);
  s.finish();
  p.validate();
  return p;
}

}  // namespace exo::primitives
