#pragma once

// The one-screen summary of a plan that `uamp plan` and `uamp plan-and-simulate` print.

#include <ostream>
#include <string>

#include "uamp/model/plan.h"

namespace uamp::cli {

/// One line per step (index, action, status, sampling and optimisation time, duration, path
/// length, clearance, chain error), then the totals and, for a failure, the reason.
void PrintPlanSummary(const planner::PlanResult& plan, const std::string& task_name,
                      std::ostream& out);

}  // namespace uamp::cli
