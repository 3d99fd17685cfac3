// `uamp plan TASK.json [-o PLAN.json]`: plan every step and write the plan document.

#include <cstdio>
#include <optional>
#include <iostream>
#include <string>

#include "command.h"
#include "output_file.h"
#include "plan_summary.h"
#include "progress.h"
#include "task_input.h"
#include "uamp/planner/task_planner.h"
#include "uamp/proto/plan.h"

namespace uamp::cli {
namespace {

class PlanCommand : public Command {
 public:
  CLI::App* Define(CLI::App& app) override {
    CLI::App* sub = app.add_subcommand("plan", "Plan every step of a task");
    sub->add_option("TASK", task_path_, "Task document (JSON, format uamp.task/1)")->required();
    sub->add_option("-o,--output", output_path_, "Where to write the plan (uamp.plan/1)")
        ->capture_default_str();
    sub->add_flag("--no-timing", no_timing_,
                  "Leave the wall-clock \"timing\" members out of the plan, so that the same task "
                  "and seed give an identical file");
    sub->footer("Prints a summary (one line per step), writes the plan and exits 0 when every step\n"
                "was planned, 1 when a step failed (the plan is still written, with the failing\n"
                "step and the reason), 2 on bad input.");
    return sub;
  }

  int Run() override {
    std::optional<planner::Task> task = LoadTask(task_path_, std::cerr);
    if (!task) return kExitBadInput;
    planner::PlanningContext context;
    const planner::PlanResult plan = [&] {
      // On a terminal: the elapsed time and the steps done so far, on one line of stderr.
      Progress progress("planning " + task->name);
      const int total = static_cast<int>(task->steps.size());
      if (total > 0) progress.Set("step 1/" + std::to_string(total));
      context.on_step = [&progress](int step, int total_steps, const planner::StepPlan& done) {
        std::string status = "step " + std::to_string(step + 1) + "/" + std::to_string(total_steps) + " " +
                             done.action + ": " + planner::PlanStatusName(done.status);
        if (step + 1 < total_steps) status += ", planning step " + std::to_string(step + 2);
        progress.Set(std::move(status));
      };
      return planner::PlanTask(*task, context);
    }();
    proto::PlanJsonOptions options;
    options.include_timing = !no_timing_;
    if (const std::optional<std::string> error =
            WriteFileAtomically(output_path_, proto::PlanToJson(plan, task->name, options))) {
      std::cerr << "uamp plan: cannot write " << *error << "\n";
      return kExitBadInput;
    }
    PrintPlanSummary(plan, task->name, std::cout);
    std::cout << "plan written to " << output_path_ << "\n";
    return plan.status == planner::PlanStatus::kSuccess ? kExitSuccess : kExitFailed;
  }

 private:
  std::string task_path_;
  std::string output_path_ = "plan.json";
  bool no_timing_ = false;
};

}  // namespace

UAMP_REGISTER_COMMAND(PlanCommand, 200)

}  // namespace uamp::cli
