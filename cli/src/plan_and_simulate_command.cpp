// `uamp plan-and-simulate [TASK.json] [--out DIR]`: plan, then simulate the plan; writes plan.json, sim.json
// and timeseries.csv (and the report page) into DIR.

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <sstream>
#include <iostream>
#include <string>

#include "command.h"
#include "output_file.h"
#include "plan_summary.h"
#include "sim_summary.h"
#include "task_input.h"
#include "uamp/planner/task_planner.h"
#include "uamp/model_io/urdf.h"
#include "uamp/proto/plan.h"
#include "uamp/proto/sim_json.h"
#include "uamp/report/report.h"
#include "uamp/sim/simulate.h"

namespace uamp::cli {
namespace {

class PlanAndSimulateCommand : public Command {
 public:
  CLI::App* Define(CLI::App& app) override {
    CLI::App* sub = app.add_subcommand("plan-and-simulate", "Plan a task, then simulate the plan in closed loop");
    sub->add_option("TASK", task_path_,
                    "Task document (JSON, format uamp.task/1); default: the bundled examples/cabinet.json");
    sub->add_option("--out", out_dir_, "Folder for plan.json, sim.json, timeseries.csv and report.html (created if needed)")
        ->capture_default_str();
    sub->footer("Exits 0 when the plan and every simulated step succeeded, 1 when planning or the\n"
                "simulation failed (the files are still written), 2 on bad input.");
    return sub;
  }

  int Run() override {
    if (task_path_.empty()) task_path_ = planner::PackageRoot() + "/examples/cabinet.json";
    std::optional<planner::Task> task = LoadTask(task_path_, std::cerr);
    if (!task) return kExitBadInput;
    if (!CreateOutputFolder(out_dir_, "uamp plan-and-simulate", std::cerr)) return kExitBadInput;
    const bool terminal = isatty(STDERR_FILENO) != 0;
    planner::PlanningContext planning;
    if (terminal) {
      planning.on_step = [](int step, int total, const planner::StepPlan& plan) {
        std::fprintf(stderr, "\r[plan %d/%d] %-10s %-12s", step + 1, total, plan.action.c_str(),
                     planner::PlanStatusName(plan.status));
        if (step + 1 == total) std::fprintf(stderr, "\n");
      };
    }
    const planner::PlanResult plan = planner::PlanTask(*task, planning);
    const std::filesystem::path dir(out_dir_);
    const std::string plan_path = (dir / "plan.json").string();
    const std::string sim_path = (dir / "sim.json").string();
    const std::string csv_path = (dir / "timeseries.csv").string();
    constexpr const char* kCommand = "uamp plan-and-simulate";
    if (!WriteTextFile(plan_path, proto::PlanToJson(plan, task->name), kCommand)) {
      return kExitBadInput;
    }
    PrintPlanSummary(plan, task->name, std::cout);
    const sim::SimulationResult result = sim::Simulate(*task, plan, TerminalProgressContext());
    if (!WriteTextFile(sim_path, proto::SimulationToJson(result, task->name), kCommand)) {
      return kExitBadInput;
    }
    {
      std::ostringstream csv;
      proto::WriteTimeSeriesCsv(result.timeseries, csv);
      if (!WriteTextFile(csv_path, csv.str(), kCommand)) return kExitBadInput;
    }
    // The self-contained replay and plots page.
    const std::string report_path = (dir / "report.html").string();
    try {
      if (!WriteTextFile(report_path, report::RenderReport(*task, plan, &result), kCommand)) {
        return kExitBadInput;
      }
    } catch (const std::exception& e) {
      std::cerr << "uamp plan-and-simulate: cannot render the report: " << e.what() << "\n";
      return kExitFailed;
    }
    PrintSimulationSummary(result, std::cout);
    std::cout << "wrote " << plan_path << ", " << sim_path << ", " << csv_path << ", " << report_path
              << "\n";
    const bool ok = plan.status == planner::PlanStatus::kSuccess &&
                    result.status == sim::SimulationStatus::kSuccess;
    return ok ? kExitSuccess : kExitFailed;
  }

 private:
  std::string task_path_;
  std::string out_dir_ = "uamp-out";
};

}  // namespace

UAMP_REGISTER_COMMAND(PlanAndSimulateCommand, 310)

}  // namespace uamp::cli
