#include "cli/commands.hpp"

#include <CLI/CLI.hpp>
#include <exception>
#include <functional>
#include <iostream>
#include <map>

#include "cli/scenario_options.hpp"
#include "io/error.hpp"
#include "tool/common.hpp"

namespace anpc::cli {

using tool::RunLost;

namespace {
// When no command was parsed: the first word that is not an option is an unknown command, or,
// with none, a command is missing (the options before a command are --help and --version only).
std::string without_command(const CLI::App& app, const CLI::ParseError& e, int argc, char** argv) {
  std::string names;
  for (const CLI::App* sub : app.get_subcommands({})) {
    names += (names.empty() ? "" : ", ") + sub->get_name();
  }
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    if (!word.empty() && word[0] != '-') {
      return "unknown command '" + word + "'; commands: " + names;
    }
  }
  if (dynamic_cast<const CLI::RequiredError*>(&e) != nullptr) {
    return "a command is required; commands: " + names;
  }
  return e.what();
}
}  // namespace

int run(int argc, char** argv) {
  CLI::App app{
      "anpc: adaptive neural predictive control of a differential-drive robot "
      "(Al-Araji, Abbod and Al-Raweshidy, IJSSST 12(3), 2011)"};
  app.set_version_flag("--version", std::string("anpc ") + ANPC_VERSION);
  app.require_subcommand(1);
  // In the order of a session: simulate the robot, identify it, track, then compare and sweep.
  std::map<std::string, Command> commands;
  commands["simulate"] = add_simulate(app);
  commands["identify"] = add_identify(app);
  commands["track"] = add_track(app);
  commands["compare"] = add_compare(app);
  commands["sweep"] = add_sweep(app);
  commands["study"] = add_study(app);
  commands["merge"] = add_merge(app);
  commands["reproduce"] = add_reproduce(app);
  commands["plot"] = add_plot(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) {
      return app.exit(e);
    }
    const std::string problem =
        app.get_subcommands().empty() ? without_command(app, e, argc, argv) : e.what();
    std::cerr << "anpc: " << problem << " (see anpc --help)\n";
    return 2;
  }
  const std::vector<std::string> args = arguments_of(argc, argv);
  try {
    for (auto* sub : app.get_subcommands()) commands.at(sub->get_name())(args);
  } catch (const RunLost& e) {
    std::cerr << "anpc: " << e.what() << "\n";
    return 3;
  } catch (const io::InputError& e) {
    std::cerr << "anpc: " << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "anpc: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "anpc: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace anpc::cli
