#include "cli/commands.hpp"

#include <CLI/CLI.hpp>
#include <iostream>

namespace anpc::cli {
int run(int argc, char** argv) {
  CLI::App app{"anpc: adaptive neural predictive control for mobile robots"};
  app.set_version_flag("--version", ANPC_VERSION);
  CLI11_PARSE(app, argc, argv);
  return 0;
}
}  // namespace anpc::cli
