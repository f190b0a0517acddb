#include "exo/primitives/rhythmic_dmp.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include "exo/core/alloc_guard.hpp"
#include "exo/core/gait_file.hpp"

namespace {
using exo::primitives::DmpParams;
using exo::primitives::DmpPolicy;
using exo::primitives::RhythmicDmp;
constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kDeg = 180.0 / std::numbers::pi;
const std::string kCsv =
    std::string(EXO_CONFIG_DIR) + "/demos/fukuchi2018/WBDS01_treadmill_knee_flexion.csv";
const char* kTrials[] = {"T01", "T03", "T05", "T08"};

std::vector<double> knee(const char* trial, std::size_t n = 1000) {
  return exo::core::resample_periodic(
      exo::core::load_gait_cycle(kCsv, "knee_flexion_right_deg", trial), n);
}
double interp(const std::vector<double>& y, double phi) {  // periodic linear
  const double x = (phi / kTwoPi - std::floor(phi / kTwoPi)) * static_cast<double>(y.size());
  const auto i = static_cast<std::size_t>(x);
  const double fr = x - static_cast<double>(i);
  return y[i % y.size()] * (1 - fr) + y[(i + 1) % y.size()] * fr;
}

// Integrate the DMP per 1 kHz tick at frequency f (phase from an ideal AFO) for `cycles`
// cycles and return the RMS error against `ref(phi)` over the last cycle.
template <class Ref>
double tick_rms(RhythmicDmp& dmp, double f, int cycles, Ref ref) {
  const double dt = 1e-3, w = kTwoPi * f;
  dmp.reset(dmp.policy().goal, 0.0);
  const auto n = static_cast<long>(std::lround(cycles / f / dt));
  const auto last = static_cast<long>(std::lround(1.0 / f / dt));
  double se = 0.0;
  for (long k = 0; k < n; ++k) {
    const double phi = std::fmod(w * static_cast<double>(k) * dt, kTwoPi);
    const auto s = dmp.step(phi, w);
    if (k >= n - last) se += (s.y - ref(phi)) * (s.y - ref(phi));
  }
  return std::sqrt(se / static_cast<double>(last));
}

TEST(RhythmicDmp, ReproducesRealKneeCyclesBelowOneDegree) {
  RhythmicDmp dmp(DmpParams{});
  for (const char* t : kTrials) {
    const auto y = knee(t);
    dmp.set_policy(dmp.fit(y));
    for (double f : {0.1, 0.5, 1.0}) {
      const double rms = tick_rms(dmp, f, 3, [&](double phi) { return interp(y, phi); }) * kDeg;
      std::printf("%s f=%.1f Hz: RMS %.3f deg\n", t, f, rms);
      EXPECT_LT(rms, 1.0) << t << " at " << f << " Hz";
    }
  }
}

// Frequency invariance: the weights from one fit reproduce the same phase-domain shape at
// other cadences, and the velocity scales with Omega.
TEST(RhythmicDmp, TemporalScalingKeepsShape) {
  RhythmicDmp dmp(DmpParams{});
  const auto y = knee("T05");
  const auto pol = dmp.fit(y);
  std::vector<double> y1(500), v1(500), y2(500), v2(500);
  dmp.rollout(pol, kTwoPi * 0.1, y1, v1);
  dmp.rollout(pol, kTwoPi * 0.8, y2, v2);
  for (std::size_t j = 0; j < 500; ++j) {
    EXPECT_NEAR(y1[j], y2[j], 1e-12);
    EXPECT_NEAR(v2[j], 8.0 * v1[j], 1e-9);
  }
  dmp.set_policy(pol);
  const double rms_slow = tick_rms(dmp, 0.1, 3, [&](double phi) { return interp(y1, phi); });
  const double rms_fast = tick_rms(dmp, 0.8, 3, [&](double phi) { return interp(y1, phi); });
  EXPECT_LT(rms_slow * kDeg, 0.1);
  EXPECT_LT(rms_fast * kDeg, 0.5);  // Euler in phase: error grows with the phase step
}

// Amplitude/offset modulation: y = g' + r (y_demo - g_demo), exact for the linear system.
TEST(RhythmicDmp, AmplitudeAndOffsetModulation) {
  RhythmicDmp dmp(DmpParams{});
  const auto y = knee("T03");
  const auto pol = dmp.fit(y);
  std::vector<double> base(400), mod(400);
  dmp.rollout(pol, 1.0, base, {});
  DmpPolicy p2 = pol;
  p2.amplitude = 1.4;
  p2.goal = pol.goal + 0.1;
  dmp.rollout(p2, 1.0, mod, {});
  for (std::size_t j = 0; j < 400; ++j) {
    EXPECT_NEAR(mod[j], p2.goal + 1.4 * (base[j] - pol.goal), 1e-9);
  }
}

// LWR against an analytic reference: y = g + a sin(phi) gives f_tgt = F sin(phi + d), and the
// von Mises-weighted mean of a sinusoid is the sinusoid at c_i times I1(h)/I0(h)
// (continuous limit; n = 4000 samples make the sum an accurate quadrature).
TEST(RhythmicDmp, LwrMatchesAnalyticForSinusoid) {
  DmpParams p;
  RhythmicDmp dmp(p);
  const double g = 0.4, a = 0.3;
  std::vector<double> y(4000);
  for (std::size_t j = 0; j < y.size(); ++j) {
    y[j] = g + a * std::sin(kTwoPi * static_cast<double>(j) / static_cast<double>(y.size()));
  }
  const auto pol = dmp.fit(y);
  EXPECT_NEAR(pol.goal, g, 1e-6);
  const double h = p.width * static_cast<double>(p.n_basis);
  const double ratio = std::cyl_bessel_i(1.0, h) / std::cyl_bessel_i(0.0, h);
  // f_tgt = -a sin + alpha_z a cos + alpha_z beta_z a sin.
  const double cs = a * (p.alpha_z * p.beta_z - 1.0), cc = a * p.alpha_z;
  for (std::size_t i = 0; i < p.n_basis; ++i) {
    const double c = kTwoPi * static_cast<double>(i) / static_cast<double>(p.n_basis);
    EXPECT_NEAR(pol.w[i], ratio * (cs * std::sin(c) + cc * std::cos(c)), 1e-6) << i;
  }
}

// LWR against numpy (independent FFT derivatives and weighted means).
TEST(RhythmicDmp, LwrMatchesNumpyReference) {
  const char* py = "/usr/bin/python3";
  if (std::system("/usr/bin/python3 -c 'import numpy' > /dev/null 2>&1") != 0) {
    GTEST_SKIP() << "no numpy at " << py;
  }
  DmpParams p;
  RhythmicDmp dmp(p);
  const auto y = knee("T08", 800);
  const std::string dir = ::testing::TempDir();
  {
    std::ofstream f(dir + "/dmp_y.txt");
    f.precision(17);
    for (double v : y) f << v << "\n";
  }
  const std::string script = dir + "/dmp_ref.py";
  std::ofstream(script) << "import numpy as np\n"
                        << "y=np.loadtxt('" << dir << "/dmp_y.txt'); n=len(y); N=" << p.n_basis
                        << "; az=" << p.alpha_z << "; bz=" << p.beta_z << "; h=" << p.width
                        << "*N\n"
                        << "k=np.fft.fftfreq(n, 1.0/n); Y=np.fft.fft(y)\n"
                        << "k1=k.copy();\n"
                        << "if n%2==0: k1[n//2]=0\n"
                        << "d1=np.real(np.fft.ifft(1j*k1*Y)); d2=np.real(np.fft.ifft(-(k**2)*Y))\n"
                        << "g=0.5*(y.min()+y.max()); f=d2-az*(bz*(g-y)-d1)\n"
                        << "phi=2*np.pi*np.arange(n)/n; c=2*np.pi*np.arange(N)/N\n"
                        << "psi=np.exp(h*(np.cos(phi[:,None]-c[None,:])-1))\n"
                        << "w=(psi*f[:,None]).sum(0)/(psi.sum(0)+1e-10)\n"
                        << "np.savetxt('" << dir << "/dmp_w.txt', w, fmt='%.17g')\n";
  ASSERT_EQ(std::system((std::string(py) + " " + script).c_str()), 0);
  std::ifstream in(dir + "/dmp_w.txt");
  const auto pol = dmp.fit(y);
  double wmax = 0.0;
  for (std::size_t i = 0; i < p.n_basis; ++i) wmax = std::max(wmax, std::abs(pol.w[i]));
  for (std::size_t i = 0; i < p.n_basis; ++i) {
    double ref = 0.0;
    ASSERT_TRUE(in >> ref);
    EXPECT_NEAR(pol.w[i], ref, 1e-9 * wmax) << i;
  }
}

TEST(RhythmicDmp, BumplessResetAndNoBackwardsIntegration) {
  RhythmicDmp dmp(DmpParams{});
  dmp.set_policy(dmp.fit(knee("T05")));
  dmp.reset(0.2, 0.5);
  const double w = kTwoPi * 0.5;
  auto s = dmp.step(1.0, w);
  EXPECT_DOUBLE_EQ(s.y, 0.2);
  EXPECT_NEAR(s.yd, 0.5, 1e-12);
  s = dmp.step(1.0 + w * 1e-3, w);
  EXPECT_NEAR(s.y, 0.2 + 0.5e-3, 1e-5);  // continues with the initial velocity
  const auto before = s.y;
  s = dmp.step(0.9, w);  // phase going backwards: no integration
  EXPECT_DOUBLE_EQ(s.y, before);
}

TEST(RhythmicDmp, StepAllocatesNothing) {
  ASSERT_TRUE(exo::alloc_guard::installed());
  RhythmicDmp dmp(DmpParams{});
  dmp.set_policy(dmp.fit(knee("T01")));
  dmp.reset(0.1, 0.0);
  const double w = kTwoPi * 0.3;
  double acc = 0.0;
  exo::alloc_guard::reset();
  exo::alloc_guard::arm();
  for (int k = 0; k < 20000; ++k) {
    acc += dmp.step(std::fmod(w * k * 1e-3, kTwoPi), w).y;
  }
  exo::alloc_guard::disarm();
  EXPECT_EQ(exo::alloc_guard::count(), 0u);
  EXPECT_TRUE(std::isfinite(acc));
}

TEST(DmpParams, ValidatesAndLoadsShippedConfig) {
  DmpParams p;
  p.n_basis = 65;
  EXPECT_THROW(RhythmicDmp{p}, exo::cfg::ConfigError);
  RhythmicDmp dmp(DmpParams{});
  std::vector<double> few(49, 0.0);
  EXPECT_THROW((void)dmp.fit(few), std::invalid_argument);
  auto doc = exo::cfg::Document::load(std::string(EXO_CONFIG_DIR) + "/dmp.toml");
  auto root = doc.root();
  auto s = root.section("dmp", true);
  const auto q = exo::primitives::load_dmp(s);
  root.finish();
  EXPECT_EQ(q.n_basis, 25u);
  EXPECT_DOUBLE_EQ(q.alpha_z, 4.0);
  EXPECT_DOUBLE_EQ(q.beta_z, 1.0);
}

}  // namespace
