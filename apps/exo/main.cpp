// exo: the firmware's one executable. `exo <command> --help` for each command.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>

#include "command.hpp"
#include "exo/core/config.hpp"

namespace exo::app {

std::vector<Command>& commands() {
  static std::vector<Command> c;
  return c;
}

std::string config_dir() {
  const char* env = std::getenv("EXO_CONFIG_DIR");
  return (env != nullptr && *env != '\0') ? std::string(env) : std::string(EXO_DEFAULT_CONFIG_DIR);
}

}  // namespace exo::app

namespace {
void usage() {
  auto cmds = exo::app::commands();
  std::sort(cmds.begin(), cmds.end(),
            [](const auto& a, const auto& b) { return std::strcmp(a.name, b.name) < 0; });
  std::printf("usage: exo <command> [options]\n\ncommands:\n");
  for (const auto& c : cmds) std::printf("  %-10s %s\n", c.name, c.help);
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0) {
    usage();
    return argc < 2 ? 2 : 0;
  }
  for (const auto& c : exo::app::commands()) {
    if (std::strcmp(c.name, argv[1]) == 0) {
      try {
        return c.fn(argc - 1, argv + 1);
      } catch (const exo::cfg::ConfigError& e) {
        std::fprintf(stderr, "exo %s: configuration error: %s\n", c.name, e.what());
        return 2;
      } catch (const std::exception& e) {
        std::fprintf(stderr, "exo %s: error: %s\n", c.name, e.what());
        return 1;
      }
    }
  }
  std::fprintf(stderr, "exo: unknown command '%s'\n", argv[1]);
  usage();
  return 2;
}
