// The end-to-end pipeline on the real demonstrations with a reduced budget.
#include <gtest/gtest.h>

#ifdef EXO_LEARNING_HAVE_DMP
#include <filesystem>

#include "exo/learning/train_pipeline.hpp"

namespace el = exo::learning;

TEST(TrainPipeline, RealDemosToAModelWhoseErrorFallsWithLatentSize) {
  el::TrainParams p;  // code defaults mirror config/train.toml
  p.augment.samples = 600;
  p.autoencoder.epochs = 150;
  p.gpr.restarts = 2;
  const auto r =
      el::train_pipeline(p, std::filesystem::path(EXO_CONFIG_DIR) / "train.toml", {2, 8});
  ASSERT_EQ(r.sweep.size(), 2u);
  EXPECT_LT(r.sweep[1].mse_ae, r.sweep[0].mse_ae);
  EXPECT_LT(r.sweep[1].mse_pca, r.sweep[0].mse_pca);
  // The GPR reproduces the demonstrations to within their scatter: mean absolute residual
  // well below the spread of the weights.
  const auto& D = r.model.dataset;
  std::vector<double> out(26);
  double res = 0, spread = 0;
  for (Eigen::Index i = 0; i < D.query.rows(); ++i) {
    const double q[2] = {D.query(i, 0), D.query(i, 1)};
    r.model.gpr.predict(q, out);
    for (Eigen::Index j = 0; j < 25; ++j)
      res += std::abs(out[static_cast<std::size_t>(j)] - D.theta(i, j));
  }
  for (Eigen::Index j = 0; j < 25; ++j)
    spread += (D.theta.col(j).array() - D.theta.col(j).mean()).abs().sum();
  EXPECT_LT(res, 0.2 * spread);
  const auto path =
      std::filesystem::temp_directory_path() / ("exo_pipe_" + std::to_string(::getpid()) + ".bin");
  el::save_model(r.model, path);
  const auto m = el::load_model(path);
  std::filesystem::remove(path);
  EXPECT_EQ(m.ae.latent_dim(), 4u);
  EXPECT_NE(m.config_text.find("[autoencoder]"), std::string::npos);
}
#else
TEST(TrainPipeline, RealDemosToAModelWhoseErrorFallsWithLatentSize) {
  GTEST_SKIP() << "exo_primitives (the DMP) is not part of this build";
}
#endif
