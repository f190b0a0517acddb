// `exo params`: print the generated parameter table (Markdown) of every registered loader.
#include <algorithm>
#include <cstdio>
#include <cstring>

#include "command.hpp"
#include "exo/core/config.hpp"
#include "param_registry.hpp"

namespace {
int cmd_params(int, char**) {
  exo::cfg::SchemaRecorder rec;
  // By file name: the registrars run in static-initialisation order, which depends on how the
  // sources are linked (and batched by a unity build); the table must not.
  auto loaders = exo::app::param_loaders();
  std::stable_sort(loaders.begin(), loaders.end(),
                   [](const auto& a, const auto& b) { return std::strcmp(a.file, b.file) < 0; });
  for (const auto& entry : loaders) {
    auto doc = exo::cfg::Document::schema(rec);
    auto root = doc.root();
    entry.describe(root);
  }
  std::fputs(rec.markdown().c_str(), stdout);
  return 0;
}
}  // namespace
EXO_COMMAND("params", "print the parameter table (key, unit, range, default, source)", cmd_params);
