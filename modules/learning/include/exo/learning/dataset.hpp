// The task-query data set D = {q_i = (A_i, f_i), θ_i} (paper eq. 3) and its GPR augmentation
// (eq. 4). θ_i are the DMP weights; the GPR also carries the DMP goal (centre of oscillation)
// as one extra output column after the weights, so a query yields a complete DMP policy.
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <string>
#include <vector>

#include "exo/learning/gpr.hpp"

namespace exo::learning {

struct Dataset {
  Eigen::MatrixXd query;            // n×2: amplitude A [rad] (half peak-to-peak), frequency f [Hz]
  Eigen::MatrixXd theta;            // n×d: DMP weights
  Eigen::VectorXd goal;             // n: DMP goal [rad]
  std::vector<std::string> labels;  // where each row came from
  std::size_t size() const noexcept { return static_cast<std::size_t>(query.rows()); }
  // [θ | goal]: the GPR outputs.
  Eigen::MatrixXd outputs() const;
};

// Query design over the box [lo, hi] (2-D): Latin hypercube (one sample per stratum in every
// dimension, strata paired by seeded permutations, uniform within a stratum) or a full grid of
// ceil(sqrt(M))² points (then M is rounded up). Seeded.
Eigen::MatrixXd design_queries(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, std::size_t M,
                               const std::string& design, std::uint64_t seed);

// Observed box of the data set's queries widened by margin·(hi − lo) on every side.
void query_box(const Dataset& d, double margin, Eigen::Vector2d& lo, Eigen::Vector2d& hi);

// Synthetic data set: GPR mean at every query (rows of Q). The goal column is split off.
Dataset augment(const Gpr& gpr, const Eigen::MatrixXd& Q);

// Same, plus demonstration-to-demonstration variability: every synthetic sample gets an
// independent draw from N(0, Σ_res), Σ_res the covariance of the residuals of the real
// demonstrations about the GPR mean (output units, all weights jointly, so the scatter has the
// shapes seen between real cycles at the same query — e.g. right vs left knee). Seeded.
Dataset augment(const Gpr& gpr, const Eigen::MatrixXd& Q, const Dataset& demos, double scale,
                std::uint64_t seed);

}  // namespace exo::learning
