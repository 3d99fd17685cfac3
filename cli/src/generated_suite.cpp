#include "generated_suite.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>
#include <vector>

#include "command.h"
#include "output_file.h"
#include "task_input.h"
#include "uamp/planner/ompl_seeds.h"
#include "uamp/planner/task_planner.h"
#include "uamp/proto/paths.h"
#include "uamp/proto/task.h"
#include "uamp/sim/simulate.h"

namespace uamp::cli {

namespace fs = std::filesystem;

planner::GeneratorTemplates LoadGeneratorTemplates(std::ostream& err) {
  planner::GeneratorTemplates templates;
  const std::string data = proto::DataDir();
  auto load = [&](const std::string& relative, const char* family) {
    std::ostringstream problems;
    std::optional<planner::Task> task = LoadTask(data + "/" + relative, problems);
    if (!task) {
      err << "uamp: the " << family << " template " << data << "/" << relative
          << " cannot be loaded:\n"
          << problems.str();
    }
    return task;
  };
  templates.cabinet = load("examples/cabinet.json", "cabinet, tables and goto");
  templates.drawer = load("examples/drawer.json", "drawer");
  templates.partnet_door = load("bench/generator/partnet_door.json", "partnet");
  return templates;
}

namespace {

// One task of the suite: how far it got and the planning time of each step.
struct Run {
  planner::GeneratedTask generated;
  bool planned = false;
  bool flown = false;
  std::string reason;  // why it failed ("plan: ..." or "flight: ..."), empty when it flew
  double planning_s = 0.0;
  std::vector<std::pair<std::string, double>> step_times_s;  // action, total planning time
};

Run PlanAndFly(planner::GeneratedTask generated) {
  Run run;
  run.generated = std::move(generated);
  if (!run.generated.task) {
    run.reason = "generate: " + run.generated.error;
    return run;
  }
  const planner::Task& task = *run.generated.task;
  planner::PlanResult plan;
  {
    const planner::ThreadOmplSeeds seeds(task.planner.seed);
    plan = planner::PlanTask(task);
  }
  run.planning_s = plan.planning_time_s;
  for (const planner::StepPlan& step : plan.steps) {
    if (step.status != planner::PlanStatus::kSkipped) {
      run.step_times_s.emplace_back(step.action, step.metrics.total_time_s);
    }
  }
  run.planned = plan.status == planner::PlanStatus::kSuccess;
  if (!run.planned) {
    run.reason = "plan: " + plan.message;
    return run;
  }
  const sim::SimulationResult flight = sim::Simulate(task, plan);
  run.flown = flight.status == sim::SimulationStatus::kSuccess;
  if (!run.flown) run.reason = "flight: " + flight.message;
  return run;
}

double Quantile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const double position = q * static_cast<double>(values.size() - 1);
  const std::size_t i = static_cast<std::size_t>(position);
  const double f = position - static_cast<double>(i);
  return i + 1 < values.size() ? values[i] * (1.0 - f) + values[i + 1] * f : values[i];
}

std::string Percent(int part, int whole) {
  char text[32];
  std::snprintf(text, sizeof text, "%.0f %%", whole > 0 ? 100.0 * part / whole : 0.0);
  return text;
}

std::string Seconds(double s) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3f", s);
  return text;
}

std::string CsvField(std::string text) {
  std::string out = "\"";
  for (char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string Markdown(const std::vector<Run>& runs, const GeneratedSuiteOptions& options,
                     double wall_s) {
  std::ostringstream md;
  md << "# Generated suite\n\n`uamp bench --suite generated --tasks " << options.tasks << " --seed "
     << options.seed << "`: " << runs.size() << " tasks (family k mod 5, task seed " << options.seed
     << " + k / 5), each planned with its own seed and flown in closed loop with the task's own "
        "simulation options; "
     << Seconds(wall_s) << " s wall with " << options.jobs << " job(s).\n\n";
  md << "| family | tasks | generated | planned | planned and flown | layouts rejected | median "
        "planning [s] |\n|---|---|---|---|---|---|---|\n";
  std::map<std::string, std::map<std::string, int>> reasons, rejections;
  std::map<std::string, std::map<std::string, std::vector<double>>> step_times;
  for (const char* family : planner::kGeneratedFamilies) {
    int total = 0, generated = 0, planned = 0, flown = 0, rejected = 0;
    std::vector<double> planning;
    for (const Run& run : runs) {
      if (run.generated.family != family) continue;
      ++total;
      generated += run.generated.task.has_value();
      planned += run.planned;
      flown += run.flown;
      rejected += static_cast<int>(run.generated.rejections.size());
      if (run.generated.task) planning.push_back(run.planning_s);
      if (!run.reason.empty()) ++reasons[family][planner::FailureGroup(run.reason)];
      for (const std::string& r : run.generated.rejections) {
        ++rejections[family][planner::FailureGroup(r)];
      }
      for (const auto& [action, s] : run.step_times_s) step_times[family][action].push_back(s);
    }
    if (total == 0) continue;
    md << "| " << family << " | " << total << " | " << generated << " | " << planned << " ("
       << Percent(planned, total) << ") | " << flown << " (" << Percent(flown, total) << ") | "
       << rejected << " | " << Seconds(Quantile(planning, 0.5)) << " |\n";
  }
  md << "\n## Planning time per step [s]\n\n| family | action | steps | median | p90 | max "
        "|\n|---|---|---|---|---|---|\n";
  for (const auto& [family, actions] : step_times) {
    for (const auto& [action, times] : actions) {
      md << "| " << family << " | " << action << " | " << times.size() << " | "
         << Seconds(Quantile(times, 0.5)) << " | " << Seconds(Quantile(times, 0.9)) << " | "
         << Seconds(*std::max_element(times.begin(), times.end())) << " |\n";
    }
  }
  md << "\n## Failure reasons (numbers replaced by #)\n\n";
  if (reasons.empty()) md << "None.\n";
  for (const auto& [family, groups] : reasons) {
    md << "- **" << family << "**\n";
    for (const auto& [reason, count] : groups) md << "  - " << count << " × " << reason << "\n";
  }
  md << "\n## Rejected layouts (each redrawn)\n\n";
  if (rejections.empty()) md << "None.\n";
  for (const auto& [family, groups] : rejections) {
    md << "- **" << family << "**\n";
    for (const auto& [reason, count] : groups) md << "  - " << count << " × " << reason << "\n";
  }
  return md.str();
}

std::string Csv(const std::vector<Run>& runs) {
  std::ostringstream csv;
  csv << "name,family,seed,generated,planned,flown,planning_s,step_times_s,reason,layout\n";
  for (const Run& run : runs) {
    std::string times;
    for (const auto& [action, s] : run.step_times_s) {
      times += (times.empty() ? "" : " ") + action + ":" + Seconds(s);
    }
    const std::string name = run.generated.task
                                 ? run.generated.task->name
                                 : run.generated.family + "_" + std::to_string(run.generated.seed);
    csv << name << "," << run.generated.family << "," << run.generated.seed << ","
        << (run.generated.task ? 1 : 0) << "," << run.planned << "," << run.flown << ","
        << Seconds(run.planning_s) << "," << CsvField(times) << "," << CsvField(run.reason) << ","
        << CsvField(run.generated.description) << "\n";
  }
  return csv.str();
}

bool Write(const fs::path& path, const std::string& text) {
  const std::optional<std::string> error = WriteFileAtomically(path.string(), text);
  if (error) std::cerr << "uamp bench: cannot write " << *error << "\n";
  return !error;
}

}  // namespace

int RunGeneratedSuite(const GeneratedSuiteOptions& options) {
  const planner::GeneratorTemplates templates = LoadGeneratorTemplates(std::cerr);
  if (!CreateOutputFolder(options.out, "uamp bench", std::cerr) ||
      !CreateOutputFolder((fs::path(options.out) / "tasks").string(), "uamp bench", std::cerr)) {
    return kExitBadInput;
  }
  const auto start = std::chrono::steady_clock::now();
  std::vector<Run> runs(static_cast<std::size_t>(options.tasks));
  std::atomic<int> next{0}, done{0};
  std::mutex print;
  auto worker = [&]() {
    for (int k = next++; k < options.tasks; k = next++) {
      Run run = PlanAndFly(planner::GenerateSuiteTask(templates, options.seed, k));
      if (run.generated.task) {
        Write(fs::path(options.out) / "tasks" / (run.generated.task->name + ".json"),
              proto::TaskToJson(*run.generated.task));
      }
      const std::lock_guard<std::mutex> lock(print);
      std::fprintf(stderr, "[%d/%d] %s_%u: %s\n", ++done, options.tasks,
                   run.generated.family.c_str(), static_cast<unsigned>(run.generated.seed),
                   run.reason.empty() ? "planned and flown" : run.reason.substr(0, 160).c_str());
      runs[static_cast<std::size_t>(k)] = std::move(run);
    }
  };
  std::vector<std::thread> threads;
  for (int j = 0; j < std::max(1, options.jobs); ++j) threads.emplace_back(worker);
  for (std::thread& t : threads) t.join();
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  const std::string md = Markdown(runs, options, wall_s);
  const bool ok = Write(fs::path(options.out) / "generated.md", md) &&
                  Write(fs::path(options.out) / "generated.csv", Csv(runs));
  std::cout << md.substr(0, md.find("\n## "));
  return ok ? kExitSuccess : kExitBadInput;
}

}  // namespace uamp::cli
