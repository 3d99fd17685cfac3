// `uamp simulate TASK.json PLAN.json [-o SIM.json]`: closed-loop simulation of a plan.

#include <iostream>
#include <optional>
#include <string>

#include "command.h"
#include "sim_summary.h"
#include "task_input.h"
#include "uamp/proto/sim_json.h"
#include "uamp/sim/simulate.h"

namespace uamp::cli {
namespace {

class SimulateCommand : public Command {
 public:
  CLI::App* Define(CLI::App& app) override {
    CLI::App* sub = app.add_subcommand("simulate", "Simulate a plan in closed loop (ODE physics, the controller)");
    sub->add_option("TASK", task_path_, "Task document (JSON, format uamp.task/1)")->required();
    sub->add_option("PLAN", plan_path_, "Plan of that task (JSON, format uamp.plan/1, from `uamp plan`)")
        ->required();
    sub->add_option("-o,--output", output_path_, "Where to write the simulation result (uamp.sim/1)")
        ->capture_default_str();
    sub->add_flag("--no-timing", no_timing_,
                  "Leave the wall-clock \"timing\" member out, so that the same inputs give an identical file");
    sub->footer("Prints a summary (one line per step: physical success, tracking errors, contact force),\n"
                "writes the result and exits 0 when every step succeeded physically, 1 when a step failed\n"
                "or the simulation diverged (the result is still written), 2 on bad input (including a\n"
                "plan that does not fit the task).");
    return sub;
  }

  int Run() override {
    std::optional<planner::Task> task = LoadTask(task_path_, std::cerr);
    if (!task) return kExitBadInput;
    const std::optional<planner::PlanResult> plan = LoadPlan(plan_path_, std::cerr);
    if (!plan) return kExitBadInput;
    const sim::SimulationResult result = sim::Simulate(*task, *plan, TerminalProgressContext());
    if (result.status == sim::SimulationStatus::kInvalidPlan ||
        result.status == sim::SimulationStatus::kInvalidTask) {
      std::cerr << "uamp simulate: " << sim::SimulationStatusName(result.status) << ": " << result.message
                << "\n";
      return kExitBadInput;
    }
    proto::SimulationJsonOptions options;
    options.include_timing = !no_timing_;
    if (!WriteTextFile(output_path_, proto::SimulationToJson(result, task->name, options),
                       "uamp simulate")) {
      return kExitBadInput;
    }
    PrintSimulationSummary(result, std::cout);
    std::cout << "simulation written to " << output_path_ << "\n";
    return result.status == sim::SimulationStatus::kSuccess ? kExitSuccess : kExitFailed;
  }

 private:
  std::string task_path_;
  std::string plan_path_;
  std::string output_path_ = "sim.json";
  bool no_timing_ = false;
};

}  // namespace

UAMP_REGISTER_COMMAND(SimulateCommand, 300)

}  // namespace uamp::cli
