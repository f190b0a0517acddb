// The trained model: everything `exo train` produces and the run time needs, in one versioned,
// checksummed binary file.
//
// File layout (little-endian):
//   0   8  magic "EXOMODEL"
//   8   4  u32 format version (kModelVersion)
//   12  4  u32 CRC-32 (IEEE 802.3, zlib's) of the payload
//   16  8  u64 payload size in bytes
//   24  …  payload: config text, DMP parameters, data set D, GPR hyperparameters, autoencoder
//          (layers, normalisation, latent box), PCA map, identity box, training figures.
// load_model() refuses a wrong magic, another version, a size mismatch (truncated or padded),
// a CRC mismatch (corrupted) or inconsistent shapes, with a ModelError naming file and problem.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "exo/learning/autoencoder.hpp"
#include "exo/learning/dataset.hpp"
#include "exo/learning/gpr.hpp"
#include "exo/learning/pca_map.hpp"

namespace exo::learning {

inline constexpr std::uint32_t kModelVersion = 1;

class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ModelDmp {  // the [dmp] parameters the weights were fitted with
  std::size_t n_basis = 25;
  double alpha_z = 4.0, beta_z = 1.0, width = 5.0;
};

struct Model {
  std::string config_name;  // path of the training config
  std::string config_text;  // its full text
  std::string dmp_config_text;
  ModelDmp dmp;
  Dataset dataset;  // D: real demonstrations (GPR training set)
  Gpr gpr;          // q = (A, f) -> [θ | goal]
  Autoencoder ae;
  PcaMap pca;  // same latent size, fitted on the same synthetic data
  IdentityMap identity;
  AeTrainReport ae_report;
  double pca_val_mse = 0.0;
  std::vector<double> table1_L, table1_mse;  // filled by a latent sweep

  // The map PI²-CMA searches in: "ae", "pca" or "identity".
  const LatentMap& map(const std::string& kind) const;
};

void save_model(const Model& m, const std::filesystem::path& path);
Model load_model(const std::filesystem::path& path);

// CRC-32 (reflected polynomial 0xEDB88320, init and xor-out 0xFFFFFFFF), as zlib's crc32().
std::uint32_t crc32(const unsigned char* data, std::size_t n) noexcept;

}  // namespace exo::learning
