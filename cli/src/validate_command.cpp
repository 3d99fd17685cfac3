// `uamp validate TASK.json`: check a task document and list every problem.

#include <iostream>
#include <string>

#include "command.h"
#include "task_input.h"

namespace uamp::cli {
namespace {

class ValidateCommand : public Command {
 public:
  CLI::App* Define(CLI::App& app) override {
    CLI::App* sub = app.add_subcommand("validate", "Check a task document and list every problem");
    sub->add_option("TASK", task_path_, "Task document (JSON, format uamp.task/1)")->required();
    sub->footer("Prints \"valid\" and exits 0, or lists every problem on stderr as\n"
                "\"pointer: message\" (one per line) and exits 2.");
    return sub;
  }

  int Run() override {
    if (!LoadTask(task_path_, std::cerr)) return kExitBadInput;
    std::cout << "valid\n";
    return kExitSuccess;
  }

 private:
  std::string task_path_;
};

}  // namespace

UAMP_REGISTER_COMMAND(ValidateCommand, 100)

}  // namespace uamp::cli
