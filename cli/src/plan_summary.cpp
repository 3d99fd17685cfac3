#include "plan_summary.h"

#include <cstdio>

namespace uamp::cli {

void PrintPlanSummary(const planner::PlanResult& plan, const std::string& task_name,
                      std::ostream& out) {
  char line[256];
  out << "task " << task_name << ": " << planner::PlanStatusName(plan.status) << "\n";
  std::snprintf(line, sizeof(line), "%-3s %-10s %-12s %9s %9s %8s %8s %9s %9s\n", "#", "action",
                "status", "sample s", "optim s", "dur s", "length", "clear m", "chain");
  out << line;
  for (std::size_t i = 0; i < plan.steps.size(); ++i) {
    const planner::StepPlan& s = plan.steps[i];
    const planner::StepMetrics& m = s.metrics;
    std::snprintf(line, sizeof(line), "%-3zu %-10s %-12s %9.3f %9.3f %8.2f %8.3f %9.4f %9.1e\n", i,
                  s.action.c_str(), planner::PlanStatusName(s.status), m.sampling_time_s,
                  m.optimization_time_s, m.duration_s, m.path_length, m.min_clearance_m,
                  m.max_chain_error);
    out << line;
  }
  std::snprintf(line, sizeof(line),
                "planning %.3f s (sampling %.3f s, optimisation %.3f s); trajectory %.2f s\n",
                plan.planning_time_s, plan.sampling_time_s, plan.optimization_time_s,
                plan.duration_s);
  out << line;
  if (plan.goal_planning) {
    // A goal task: each symbolic plan tried, and the derived step each planned step came from.
    const planner::GoalPlanning& g = *plan.goal_planning;
    for (std::size_t k = 0; k < g.attempts.size(); ++k) {
      const planner::GoalAttempt& a = g.attempts[k];
      out << "symbolic plan " << k << " (" << a.actions.size() << " actions): "
          << (a.accepted
                  ? "accepted"
                  : "rejected at step " + std::to_string(a.failed_step) + ", " + a.failed_fact)
          << "\n";
      if (a.accepted) {
        for (std::size_t i = 0; i < a.actions.size(); ++i)
          out << "  " << i << " " << a.actions[i] << "\n";
      }
    }
    if (!g.unreachable.empty()) out << g.unreachable << "\n";
  }
  for (const std::string& w : plan.warnings) out << "warning: " << w << "\n";
  if (plan.status != planner::PlanStatus::kSuccess) out << plan.message << "\n";
}

}  // namespace uamp::cli
