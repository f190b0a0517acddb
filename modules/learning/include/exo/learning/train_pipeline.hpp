// `exo train` as a library call: demonstrations → DMP fit → D → GPR (ML-II) → M synthetic
// queries → GPR means → autoencoder (+ PCA and identity maps) → Model. Optionally a sweep over
// latent sizes for Table I. Deterministic for the seeds in the config.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "exo/learning/model.hpp"
#include "exo/learning/train_params.hpp"

namespace exo::learning {

// stage, fraction done in [0, 1] of that stage, short status text.
using TrainProgress = std::function<void(const std::string&, double, const std::string&)>;

struct SweepRow {
  std::size_t L = 0;
  double mse_ae = 0.0;   // held-out test split, z-scored units
  double mse_pca = 0.0;  // PCA with the same L on the same split
  AeTrainReport report;
};

struct TrainResult {
  Model model;
  Dataset synthetic;  // the augmented data set (not stored in the model)
  double test_mse_ae = 0.0, test_mse_pca = 0.0;
  std::size_t n_test = 0;
  std::vector<SweepRow> sweep;
};

// config_file: the train.toml that `params` was loaded from (its directory resolves the
// relative paths, its text is stored in the model).
TrainResult train_pipeline(const TrainParams& params, const std::filesystem::path& config_file,
                           const std::vector<std::size_t>& sweep_latent = {},
                           const TrainProgress& progress = {});

// Table I of the paper (L = 2, 4, 6, 8, 10).
inline constexpr double kPaperTable1L[5] = {2, 4, 6, 8, 10};
inline constexpr double kPaperTable1Mse[5] = {0.0454, 0.0195, 0.0162, 0.0114, 0.0057};

}  // namespace exo::learning
