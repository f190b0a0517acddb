// Deep autoencoder over DMP weights (paper §II-A, Fig. 2; ref. [7]). The encoder and decoder
// are one Mlp each; inputs are z-scored with the training statistics, which are stored with
// the network, and the decoder output is mapped back: θ̃ = μ + s .* F_dec(z).
// Trained by mini-batch Adam on the mean squared reconstruction error (in z-scored units).
#pragma once

#include <cstdint>
#include <functional>

#include "exo/learning/latent_map.hpp"
#include "exo/learning/mlp.hpp"

namespace exo::learning {

struct AeTrainParams {
  std::vector<std::size_t> hidden{20, 15, 10};  // encoder widths between input and latent
  std::size_t latent = 4;
  Activation activation = Activation::kTanh;  // hidden layers; latent and output are linear
  std::size_t epochs = 1500;
  std::size_t batch = 64;
  double learning_rate = 1e-3;
  double beta1 = 0.9, beta2 = 0.999, eps = 1e-8;  // Adam (Kingma & Ba 2015)
  double val_fraction = 0.15;
  std::size_t patience = 300;  // epochs without validation improvement before stopping
  double latent_margin = 0.05;
  std::uint64_t seed = 1;
};

struct AeTrainReport {
  double train_mse = 0.0;  // z-scored units, mean over samples and weights
  double val_mse = 0.0;    // same, on the held-out split (best epoch)
  std::size_t epochs_run = 0;
  std::size_t best_epoch = 0;
};

class Autoencoder final : public LatentMap {
 public:
  Autoencoder() = default;
  Autoencoder(Mlp encoder, Mlp decoder, Eigen::VectorXd mean, Eigen::VectorXd scale,
              Eigen::VectorXd lo, Eigen::VectorXd hi);

  std::size_t latent_dim() const noexcept override { return enc_.n_out(); }
  std::size_t param_dim() const noexcept override { return enc_.n_in(); }
  void encode(std::span<const double> theta, std::span<double> z) const noexcept override;
  void decode(std::span<const double> z, std::span<double> theta) const noexcept override;
  std::span<const double> latent_lo() const noexcept override { return {lo_.data(), latent_dim()}; }
  std::span<const double> latent_hi() const noexcept override { return {hi_.data(), latent_dim()}; }

  const Mlp& encoder() const noexcept { return enc_; }
  const Mlp& decoder() const noexcept { return dec_; }
  const Eigen::VectorXd& mean() const noexcept { return mean_; }
  const Eigen::VectorXd& scale() const noexcept { return scale_; }

 private:
  Mlp enc_, dec_;
  Eigen::VectorXd mean_, scale_;
  Eigen::VectorXd lo_, hi_;
};

// Progress callback: (epoch, epochs, train_mse, val_mse).
using AeProgress = std::function<void(std::size_t, std::size_t, double, double)>;

// Trains on the rows of data (N×d). Deterministic for params.seed.
Autoencoder train_autoencoder(const Eigen::MatrixXd& data, const AeTrainParams& params,
                              AeTrainReport* report = nullptr, const AeProgress& progress = {});

// Mean squared reconstruction error ‖(θ̃ − θ) ./ s‖² / d averaged over the rows of data: the
// error in z-scored units (s = per-weight standard deviation of the training data), which is
// the measure reported for Table I.
double reconstruction_mse(const LatentMap& map, const Eigen::MatrixXd& data,
                          const Eigen::VectorXd& scale);

namespace detail {
// Loss (mean over batch and outputs of (y − x)², y = dec(enc(x))) of a stacked network on the
// columns of X, and its gradient per layer (same shapes as W and b). Exposed for the
// finite-difference test.
double ae_loss_and_grad(const std::vector<Layer>& layers, const Eigen::MatrixXd& X,
                        std::vector<Eigen::MatrixXd>* gW, std::vector<Eigen::VectorXd>* gb);
}  // namespace detail

}  // namespace exo::learning
