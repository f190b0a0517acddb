#include "exo/core/gait_file.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include "exo/core/config.hpp"

namespace exo::core {
namespace {

[[noreturn]] void fail(const std::filesystem::path& file, const std::string& column,
                       const std::string& msg) {
  throw exo::cfg::ConfigError(file.string() + ": column '" + column + "': " + msg);
}

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, sep)) {
    while (!cell.empty() && (cell.back() == '\r' || cell.back() == ' ')) cell.pop_back();
    while (!cell.empty() && cell.front() == ' ') cell.erase(cell.begin());
    out.push_back(cell);
  }
  if (!line.empty() && line.back() == sep) out.emplace_back();
  return out;
}

bool parse_double(const std::string& s, double& v) {
  if (s.empty()) return false;
  std::size_t used = 0;
  try {
    v = std::stod(s, &used);
  } catch (const std::exception&) {
    return false;
  }
  return used == s.size() && std::isfinite(v);
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::ptrdiff_t index_of(const std::vector<std::string>& header, const std::string& name) {
  auto it = std::find(header.begin(), header.end(), name);
  return it == header.end() ? -1 : it - header.begin();
}

}  // namespace

GaitCycle load_gait_cycle(const std::filesystem::path& file, const std::string& column,
                          const std::string& trial) {
  std::ifstream in(file);
  if (!in) fail(file, column, "cannot open file");
  std::string line;
  if (!std::getline(in, line)) fail(file, column, "file is empty");

  const bool fukuchi = line.rfind("Time\t", 0) == 0;
  const char sep = fukuchi ? '\t' : ',';
  const auto header = split(line, sep);
  const std::ptrdiff_t ipct = index_of(header, fukuchi ? "Time" : "gait_cycle_pct");
  if (ipct < 0) {
    fail(file, column,
         "unknown format: expected a tab-separated header starting with 'Time' (Fukuchi "
         "*ang.txt) or a CSV header with 'gait_cycle_pct'");
  }
  const std::ptrdiff_t icol = index_of(header, column);
  if (icol < 0) fail(file, column, "no such column in the header");
  double scale = std::numbers::pi / 180.0;  // Fukuchi angles are degrees
  if (!fukuchi) {
    if (ends_with(column, "_deg")) {
      scale = std::numbers::pi / 180.0;
    } else if (ends_with(column, "_rad")) {
      scale = 1.0;
    } else {
      fail(file, column, "unit unknown: CSV angle columns must end in '_deg' or '_rad'");
    }
  }
  const std::ptrdiff_t itrial = fukuchi ? -1 : index_of(header, "trial");
  if (!trial.empty() && itrial < 0)
    fail(file, column, "trial '" + trial + "' given but file has no 'trial' column");

  GaitCycle c;
  c.label = file.filename().string() + ":" + column + (trial.empty() ? "" : ":" + trial);
  std::string first_trial;
  std::size_t lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty() || line == "\r") continue;
    const auto cells = split(line, sep);
    const auto need = static_cast<std::size_t>(std::max({ipct, icol, itrial})) + 1;
    if (cells.size() < need) {
      fail(file, column, "line " + std::to_string(lineno) + ": too few fields");
    }
    if (itrial >= 0) {
      const std::string& t = cells[static_cast<std::size_t>(itrial)];
      if (!trial.empty()) {
        if (t != trial) continue;
      } else if (first_trial.empty()) {
        first_trial = t;
      } else if (t != first_trial) {
        fail(file, column,
             "file holds several trials ('" + first_trial + "', '" + t + "', ...); pass a trial");
      }
    }
    double p = 0.0;
    double v = 0.0;
    if (!parse_double(cells[static_cast<std::size_t>(ipct)], p) ||
        !parse_double(cells[static_cast<std::size_t>(icol)], v)) {
      fail(file, column, "line " + std::to_string(lineno) + ": not a finite number");
    }
    if (p < 0.0 || p > 100.0) {
      fail(file, column,
           "line " + std::to_string(lineno) + ": gait-cycle percent outside [0, 100]");
    }
    if (!c.pct.empty() && p <= c.pct.back()) {
      fail(file, column, "line " + std::to_string(lineno) + ": gait-cycle percent not increasing");
    }
    c.pct.push_back(p);
    c.angle_rad.push_back(v * scale);
  }
  if (c.pct.size() < 4) {
    fail(file, column,
         "only " + std::to_string(c.pct.size()) + " samples" +
             (trial.empty() ? "" : " for trial '" + trial + "'") + " (need at least 4)");
  }
  return c;
}

std::vector<double> resample_periodic(const GaitCycle& cycle, std::size_t n) {
  // Knots with pct < 100, period 1 in u = pct/100.
  std::vector<double> x;
  std::vector<double> y;
  for (std::size_t i = 0; i < cycle.pct.size() && i < cycle.angle_rad.size(); ++i) {
    if (cycle.pct[i] < 100.0) {
      x.push_back(cycle.pct[i] / 100.0);
      y.push_back(cycle.angle_rad[i]);
    }
  }
  const std::size_t m = x.size();
  if (m < 3) throw exo::cfg::ConfigError(cycle.label + ": fewer than 3 samples to resample");
  if (n == 0) return {};
  auto h = [&](std::size_t i) {  // interval i -> i+1 (wrapping)
    return i + 1 < m ? x[i + 1] - x[i] : x[0] + 1.0 - x[m - 1];
  };
  // Periodic cubic spline: second derivatives M_i from the cyclic tridiagonal system
  //   h_{i-1} M_{i-1} + 2 (h_{i-1} + h_i) M_i + h_i M_{i+1} = 6 (d_i - d_{i-1}),
  // solved by Sherman-Morrison on top of the Thomas algorithm.
  std::vector<double> a(m), b(m), c(m), r(m);
  for (std::size_t i = 0; i < m; ++i) {
    const std::size_t im = (i + m - 1) % m;
    const std::size_t ip = (i + 1) % m;
    const double hm = h(im);
    const double hi = h(i);
    a[i] = hm;
    b[i] = 2.0 * (hm + hi);
    c[i] = hi;
    r[i] = 6.0 * ((y[ip] - y[i]) / hi - (y[i] - y[im]) / hm);
  }
  auto thomas = [m](std::vector<double> aa, std::vector<double> bb, std::vector<double> cc,
                    std::vector<double> dd) {
    for (std::size_t i = 1; i < m; ++i) {
      const double w = aa[i] / bb[i - 1];
      bb[i] -= w * cc[i - 1];
      dd[i] -= w * dd[i - 1];
    }
    std::vector<double> s(m);
    s[m - 1] = dd[m - 1] / bb[m - 1];
    for (std::size_t i = m - 1; i-- > 0;) s[i] = (dd[i] - cc[i] * s[i + 1]) / bb[i];
    return s;
  };
  const double gamma = -b[0];
  const double alpha = a[0];     // corner element (0, m-1)
  const double beta = c[m - 1];  // corner element (m-1, 0)
  std::vector<double> bb = b;
  bb[0] -= gamma;
  bb[m - 1] -= alpha * beta / gamma;
  std::vector<double> u(m, 0.0);
  u[0] = gamma;
  u[m - 1] = beta;
  const auto ysol = thomas(a, bb, c, r);
  const auto zsol = thomas(a, bb, c, u);
  const double fact =
      (ysol[0] + alpha * ysol[m - 1] / gamma) / (1.0 + zsol[0] + alpha * zsol[m - 1] / gamma);
  std::vector<double> M2(m);
  for (std::size_t i = 0; i < m; ++i) M2[i] = ysol[i] - fact * zsol[i];

  std::vector<double> out(n);
  std::size_t k = m - 1;  // interval containing u (start: the wrapping one)
  for (std::size_t j = 0; j < n; ++j) {
    const double uq = static_cast<double>(j) / static_cast<double>(n);
    // Find interval k with x[k] <= u < x[k+1] (wrapping when u < x[0] or u >= x[m-1]).
    double xk = 0.0;
    if (uq < x[0] || uq >= x[m - 1]) {
      k = m - 1;
      xk = uq >= x[m - 1] ? x[m - 1] : x[m - 1] - 1.0;
    } else {
      k = static_cast<std::size_t>(std::upper_bound(x.begin(), x.end(), uq) - x.begin()) - 1;
      xk = x[k];
    }
    const std::size_t kp = (k + 1) % m;
    const double hk = h(k);
    const double t1 = uq - xk;
    const double t0 = hk - t1;
    out[j] = (M2[k] * t0 * t0 * t0 + M2[kp] * t1 * t1 * t1) / (6.0 * hk) +
             (y[k] / hk - M2[k] * hk / 6.0) * t0 + (y[kp] / hk - M2[kp] * hk / 6.0) * t1;
  }
  return out;
}

}  // namespace exo::core
