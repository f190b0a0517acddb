#include "exo/learning/autoencoder.hpp"

#include <array>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "exo/learning/rng.hpp"

namespace exo::learning {

Autoencoder::Autoencoder(Mlp encoder, Mlp decoder, Eigen::VectorXd mean, Eigen::VectorXd scale,
                         Eigen::VectorXd lo, Eigen::VectorXd hi)
    : enc_(std::move(encoder)),
      dec_(std::move(decoder)),
      mean_(std::move(mean)),
      scale_(std::move(scale)),
      lo_(std::move(lo)),
      hi_(std::move(hi)) {
  const auto d = static_cast<Eigen::Index>(enc_.n_in());
  const auto L = static_cast<Eigen::Index>(enc_.n_out());
  if (d == 0 || dec_.n_in() != enc_.n_out() || dec_.n_out() != enc_.n_in() || mean_.size() != d ||
      scale_.size() != d || lo_.size() != L || hi_.size() != L)
    throw std::invalid_argument("Autoencoder: encoder, decoder, normalisation and bounds disagree");
}

void Autoencoder::encode(std::span<const double> theta, std::span<double> z) const noexcept {
  std::array<double, kMaxWidth> x{};
  const std::size_t d = param_dim();
  if (theta.size() < d) return;
  for (std::size_t j = 0; j < d; ++j) {
    const auto jj = static_cast<Eigen::Index>(j);
    x[j] = (theta[j] - mean_(jj)) / scale_(jj);
  }
  enc_.forward({x.data(), d}, z);
}

void Autoencoder::decode(std::span<const double> z, std::span<double> theta) const noexcept {
  std::array<double, kMaxWidth> y{};
  const std::size_t d = param_dim();
  if (theta.size() < d) return;
  dec_.forward(z, {y.data(), d});
  for (std::size_t j = 0; j < d; ++j) {
    const auto jj = static_cast<Eigen::Index>(j);
    theta[j] = mean_(jj) + scale_(jj) * y[j];
  }
}

namespace {

Eigen::MatrixXd apply(Activation a, const Eigen::MatrixXd& Z) {
  switch (a) {
    case Activation::kLinear:
      return Z;
    case Activation::kTanh:
      return Z.array().tanh().matrix();
    case Activation::kRelu:
      return Z.cwiseMax(0.0);
    case Activation::kSigmoid:
      return (1.0 / (1.0 + (-Z.array()).exp())).matrix();
  }
  return Z;
}

// Derivative of the activation expressed through its output a (and pre-activation z for relu).
Eigen::ArrayXXd slope(Activation act, const Eigen::MatrixXd& A, const Eigen::MatrixXd& Z) {
  switch (act) {
    case Activation::kLinear:
      return Eigen::ArrayXXd::Ones(A.rows(), A.cols());
    case Activation::kTanh:
      return 1.0 - A.array().square();
    case Activation::kRelu:
      return (Z.array() > 0.0).cast<double>();
    case Activation::kSigmoid:
      return A.array() * (1.0 - A.array());
  }
  return Eigen::ArrayXXd::Ones(A.rows(), A.cols());
}

Eigen::MatrixXd forward_batch(const std::vector<Layer>& layers, const Eigen::MatrixXd& X) {
  Eigen::MatrixXd A = X;
  for (const auto& L : layers) A = apply(L.act, (L.W * A).colwise() + L.b);
  return A;
}

std::vector<Layer> make_layers(std::size_t d, const AeTrainParams& p, Rng& rng) {
  std::vector<std::size_t> widths{d};
  for (auto h : p.hidden) widths.push_back(h);
  widths.push_back(p.latent);
  for (auto it = p.hidden.rbegin(); it != p.hidden.rend(); ++it) widths.push_back(*it);
  widths.push_back(d);
  const std::size_t n_enc = p.hidden.size() + 1;
  std::vector<Layer> layers;
  for (std::size_t l = 0; l + 1 < widths.size(); ++l) {
    Layer L;
    const auto in = static_cast<Eigen::Index>(widths[l]);
    const auto out = static_cast<Eigen::Index>(widths[l + 1]);
    const double r = std::sqrt(6.0 / static_cast<double>(in + out));  // Glorot uniform
    L.W.resize(out, in);
    for (Eigen::Index c = 0; c < in; ++c)
      for (Eigen::Index rr = 0; rr < out; ++rr) L.W(rr, c) = rng.uniform(-r, r);
    L.b = Eigen::VectorXd::Zero(out);
    const bool linear = (l + 1 == n_enc) || (l + 2 == widths.size());  // latent and output
    L.act = linear ? Activation::kLinear : p.activation;
    layers.push_back(std::move(L));
  }
  return layers;
}

}  // namespace

namespace detail {

double ae_loss_and_grad(const std::vector<Layer>& layers, const Eigen::MatrixXd& X,
                        std::vector<Eigen::MatrixXd>* gW, std::vector<Eigen::VectorXd>* gb) {
  const std::size_t nl = layers.size();
  std::vector<Eigen::MatrixXd> A(nl + 1), Z(nl);
  A[0] = X;
  for (std::size_t l = 0; l < nl; ++l) {
    Z[l] = (layers[l].W * A[l]).colwise() + layers[l].b;
    A[l + 1] = apply(layers[l].act, Z[l]);
  }
  const Eigen::MatrixXd E = A[nl] - X;
  const double denom = static_cast<double>(X.rows() * X.cols());
  const double loss = E.squaredNorm() / denom;
  if (gW == nullptr || gb == nullptr) return loss;
  gW->resize(nl);
  gb->resize(nl);
  Eigen::MatrixXd delta =
      ((2.0 / denom) * E.array() * slope(layers[nl - 1].act, A[nl], Z[nl - 1])).matrix();
  for (std::size_t l = nl; l-- > 0;) {
    (*gW)[l].noalias() = delta * A[l].transpose();
    (*gb)[l] = delta.rowwise().sum();
    if (l > 0) {
      Eigen::MatrixXd back = layers[l].W.transpose() * delta;
      delta = (back.array() * slope(layers[l - 1].act, A[l], Z[l - 1])).matrix();
    }
  }
  return loss;
}

}  // namespace detail

Autoencoder train_autoencoder(const Eigen::MatrixXd& data, const AeTrainParams& p,
                              AeTrainReport* report, const AeProgress& progress) {
  const auto N = data.rows();
  const auto d = data.cols();
  if (N < 4 || d == 0 || static_cast<std::size_t>(d) > kMaxWidth)
    throw std::invalid_argument("train_autoencoder: need >= 4 samples of dimension 1..64");
  if (p.latent == 0 || p.latent > static_cast<std::size_t>(d) || p.batch == 0)
    throw std::invalid_argument("train_autoencoder: latent size must be 1..d, batch > 0");
  for (auto h : p.hidden)
    if (h == 0 || h > kMaxWidth) throw std::invalid_argument("train_autoencoder: bad hidden width");
  Rng rng(p.seed);

  // Normalisation over the whole data set (stored with the network).
  Eigen::VectorXd mu = data.colwise().mean().transpose();
  Eigen::VectorXd s(d);
  for (Eigen::Index j = 0; j < d; ++j) {
    const double sd = std::sqrt((data.col(j).array() - mu(j)).square().mean());
    s(j) = sd > 1e-12 ? sd : 1.0;
  }
  const Eigen::MatrixXd Xall =
      ((data.rowwise() - mu.transpose()).array().rowwise() / s.transpose().array()).transpose();

  // Seeded shuffle, then the validation split.
  std::vector<Eigen::Index> idx(static_cast<std::size_t>(N));
  std::iota(idx.begin(), idx.end(), Eigen::Index{0});
  for (std::size_t i = idx.size() - 1; i > 0; --i)
    std::swap(idx[i], idx[static_cast<std::size_t>(rng.below(i + 1))]);
  auto n_val = static_cast<Eigen::Index>(std::floor(p.val_fraction * static_cast<double>(N)));
  if (p.val_fraction > 0 && n_val == 0) n_val = 1;
  const Eigen::Index n_tr = N - n_val;
  Eigen::MatrixXd Xtr(d, n_tr), Xval(d, n_val);
  for (Eigen::Index i = 0; i < n_tr; ++i) Xtr.col(i) = Xall.col(idx[static_cast<std::size_t>(i)]);
  for (Eigen::Index i = 0; i < n_val; ++i)
    Xval.col(i) = Xall.col(idx[static_cast<std::size_t>(n_tr + i)]);

  std::vector<Layer> layers = make_layers(static_cast<std::size_t>(d), p, rng);
  std::vector<Layer> best = layers;
  std::vector<Eigen::MatrixXd> mW, vW, gW;
  std::vector<Eigen::VectorXd> mb, vb, gb;
  for (const auto& L : layers) {
    mW.push_back(Eigen::MatrixXd::Zero(L.W.rows(), L.W.cols()));
    vW.push_back(mW.back());
    mb.push_back(Eigen::VectorXd::Zero(L.b.size()));
    vb.push_back(mb.back());
  }
  std::vector<Eigen::Index> order(static_cast<std::size_t>(n_tr));
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  const auto B = std::min<Eigen::Index>(static_cast<Eigen::Index>(p.batch), n_tr);
  Eigen::MatrixXd Xb;
  double best_val = std::numeric_limits<double>::infinity();
  std::size_t best_epoch = 0, epoch = 0;
  double t = 0.0, train_mse = 0.0;
  for (epoch = 0; epoch < p.epochs; ++epoch) {
    for (std::size_t i = order.size() - 1; i > 0; --i)
      std::swap(order[i], order[static_cast<std::size_t>(rng.below(i + 1))]);
    double sum = 0.0;
    Eigen::Index seen = 0;
    for (Eigen::Index start = 0; start < n_tr; start += B) {
      const Eigen::Index nb = std::min(B, n_tr - start);
      Xb.resize(d, nb);
      for (Eigen::Index i = 0; i < nb; ++i)
        Xb.col(i) = Xtr.col(order[static_cast<std::size_t>(start + i)]);
      sum += detail::ae_loss_and_grad(layers, Xb, &gW, &gb) * static_cast<double>(nb);
      seen += nb;
      t += 1.0;
      const double c1 = 1.0 - std::pow(p.beta1, t), c2 = 1.0 - std::pow(p.beta2, t);
      for (std::size_t l = 0; l < layers.size(); ++l) {
        mW[l] = p.beta1 * mW[l] + (1.0 - p.beta1) * gW[l];
        vW[l] = p.beta2 * vW[l] + (1.0 - p.beta2) * gW[l].cwiseAbs2();
        layers[l].W.array() -=
            p.learning_rate * (mW[l].array() / c1) / ((vW[l].array() / c2).sqrt() + p.eps);
        mb[l] = p.beta1 * mb[l] + (1.0 - p.beta1) * gb[l];
        vb[l] = p.beta2 * vb[l] + (1.0 - p.beta2) * gb[l].cwiseAbs2();
        layers[l].b.array() -=
            p.learning_rate * (mb[l].array() / c1) / ((vb[l].array() / c2).sqrt() + p.eps);
      }
    }
    train_mse = sum / static_cast<double>(seen);
    const Eigen::MatrixXd& Xv = n_val > 0 ? Xval : Xtr;
    const double val =
        (forward_batch(layers, Xv) - Xv).squaredNorm() / static_cast<double>(Xv.rows() * Xv.cols());
    if (val < best_val) {
      best_val = val;
      best = layers;
      best_epoch = epoch;
    }
    if (progress) progress(epoch + 1, p.epochs, train_mse, val);
    if (epoch - best_epoch >= p.patience) {
      ++epoch;
      break;
    }
  }
  const std::size_t n_enc = p.hidden.size() + 1;
  std::vector<Layer> enc(best.begin(), best.begin() + static_cast<std::ptrdiff_t>(n_enc));
  std::vector<Layer> dec(best.begin() + static_cast<std::ptrdiff_t>(n_enc), best.end());
  Mlp menc(std::move(enc));
  // Latent box from the encodings of the whole data set.
  const auto L = static_cast<Eigen::Index>(p.latent);
  Eigen::MatrixXd Zs(N, L);
  std::array<double, kMaxWidth> z{};
  for (Eigen::Index i = 0; i < N; ++i) {
    std::array<double, kMaxWidth> x{};
    for (Eigen::Index j = 0; j < d; ++j) x[static_cast<std::size_t>(j)] = Xall(j, i);
    menc.forward({x.data(), static_cast<std::size_t>(d)}, {z.data(), p.latent});
    for (Eigen::Index k = 0; k < L; ++k) Zs(i, k) = z[static_cast<std::size_t>(k)];
  }
  Eigen::VectorXd lo, hi;
  latent_box(Zs, p.latent_margin, lo, hi);
  if (report != nullptr) {
    report->val_mse = best_val;
    report->train_mse = (forward_batch(best, Xtr) - Xtr).squaredNorm() /
                        static_cast<double>(Xtr.rows() * Xtr.cols());
    report->epochs_run = epoch;
    report->best_epoch = best_epoch + 1;
  }
  return Autoencoder(std::move(menc), Mlp(std::move(dec)), mu, s, lo, hi);
}

double reconstruction_mse(const LatentMap& map, const Eigen::MatrixXd& data,
                          const Eigen::VectorXd& scale) {
  const std::size_t d = map.param_dim();
  std::array<double, kMaxParamDim> th{}, rec{}, z{};
  double sum = 0.0;
  for (Eigen::Index i = 0; i < data.rows(); ++i) {
    for (std::size_t j = 0; j < d; ++j) th[j] = data(i, static_cast<Eigen::Index>(j));
    map.encode({th.data(), d}, {z.data(), map.latent_dim()});
    map.decode({z.data(), map.latent_dim()}, {rec.data(), d});
    for (std::size_t j = 0; j < d; ++j) {
      const double e = (rec[j] - th[j]) / scale(static_cast<Eigen::Index>(j));
      sum += e * e;
    }
  }
  return sum / static_cast<double>(static_cast<std::size_t>(data.rows()) * d);
}

}  // namespace exo::learning
