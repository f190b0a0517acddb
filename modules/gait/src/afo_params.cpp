#include <string>

#include "exo/gait/afo_params.hpp"

namespace exo::gait {
namespace {
using exo::cfg::Int;
using exo::cfg::Num;
constexpr Num kDt{"dt_s", "s", 1e-5, 0.1, 0.001, "step period", "paper (1 kHz loop)"};
constexpr Int kH{"n_harmonics",
                 "-",
                 1,
                 static_cast<std::int64_t>(kMaxHarmonics),
                 6,
                 "Fourier harmonics learned (3 in pypi adaptive-oscillator; 6 resolves the knee)",
                 "design default (docs/gait.md)"};
constexpr Num kPhase{"k_phase",
                     "1/rad",
                     0.0,
                     5.0,
                     0.5,
                     "phase coupling nu_phi/omega",
                     "design default, tuned on Fukuchi knee cycles (docs/gait.md)"};
constexpr Num kFreq{"k_freq",
                    "1/rad",
                    0.0,
                    2.0,
                    0.05,
                    "frequency coupling nu_omega/omega^2",
                    "design default, tuned on Fukuchi knee cycles (docs/gait.md)"};
constexpr Num kAmp{"k_amp",
                   "1/rad",
                   0.01,
                   5.0,
                   1.0,
                   "Fourier-coefficient learning rate eta/omega",
                   "design default, tuned on Fukuchi knee cycles (docs/gait.md)"};
constexpr Num kOff{"k_offset",      "1/rad", 0.01, 5.0, 1.0, "offset learning rate / omega",
                   "design default"};
constexpr Num kPer{"k_period",
                   "-",
                   0.0,
                   1.0,
                   1.0,
                   "weight of the measured crossing period in the frequency (0 = pure AFO)",
                   "design default (docs/gait.md)"};
constexpr Num kHyst{"hysteresis",
                    "-",
                    0.01,
                    0.9,
                    0.15,
                    "mid-level crossing hysteresis, fraction of the half range",
                    "design default"};
constexpr Num kAmin{
    "amp_floor_rad", "rad", 1e-3, 1.0, 0.1, "floor of the coupling normalisation |(a1,b1)|",
    "design default"};
constexpr Num kFmin{
    "f_min_hz", "Hz", 0.01, 1.0, 0.05, "frequency clamp (low)", "algorithms.md section 4"};
constexpr Num kFmax{
    "f_max_hz", "Hz", 0.1, 10.0, 2.0, "frequency clamp (high)", "algorithms.md section 4"};
constexpr Num kF0{"f0_hz",
                  "Hz",
                  0.01,
                  10.0,
                  0.15,
                  "initial frequency without a prior",
                  "algorithms.md section 4 (paper gait is slow)"};
constexpr Int kWarm{"warmup_cycles", "-", 0, 10, 1, "cycles with frequency coupling off",
                    "design default"};
constexpr Num kTolF{"lock_tol_f",
                    "-",
                    1e-4,
                    0.5,
                    0.03,
                    "lock: |df/f| between cycles",
                    "design default (issue 8: 2 %)"};
constexpr Num kTolA{"lock_tol_a",
                    "-",
                    1e-4,
                    0.5,
                    0.10,
                    "lock: |dA/A| between cycles",
                    "design default (issue 8: 5 %)"};
constexpr Int kLockN{
    "lock_cycles", "-", 1, 20, 2, "consecutive stable cycles to lock", "algorithms.md section 4"};
}  // namespace

void AfoParams::validate() const {
  auto bad = [](const std::string& m) { throw exo::cfg::ConfigError("afo: " + m); };
  if (!(dt_s > 0.0)) bad("dt_s must be > 0");
  if (n_harmonics < 1 || n_harmonics > kMaxHarmonics) bad("n_harmonics outside [1, 8]");
  if (!(f_min_hz > 0.0) || !(f_max_hz > f_min_hz)) bad("need 0 < f_min_hz < f_max_hz");
  if (f0_hz < f_min_hz || f0_hz > f_max_hz) bad("f0_hz outside [f_min_hz, f_max_hz]");
  if (k_phase < 0.0 || k_freq < 0.0 || !(k_amp > 0.0) || !(k_offset > 0.0)) bad("bad gains");
  if (k_period < 0.0 || k_period > 1.0) bad("k_period outside [0, 1]");
  if (!(amp_floor_rad > 0.0)) bad("amp_floor_rad must be > 0");
  if (!(hysteresis > 0.0 && hysteresis < 1.0)) bad("hysteresis outside (0, 1)");
  // Euler stability of the coefficient LMS: step k_amp*omega*dt*(2H+1) well below 1.
  const double mu =
      k_amp * 2.0 * 3.141592653589793 * f_max_hz * dt_s * static_cast<double>(2 * n_harmonics + 1);
  if (mu > 0.2) bad("k_amp * omega_max * dt * (2H+1) = " + std::to_string(mu) + " > 0.2 (Euler)");
  if (lock_cycles < 1) bad("lock_cycles must be >= 1");
}

AfoParams load_afo(exo::cfg::Section& s) {
  AfoParams p;
  p.dt_s = s.get(kDt);
  p.n_harmonics = static_cast<std::size_t>(s.get(kH));
  p.k_phase = s.get(kPhase);
  p.k_freq = s.get(kFreq);
  p.k_amp = s.get(kAmp);
  p.k_offset = s.get(kOff);
  p.k_period = s.get(kPer);
  p.hysteresis = s.get(kHyst);
  p.amp_floor_rad = s.get(kAmin);
  p.f_min_hz = s.get(kFmin);
  p.f_max_hz = s.get(kFmax);
  p.f0_hz = s.get(kF0);
  p.warmup_cycles = static_cast<std::size_t>(s.get(kWarm));
  p.lock_tol_f = s.get(kTolF);
  p.lock_tol_a = s.get(kTolA);
  p.lock_cycles = static_cast<std::size_t>(s.get(kLockN));
  s.finish();
  p.validate();
  return p;
}

}  // namespace exo::gait
