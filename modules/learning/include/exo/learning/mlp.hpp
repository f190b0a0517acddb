// A small fully connected network: a_l = act_l(W_l a_{l−1} + b_l). The forward pass of one
// sample is noexcept and allocation-free (two fixed stack buffers of kMaxWidth); training uses
// the batched functions below (which allocate, offline only).
#pragma once

#include <Eigen/Dense>
#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace exo::learning {

inline constexpr std::size_t kMaxWidth = 64;
inline constexpr std::size_t kMaxLayers = 16;

enum class Activation : int { kLinear = 0, kTanh = 1, kRelu = 2, kSigmoid = 3 };
Activation activation_from_string(const std::string& s);  // "linear|tanh|relu|sigmoid"
const char* to_string(Activation a) noexcept;

struct Layer {
  Eigen::MatrixXd W;  // out×in
  Eigen::VectorXd b;  // out
  Activation act = Activation::kLinear;
};

class Mlp {
 public:
  Mlp() = default;
  explicit Mlp(std::vector<Layer> layers);  // checks shapes and the fixed capacities

  std::size_t n_in() const noexcept;
  std::size_t n_out() const noexcept;
  const std::vector<Layer>& layers() const noexcept { return layers_; }
  std::vector<Layer>& layers() noexcept { return layers_; }

  // One sample, no allocation.
  void forward(std::span<const double> in, std::span<double> out) const noexcept;

 private:
  std::vector<Layer> layers_;
};

}  // namespace exo::learning
