// `uamp execute TASK [--output DIR] ...`: plan, fly step by step with monitoring, replan from the
// simulated world state when a step fails or its expected start state no longer holds; writes
// exec.json (uamp.exec/1), plan.json, sim.json, timeseries.csv and report.html into DIR.

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>

#include "command.h"
#include "output_file.h"
#include "sim_summary.h"
#include "task_input.h"
#include "uamp/exec/execute.h"
#include "uamp/model_io/urdf.h"
#include "uamp/proto/exec_json.h"
#include "uamp/proto/plan.h"
#include "uamp/proto/sim_json.h"
#include "uamp/report/report.h"

namespace uamp::cli {
namespace {

class ExecuteCommand : public Command {
 public:
  CLI::App* Define(CLI::App& app) override {
    CLI::App* sub = app.add_subcommand(
        "execute",
        "Execute a task in closed loop: plan, fly step by step with monitoring, replan from the "
        "simulated world state when a step fails (the task is never started over)");
    sub->add_option(
        "TASK", task_path_,
        "Task document (JSON, format uamp.task/1); default: the bundled examples/cabinet.json");
    sub->add_option("--output,--out", out_dir_,
                    "Folder for exec.json, plan.json, sim.json, timeseries.csv and report.html "
                    "(created if needed)")
        ->capture_default_str();
    sub->add_option("--max-replans-per-step", options_.max_replans_per_step,
                    "Replans allowed for any one task step (a task with goals: for any one action), "
                    "0.." + std::to_string(exec::kMaxReplansPerStep) +
                        " (0: no replanning, a failed step ends the execution)")
        ->capture_default_str();
    sub->add_option("--replan-budget-s", options_.replan_budget_s,
                    "Planning time [s] all replans together may use, (0, 86400]")
        ->capture_default_str();
    sub->add_flag(
        "--no-timing", no_timing_,
        "Write the wall-clock fields (planning and replan times, real-time factor) as 0 or leave "
        "them out: identical files for identical inputs and seeds");
    sub->footer(
        "Monitoring: during a step (the grasp failed or slipped, the base ran more than 0.15 m off\n"
        "its reference, an object or object joint the step does not manipulate moved), after it (its\n"
        "physical check) and before the next one (its expected start state: objects within 2 cm and\n"
        "0.2 rad, joints within 0.1 rad or 2 cm, the same object held). A task with steps replans\n"
        "its remaining steps from the measured state, with recovery steps for a lost effect (a door\n"
        "pushed back) or a lost grasp; a task with goals replans from its goals (a new symbolic plan\n"
        "from the facts that hold now). The flight resumes once a replan's first step is planned\n"
        "(latency_s).\n"
        "Faults to try it with: the task's simulation.faults (proto/README.md, \"Faults\").\n"
        "Exits 0 when every step was done, 1 when the execution failed (the files are still written),\n"
        "2 on bad input.");
    return sub;
  }

  int Run() override {
    constexpr const char* kCommand = "uamp execute";
    try {
      exec::ValidateExecutionOptions(options_);
    } catch (const std::invalid_argument& e) {
      std::cerr << kCommand << ": " << e.what() << "\n";
      return kExitBadInput;
    }
    if (task_path_.empty()) task_path_ = planner::PackageRoot() + "/examples/cabinet.json";
    std::optional<planner::Task> task = LoadTask(task_path_, std::cerr);
    if (!task) return kExitBadInput;
    if (!CreateOutputFolder(out_dir_, kCommand, std::cerr)) return kExitBadInput;
    exec::ExecutionContext context;
    if (isatty(STDERR_FILENO) != 0) {
      context.on_event = [](const exec::ExecutionEvent& e) {
        if (e.kind == "replanning") {
          std::fprintf(stderr, "[t = %.2f s] replanning from step %d: %s\n", e.time_s, e.task_step,
                       e.message.c_str());
        } else if (e.kind == "step_finished" && !e.success) {
          std::fprintf(stderr, "[t = %.2f s] step %d (%s) failed: %s\n", e.time_s, e.task_step,
                       e.action.c_str(), e.message.c_str());
        }
      };
    }
    const exec::ExecutionResult result = exec::Execute(*task, options_, context);
    const std::filesystem::path dir(out_dir_);
    const std::string exec_path = (dir / "exec.json").string();
    const std::string plan_path = (dir / "plan.json").string();
    const std::string sim_path = (dir / "sim.json").string();
    const std::string csv_path = (dir / "timeseries.csv").string();
    const std::string report_path = (dir / "report.html").string();
    proto::PlanJsonOptions plan_options;
    plan_options.include_timing = !no_timing_;
    proto::SimulationJsonOptions sim_options;
    sim_options.include_timing = !no_timing_;
    proto::ExecJsonOptions exec_options;
    exec_options.include_timing = !no_timing_;
    if (!WriteTextFile(plan_path, proto::PlanToJson(result.plan, task->name, plan_options),
                       kCommand) ||
        !WriteTextFile(exec_path, proto::ExecutionToJson(result, task->name, exec_options),
                       kCommand)) {
      return kExitBadInput;
    }
    const bool flown = !result.simulation.steps.empty();
    std::vector<std::string> written = {exec_path, plan_path};
    if (flown) {
      if (!WriteTextFile(sim_path,
                         proto::SimulationToJson(result.simulation, task->name, sim_options),
                         kCommand)) {
        return kExitBadInput;
      }
      std::ostringstream csv;
      proto::WriteTimeSeriesCsv(result.simulation.timeseries, csv);
      if (!WriteTextFile(csv_path, csv.str(), kCommand)) return kExitBadInput;
      report::ReportOptions report_options;
      for (const exec::ReplanMark& m : exec::ReplanMarks(result)) {
        report_options.events.push_back({m.time_s, m.label, m.detail, m.ok});
      }
      try {
        const std::string page =
            report::RenderReport(exec::FlownTask(*task, result), exec::FlownPlan(result),
                                 &result.simulation, report_options);
        if (!WriteTextFile(report_path, page, kCommand)) return kExitBadInput;
      } catch (const std::exception& e) {
        std::cerr << kCommand << ": cannot render the report: " << e.what() << "\n";
        return kExitFailed;
      }
      written.insert(written.end(), {sim_path, csv_path, report_path});
    }
    PrintSummary(result, std::cout);
    std::cout << "wrote";
    for (std::size_t i = 0; i < written.size(); ++i) std::cout << (i ? ", " : " ") << written[i];
    std::cout << "\n";
    return result.status == exec::ExecutionStatus::kSuccess ? kExitSuccess : kExitFailed;
  }

 private:
  void PrintSummary(const exec::ExecutionResult& result, std::ostream& out) const {
    out << "#   step action     plan ok   t [s]    outcome\n";
    for (const exec::Attempt& a : result.attempts) {
      char line[160];
      std::snprintf(line, sizeof line, "%-3d %-4d %-10s %-4d %-4s %7.2f  ", a.flown, a.task_step,
                    a.action.c_str(), a.plan, a.success ? "yes" : "no", a.start_s);
      out << line << a.outcome;
      if (a.cut_short)
        out << " (cut short: " << a.monitor << ")";
      else if (!a.success)
        out << " (" << a.message << ")";
      else if (!a.observation.empty())
        out << " (" << a.observation << ")";
      out << "\n";
    }
    for (const exec::Replan& r : result.replans) {
      char line[200];
      std::snprintf(line, sizeof line, "replan %d after attempt %d at t = %.2f s (%s): %s", r.index,
                    r.after_flown, r.time_s, r.trigger.c_str(), r.status.c_str());
      out << line;
      if (!r.steps.empty() && r.status == "success") {
        if (r.mode == "goals") {
          out << ", " << r.steps.size() << " steps derived from the goals";
        } else {
          out << ", " << r.steps.size() << " steps (" << r.recovery_steps << " recovery)";
        }
        if (!no_timing_) {
          std::snprintf(line, sizeof line, "; waited %.3f s, planned in %.3f s", r.latency_s,
                        r.planning_time_s);
          out << line;
        }
      }
      if (r.status != "success" && !r.message.empty()) out << ": " << r.message;
      out << "\n";
    }
    out << "execution: " << exec::ExecutionStatusName(result.status) << ": " << result.message
        << "\n";
  }

  std::string task_path_;
  std::string out_dir_ = "uamp-exec";
  exec::ExecutionOptions options_;
  bool no_timing_ = false;
};

}  // namespace

UAMP_REGISTER_COMMAND(ExecuteCommand, 315)

}  // namespace uamp::cli
