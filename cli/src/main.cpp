// `uamp`: plan, simulate and check manipulation tasks for aerial manipulators.

#include <CLI/CLI.hpp>
#include <iostream>
#include <string>
#include <utility>
#include <vector>

#include "command.h"
#include "uamp/proto/task.h"

int main(int argc, char** argv) {
  using uamp::cli::kExitBadInput;
  using uamp::cli::kExitFailed;
  CLI::App app{"uamp: sequential manipulation planning for over-actuated aerial manipulators", "uamp"};
  app.set_version_flag("--version", std::string("uamp ") + UAMP_VERSION + " (task format " +
                                        uamp::proto::kTaskFormat + ")");
  app.require_subcommand(1);
  app.footer("Exit status: 0 success, 1 the plan or the simulation failed, 2 bad input or usage.\n"
             "Run `uamp COMMAND --help` for a command's options.");

  std::vector<std::unique_ptr<uamp::cli::Command>> commands = uamp::cli::MakeCommands();
  std::vector<std::pair<CLI::App*, uamp::cli::Command*>> subcommands;
  for (const auto& command : commands) subcommands.emplace_back(command->Define(app), command.get());

  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {  // --help, --help-all, --version
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitBadInput;
  }
  for (const auto& [subcommand, command] : subcommands) {
    if (subcommand->parsed()) {
      try {
        return command->Run();
      } catch (const std::exception& error) {
        std::cerr << "uamp " << subcommand->get_name() << ": internal error: " << error.what() << "\n";
        return kExitFailed;
      }
    }
  }
  std::cerr << app.help();
  return kExitBadInput;
}
