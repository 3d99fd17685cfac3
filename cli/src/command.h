#pragma once

// Subcommands of `uamp`. Each lives in its own src/<name>_command.cpp: a Command subclass registered with
// UAMP_REGISTER_COMMAND(Class, order); main.cpp knows none of them by name.

#include <CLI/CLI.hpp>
#include <memory>
#include <vector>

namespace uamp::cli {

/// Exit status of every command (docs: /work/shared/spec/protocol.md, "Exit status").
inline constexpr int kExitSuccess = 0;
inline constexpr int kExitFailed = 1;    ///< The plan or the simulation failed; a result was still written.
inline constexpr int kExitBadInput = 2;  ///< Bad input or usage; the message is on stderr.

class Command {
 public:
  virtual ~Command() = default;
  /// Adds the subcommand (name, description, options bound to members) to `app` and returns it.
  virtual CLI::App* Define(CLI::App& app) = 0;
  /// Runs the command after a successful parse in which its subcommand was given; returns the exit status.
  /// Reports bad input on stderr and returns kExitBadInput instead of throwing.
  virtual int Run() = 0;
};

using CommandFactory = std::unique_ptr<Command> (*)();

/// Registers a command; `order` sorts the commands in `uamp --help`. Returns true (for static init).
bool RegisterCommand(int order, CommandFactory factory);

/// One instance of every registered command, in `order`.
std::vector<std::unique_ptr<Command>> MakeCommands();

}  // namespace uamp::cli

/// Registers `Class` (default-constructible Command) at static-initialisation time. Use it inside
/// namespace uamp::cli, after the class.
#define UAMP_REGISTER_COMMAND(Class, order)                                              \
  namespace {                                                                            \
  [[maybe_unused]] const bool kRegistered##Class = ::uamp::cli::RegisterCommand(         \
      order, []() -> std::unique_ptr<::uamp::cli::Command> { return std::make_unique<Class>(); }); \
  }
