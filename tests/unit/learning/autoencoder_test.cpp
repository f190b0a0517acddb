// Autoencoder: backprop against finite differences, determinism for a seed, learning a known
// low-dimensional manifold, allocation-free encode/decode; PCA and identity maps.
#include "exo/learning/autoencoder.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "exo/core/alloc_guard.hpp"
#include "exo/learning/pca_map.hpp"
#include "exo/learning/rng.hpp"

namespace el = exo::learning;

namespace {
// N samples of a curved 2-D manifold embedded in 10-D, with distinct offsets and scales.
Eigen::MatrixXd manifold(int N, std::uint64_t seed) {
  el::Rng rng(seed);
  Eigen::MatrixXd D(N, 10);
  for (int i = 0; i < N; ++i) {
    const double a = rng.uniform(-1, 1), b = rng.uniform(-1, 1);
    for (int j = 0; j < 10; ++j)
      D(i, j) = (j + 1.0) * (std::sin(a + 0.3 * j) + 0.5 * b * std::cos(0.7 * j)) + 3.0 * j;
  }
  return D;
}
}  // namespace

TEST(Autoencoder, BackpropMatchesFiniteDifferences) {
  el::Rng rng(5);
  std::vector<el::Layer> layers;
  const int w[] = {6, 5, 3, 2, 3, 5, 6};
  const el::Activation acts[] = {el::Activation::kTanh,   el::Activation::kSigmoid,
                                 el::Activation::kLinear, el::Activation::kTanh,
                                 el::Activation::kRelu,   el::Activation::kLinear};
  for (int l = 0; l < 6; ++l) {
    el::Layer L;
    L.W.resize(w[l + 1], w[l]);
    for (int r = 0; r < L.W.rows(); ++r)
      for (int c = 0; c < L.W.cols(); ++c) L.W(r, c) = rng.uniform(-0.8, 0.8);
    L.b.resize(w[l + 1]);
    for (int r = 0; r < L.b.size(); ++r) L.b(r) = rng.uniform(-0.3, 0.3);
    L.act = acts[l];
    layers.push_back(L);
  }
  Eigen::MatrixXd X(6, 9);
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 9; ++c) X(r, c) = rng.normal();
  std::vector<Eigen::MatrixXd> gW;
  std::vector<Eigen::VectorXd> gb;
  el::detail::ae_loss_and_grad(layers, X, &gW, &gb);
  const double e = 1e-6;
  double worst = 0.0;
  for (std::size_t l = 0; l < layers.size(); ++l) {
    for (int r = 0; r < layers[l].W.rows(); ++r) {
      for (int c = 0; c < layers[l].W.cols(); ++c) {
        auto P = layers, M = layers;
        P[l].W(r, c) += e;
        M[l].W(r, c) -= e;
        const double fd = (el::detail::ae_loss_and_grad(P, X, nullptr, nullptr) -
                           el::detail::ae_loss_and_grad(M, X, nullptr, nullptr)) /
                          (2 * e);
        worst = std::max(worst, std::abs(fd - gW[l](r, c)));
        EXPECT_NEAR(gW[l](r, c), fd, 1e-7) << "W layer " << l << " (" << r << "," << c << ")";
      }
      auto P = layers, M = layers;
      P[l].b(r) += e;
      M[l].b(r) -= e;
      const double fd = (el::detail::ae_loss_and_grad(P, X, nullptr, nullptr) -
                         el::detail::ae_loss_and_grad(M, X, nullptr, nullptr)) /
                        (2 * e);
      EXPECT_NEAR(gb[l](r), fd, 1e-7) << "b layer " << l << " row " << r;
    }
  }
  RecordProperty("worst_abs_error", std::to_string(worst));
}

TEST(Autoencoder, DeterministicForASeed) {
  const Eigen::MatrixXd D = manifold(300, 1);
  el::AeTrainParams p;
  p.hidden = {8, 5};
  p.latent = 2;
  p.epochs = 20;
  const auto a = el::train_autoencoder(D, p);
  const auto b = el::train_autoencoder(D, p);
  for (std::size_t l = 0; l < a.encoder().layers().size(); ++l)
    EXPECT_EQ(a.encoder().layers()[l].W, b.encoder().layers()[l].W);
  for (std::size_t l = 0; l < a.decoder().layers().size(); ++l)
    EXPECT_EQ(a.decoder().layers()[l].W, b.decoder().layers()[l].W);
  p.seed = 2;
  const auto c = el::train_autoencoder(D, p);
  EXPECT_NE(a.encoder().layers()[0].W, c.encoder().layers()[0].W);
}

TEST(Autoencoder, LearnsA2dManifoldBetterThanLinearPca) {
  const Eigen::MatrixXd D = manifold(1500, 2);
  el::AeTrainParams p;
  p.hidden = {10, 6};
  p.latent = 2;
  p.epochs = 400;
  el::AeTrainReport rep;
  const auto ae = el::train_autoencoder(D, p, &rep);
  const Eigen::MatrixXd T = manifold(300, 99);  // fresh test samples
  const double mse_ae = el::reconstruction_mse(ae, T, ae.scale());
  const auto pca1 = el::PcaMap::fit(D, 1, 0.05);
  const double mse_pca1 = el::reconstruction_mse(pca1, T, pca1.scale());
  EXPECT_LT(mse_ae, 0.02) << "val " << rep.val_mse;
  EXPECT_LT(mse_ae, 0.25 * mse_pca1);
  // Training data encode into the stored latent box.
  std::array<double, 2> z{};
  std::array<double, 10> th{};
  for (int i = 0; i < 50; ++i) {
    for (int j = 0; j < 10; ++j) th[static_cast<std::size_t>(j)] = D(i, j);
    ae.encode(th, z);
    for (std::size_t k = 0; k < 2; ++k) {
      EXPECT_GE(z[k], ae.latent_lo()[k]);
      EXPECT_LE(z[k], ae.latent_hi()[k]);
    }
  }
}

TEST(Autoencoder, EncodeDecodeDoNotAllocate) {
  ASSERT_TRUE(exo::alloc_guard::installed());
  const Eigen::MatrixXd D = manifold(200, 3);
  el::AeTrainParams p;
  p.hidden = {8, 5};
  p.latent = 2;
  p.epochs = 5;
  const auto ae = el::train_autoencoder(D, p);
  const auto pca = el::PcaMap::fit(D, 3, 0.05);
  const auto id = el::IdentityMap::fit(D, 0.05);
  const el::LatentMap* maps[] = {&ae, &pca, &id};
  std::array<double, 10> th{}, out{};
  std::array<double, 10> z{};
  for (int j = 0; j < 10; ++j) th[static_cast<std::size_t>(j)] = D(0, j);
  exo::alloc_guard::reset();
  {
    exo::alloc_guard::Scope s;
    for (const auto* m : maps)
      for (int i = 0; i < 100; ++i) {
        m->encode(th, {z.data(), m->latent_dim()});
        m->decode({z.data(), m->latent_dim()}, out);
      }
  }
  EXPECT_EQ(exo::alloc_guard::count(), 0u);
}

TEST(PcaMap, FullRankReconstructsExactlyAndComponentsAreOrthonormal) {
  const Eigen::MatrixXd D = manifold(200, 4);
  const auto pca = el::PcaMap::fit(D, 10, 0.0);
  EXPECT_LT(el::reconstruction_mse(pca, D, pca.scale()), 1e-20);
  const Eigen::MatrixXd G = pca.components().transpose() * pca.components();
  EXPECT_LT((G - Eigen::MatrixXd::Identity(10, 10)).cwiseAbs().maxCoeff(), 1e-12);
  // Truncated PCA error equals the discarded eigenvalue mass / d (z-scored units).
  const auto pca3 = el::PcaMap::fit(D, 3, 0.0);
  const Eigen::MatrixXd X =
      (D.rowwise() - pca3.mean().transpose()).array().rowwise() / pca3.scale().transpose().array();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(X.transpose() * X / 200.0);
  const double tail = es.eigenvalues().head(7).sum() / 10.0;
  EXPECT_NEAR(el::reconstruction_mse(pca3, D, pca3.scale()), tail, 1e-10);
}

TEST(IdentityMap, RoundTripAndBox) {
  const Eigen::MatrixXd D = manifold(50, 6);
  const auto id = el::IdentityMap::fit(D, 0.1);
  ASSERT_EQ(id.latent_dim(), 10u);
  for (Eigen::Index j = 0; j < 10; ++j) {
    const double lo = D.col(j).minCoeff(), hi = D.col(j).maxCoeff();
    EXPECT_NEAR(id.latent_lo()[static_cast<std::size_t>(j)], lo - 0.1 * (hi - lo), 1e-12);
    EXPECT_NEAR(id.latent_hi()[static_cast<std::size_t>(j)], hi + 0.1 * (hi - lo), 1e-12);
  }
  EXPECT_LT(el::reconstruction_mse(id, D, Eigen::VectorXd::Ones(10)), 1e-30);
}
