// Subcommand registry for the `exo` executable. Each cmd_<name>.cpp registers itself with
// EXO_COMMAND so that adding a subcommand touches one file only.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace exo::app {

// argv[0] is the subcommand name; returns the process exit code.
using CommandFn = int (*)(int argc, char** argv);

struct Command {
  const char* name;
  const char* help;
  CommandFn fn;
};

std::vector<Command>& commands();

struct Registrar {
  Registrar(const char* name, const char* help, CommandFn fn) {
    commands().push_back({name, help, fn});
  }
};

// Directory holding the default config files (overridable with $EXO_CONFIG_DIR).
std::string config_dir();

}  // namespace exo::app

#define EXO_COMMAND(name, help, fn) \
  static const ::exo::app::Registrar exo_registrar_##fn { name, help, fn }
