// uamp_render_report TASK.json PLAN.json [--simulate] -o REPORT.html: the report page of a task's
// plan and (with --simulate) of its closed-loop simulation, as `uamp plan-and-simulate` writes it.
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>

#include "uamp/proto/plan.h"
#include "uamp/proto/task.h"
#include "uamp/report/report.h"
#include "uamp/sim/simulate.h"

namespace {
std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}
}  // namespace

int main(int argc, char** argv) {
  std::string task_path, plan_path, out_path;
  bool simulate = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-o" && i + 1 < argc) {
      out_path = argv[++i];
    } else if (a == "--simulate") {
      simulate = true;
    } else if (task_path.empty()) {
      task_path = a;
    } else if (plan_path.empty()) {
      plan_path = a;
    } else {
      std::cerr << "usage: uamp_render_report TASK.json PLAN.json [--simulate] -o REPORT.html\n";
      return 2;
    }
  }
  if (task_path.empty() || plan_path.empty() || out_path.empty()) {
    std::cerr << "usage: uamp_render_report TASK.json PLAN.json [--simulate] -o REPORT.html\n";
    return 2;
  }
  try {
    const uamp::proto::TaskParseResult parsed = uamp::proto::ParseTaskFile(task_path);
    if (!parsed.ok()) {
      for (const auto& p : parsed.problems)
        std::cerr << task_path << ": " << p.pointer << ": " << p.message << "\n";
      return 2;
    }
    const uamp::planner::PlanResult plan = uamp::proto::PlanFromJson(ReadFile(plan_path));
    std::optional<uamp::sim::SimulationResult> simulation;
    if (simulate) simulation = uamp::sim::Simulate(*parsed.task, plan);
    const std::string page = uamp::report::RenderReport(
        *parsed.task, plan, simulation ? &*simulation : nullptr);
    std::ofstream(out_path, std::ios::binary) << page;
    std::cout << out_path << ": " << page.size() << " bytes\n";
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
