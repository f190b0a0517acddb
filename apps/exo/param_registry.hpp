// Loaders that `exo params` describes. Each config file's loader registers a describe function
// that asks for every spec of that file (on an empty schema document), so the parameter table
// in docs/parameters.md is generated from the same specs that load and validate the files.
#pragma once

#include <vector>

#include "exo/core/config.hpp"

namespace exo::app {

struct ParamLoader {
  const char* file;  // e.g. "config/control.toml"
  void (*describe)(exo::cfg::Section& root);
};

inline std::vector<ParamLoader>& param_loaders() {
  static std::vector<ParamLoader> v;
  return v;
}

struct ParamRegistrar {
  ParamRegistrar(const char* file, void (*fn)(exo::cfg::Section&)) {
    param_loaders().push_back({file, fn});
  }
};

}  // namespace exo::app
