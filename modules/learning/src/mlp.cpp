#include "exo/learning/mlp.hpp"

#include <array>
#include <cmath>
#include <stdexcept>

namespace exo::learning {

Activation activation_from_string(const std::string& s) {
  if (s == "linear") return Activation::kLinear;
  if (s == "tanh") return Activation::kTanh;
  if (s == "relu") return Activation::kRelu;
  if (s == "sigmoid") return Activation::kSigmoid;
  throw std::invalid_argument("unknown activation '" + s + "' (linear|tanh|relu|sigmoid)");
}

const char* to_string(Activation a) noexcept {
  switch (a) {
    case Activation::kLinear:
      return "linear";
    case Activation::kTanh:
      return "tanh";
    case Activation::kRelu:
      return "relu";
    case Activation::kSigmoid:
      return "sigmoid";
  }
  return "?";
}

Mlp::Mlp(std::vector<Layer> layers) : layers_(std::move(layers)) {
  if (layers_.empty() || layers_.size() > kMaxLayers)
    throw std::invalid_argument("Mlp: 1.." + std::to_string(kMaxLayers) + " layers");
  for (std::size_t l = 0; l < layers_.size(); ++l) {
    const auto& L = layers_[l];
    if (L.W.rows() == 0 || L.W.cols() == 0 || static_cast<std::size_t>(L.W.rows()) > kMaxWidth ||
        static_cast<std::size_t>(L.W.cols()) > kMaxWidth || L.b.size() != L.W.rows())
      throw std::invalid_argument("Mlp: layer " + std::to_string(l) + " has a bad shape");
    if (l > 0 && L.W.cols() != layers_[l - 1].W.rows())
      throw std::invalid_argument("Mlp: layer " + std::to_string(l) + " does not chain");
  }
}

std::size_t Mlp::n_in() const noexcept {
  return layers_.empty() ? 0 : static_cast<std::size_t>(layers_.front().W.cols());
}
std::size_t Mlp::n_out() const noexcept {
  return layers_.empty() ? 0 : static_cast<std::size_t>(layers_.back().W.rows());
}

void Mlp::forward(std::span<const double> in, std::span<double> out) const noexcept {
  if (layers_.empty() || in.size() < n_in() || out.size() < n_out()) return;
  std::array<double, kMaxWidth> a{}, b{};
  for (std::size_t i = 0; i < n_in(); ++i) a[i] = in[i];
  for (const auto& L : layers_) {
    const auto rows = L.W.rows(), cols = L.W.cols();
    for (Eigen::Index r = 0; r < rows; ++r) {
      double acc = L.b(r);
      for (Eigen::Index c = 0; c < cols; ++c) acc += L.W(r, c) * a[static_cast<std::size_t>(c)];
      switch (L.act) {
        case Activation::kLinear:
          break;
        case Activation::kTanh:
          acc = std::tanh(acc);
          break;
        case Activation::kRelu:
          acc = acc > 0.0 ? acc : 0.0;
          break;
        case Activation::kSigmoid:
          acc = 1.0 / (1.0 + std::exp(-acc));
          break;
      }
      b[static_cast<std::size_t>(r)] = acc;
    }
    a = b;
  }
  for (std::size_t i = 0; i < n_out(); ++i) out[i] = a[i];
}

}  // namespace exo::learning
