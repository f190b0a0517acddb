// `exo params`: print the generated parameter table (Markdown) of every registered loader.
#include <cstdio>

#include "command.hpp"
#include "exo/core/config.hpp"
#include "param_registry.hpp"

namespace {
int cmd_params(int, char**) {
  exo::cfg::SchemaRecorder rec;
  for (const auto& entry : exo::app::param_loaders()) {
    auto doc = exo::cfg::Document::schema(rec);
    auto root = doc.root();
    entry.describe(root);
  }
  std::fputs(rec.markdown().c_str(), stdout);
  return 0;
}
}  // namespace
EXO_COMMAND("params", "print the parameter table (key, unit, range, default, source)", cmd_params);
