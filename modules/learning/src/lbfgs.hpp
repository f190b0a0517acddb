// Minimal box-projected L-BFGS (Nocedal & Wright 2006, Alg. 7.4) with a backtracking Armijo line
// search, for the handful of GPR hyperparameters. Internal to exo_learning.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <deque>
#include <functional>

namespace exo::learning::detail {

// f(x, grad) returns the objective and writes the gradient. Minimises over lo <= x <= hi.
inline double lbfgs_minimize(
    const std::function<double(const Eigen::VectorXd&, Eigen::VectorXd&)>& f, Eigen::VectorXd& x,
    double lo, double hi, int max_iter, int memory = 8) {
  const Eigen::Index n = x.size();
  auto project = [&](Eigen::VectorXd& v) { v = v.cwiseMax(lo).cwiseMin(hi); };
  project(x);
  Eigen::VectorXd g(n);
  double fx = f(x, g);
  std::deque<Eigen::VectorXd> S, Yv;
  std::deque<double> rho;
  for (int it = 0; it < max_iter; ++it) {
    // Projected gradient: zero the components pushing against an active bound.
    Eigen::VectorXd pg = g;
    for (Eigen::Index i = 0; i < n; ++i)
      if ((x(i) <= lo && g(i) > 0) || (x(i) >= hi && g(i) < 0)) pg(i) = 0.0;
    if (pg.lpNorm<Eigen::Infinity>() < 1e-9) break;
    // Two-loop recursion.
    Eigen::VectorXd q = pg;
    std::vector<double> a(S.size());
    for (std::size_t k = S.size(); k-- > 0;) {
      a[k] = rho[k] * S[k].dot(q);
      q -= a[k] * Yv[k];
    }
    if (!S.empty()) q *= S.back().dot(Yv.back()) / Yv.back().squaredNorm();
    for (std::size_t k = 0; k < S.size(); ++k) {
      const double b = rho[k] * Yv[k].dot(q);
      q += (a[k] - b) * S[k];
    }
    Eigen::VectorXd d = -q;
    for (Eigen::Index i = 0; i < n; ++i)
      if (pg(i) == 0.0) d(i) = 0.0;
    if (d.dot(pg) >= 0) {  // not a descent direction: restart with steepest descent
      d = -pg;
      S.clear(), Yv.clear(), rho.clear();
    }
    double step = S.empty() ? std::min(1.0, 1.0 / std::max(pg.norm(), 1e-12)) : 1.0;
    Eigen::VectorXd xn(n), gn(n);
    double fn = fx;
    bool ok = false;
    for (int ls = 0; ls < 40; ++ls) {
      xn = x + step * d;
      project(xn);
      fn = f(xn, gn);
      if (std::isfinite(fn) && fn <= fx + 1e-4 * g.dot(xn - x)) {
        ok = true;
        break;
      }
      step *= 0.5;
    }
    if (!ok) break;
    Eigen::VectorXd s = xn - x, y = gn - g;
    const double sy = s.dot(y);
    x = xn;
    const double df = fx - fn;
    fx = fn;
    g = gn;
    if (sy > 1e-12) {
      S.push_back(s), Yv.push_back(y), rho.push_back(1.0 / sy);
      if (static_cast<int>(S.size()) > memory) S.pop_front(), Yv.pop_front(), rho.pop_front();
    }
    if (df < 1e-12 * std::max(1.0, std::abs(fx))) break;
  }
  return fx;
}

}  // namespace exo::learning::detail
