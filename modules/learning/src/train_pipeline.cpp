#include "exo/learning/train_pipeline.hpp"

#include <fstream>
#include <numeric>
#include <sstream>

#include "exo/learning/demo_dataset.hpp"
#include "exo/learning/rng.hpp"
#include "exo/primitives/dmp_params.hpp"
#include "exo/primitives/rhythmic_dmp.hpp"

namespace exo::learning {

namespace {
std::string read_text(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  if (!f) throw std::runtime_error(p.string() + ": cannot read");
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}
}  // namespace

TrainResult train_pipeline(const TrainParams& P, const std::filesystem::path& config_file,
                           const std::vector<std::size_t>& sweep_latent,
                           const TrainProgress& progress) {
  auto report = [&](const std::string& stage, double frac, const std::string& msg) {
    if (progress) progress(stage, frac, msg);
  };
  const std::filesystem::path base = config_file.parent_path();
  TrainResult out;
  Model& m = out.model;
  m.config_name = config_file.string();
  m.config_text = read_text(config_file);

  // 1. DMP used at run time.
  const std::filesystem::path dmp_file = std::filesystem::path(P.dmp_config).is_absolute()
                                             ? std::filesystem::path(P.dmp_config)
                                             : base / P.dmp_config;
  m.dmp_config_text = read_text(dmp_file);
  auto doc = exo::cfg::Document::load(dmp_file);
  auto root = doc.root();
  auto dsec = root.section("dmp", true);
  const auto dp = exo::primitives::load_dmp(dsec);
  m.dmp = {dp.n_basis, dp.alpha_z, dp.beta_z, dp.width};
  const exo::primitives::RhythmicDmp dmp(dp);

  // 2. Demonstrations → D.
  report("demos", 0.0, "fitting DMPs to the demonstration cycles");
  m.dataset = build_demo_dataset(P.demos, dmp, base);
  report("demos", 1.0, std::to_string(m.dataset.size()) + " demonstrations");

  // 3. GPR q → [θ | goal].
  report("gpr", 0.0, "ML-II fit");
  m.gpr.fit(m.dataset.query, m.dataset.outputs(), P.gpr);
  {
    std::ostringstream s;
    s << "log ML " << m.gpr.log_marginal_likelihood() << ", ℓ_A " << std::exp(m.gpr.log_hyper()(1))
      << ", ℓ_f " << std::exp(m.gpr.log_hyper()(2)) << ", σ_n² " << m.gpr.noise_variance();
    report("gpr", 1.0, s.str());
  }

  // 4. Augmentation.
  Eigen::Vector2d lo, hi;
  query_box(m.dataset, P.augment.margin, lo, hi);
  const Eigen::MatrixXd Q =
      design_queries(lo, hi, P.augment.samples, P.augment.design, P.augment.seed);
  out.synthetic = augment(m.gpr, Q, m.dataset, P.augment.residual_scale, P.augment.seed + 1);
  report("augment", 1.0, std::to_string(Q.rows()) + " synthetic samples");

  // Held-out test split of the synthetic set for Table I (never seen by AE training or PCA).
  const Eigen::MatrixXd& S = out.synthetic.theta;
  const auto N = S.rows();
  std::vector<Eigen::Index> idx(static_cast<std::size_t>(N));
  std::iota(idx.begin(), idx.end(), Eigen::Index{0});
  Rng rng(P.augment.seed ^ 0x9E3779B97F4A7C15ull);
  for (std::size_t i = idx.size() - 1; i > 0; --i)
    std::swap(idx[i], idx[static_cast<std::size_t>(rng.below(i + 1))]);
  const auto n_test = static_cast<Eigen::Index>(0.15 * static_cast<double>(N));
  Eigen::MatrixXd Strain(N - n_test, S.cols()), Stest(n_test, S.cols());
  for (Eigen::Index i = 0; i < N; ++i) {
    const Eigen::Index src = idx[static_cast<std::size_t>(i)];
    if (i < n_test)
      Stest.row(i) = S.row(src);
    else
      Strain.row(i - n_test) = S.row(src);
  }
  out.n_test = static_cast<std::size_t>(n_test);

  auto train_one = [&](std::size_t L, AeTrainReport& rep) {
    AeTrainParams a = P.autoencoder;
    a.latent = L;
    const std::string stage = "ae L=" + std::to_string(L);
    return train_autoencoder(
        Strain, a, &rep, [&](std::size_t e, std::size_t n, double tr, double va) {
          if (e % 10 == 0 || e == n) {
            std::ostringstream s;
            s << "epoch " << e << "/" << n << " train " << tr << " val " << va;
            report(stage, static_cast<double>(e) / static_cast<double>(n), s.str());
          }
        });
  };
  // The test MSE is measured in the z-scored units of the training split (the AE's stored
  // normalisation), identical for AE and PCA.
  auto test_mse = [&](const LatentMap& map, const Eigen::VectorXd& scale) {
    return n_test > 0 ? reconstruction_mse(map, Stest, scale) : 0.0;
  };

  // 5. Latent sweep (Table I); the configured L reuses its sweep entry.
  bool have_main = false;
  for (std::size_t L : sweep_latent) {
    SweepRow row;
    row.L = L;
    Autoencoder ae = train_one(L, row.report);
    row.mse_ae = test_mse(ae, ae.scale());
    const PcaMap pca = PcaMap::fit(Strain, L, P.autoencoder.latent_margin);
    row.mse_pca = test_mse(pca, ae.scale());
    if (L == P.autoencoder.latent && !have_main) {
      m.ae = ae;
      m.ae_report = row.report;
      have_main = true;
    }
    out.sweep.push_back(row);
    m.table1_L.push_back(static_cast<double>(L));
    m.table1_mse.push_back(row.mse_ae);
  }
  if (!have_main) m.ae = train_one(P.autoencoder.latent, m.ae_report);
  m.pca = PcaMap::fit(Strain, P.autoencoder.latent, P.autoencoder.latent_margin);
  m.identity = IdentityMap::fit(Strain, P.autoencoder.latent_margin);
  out.test_mse_ae = test_mse(m.ae, m.ae.scale());
  out.test_mse_pca = test_mse(m.pca, m.ae.scale());
  m.pca_val_mse = out.test_mse_pca;
  report("done", 1.0, "");
  return out;
}

}  // namespace exo::learning
