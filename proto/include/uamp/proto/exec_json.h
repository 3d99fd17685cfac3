#pragma once

/// @file
/// The execution document `uamp.exec/1` (schema proto/schema/exec.schema.json; proto/README.md,
/// "Execution result"): the execution's status and bounds, every attempt (the flown step, the task
/// step it stood for, which plan it came from, its physical check, what the monitor and the start
/// check observed, the measured world at its end), every replan (trigger, what was seen, the
/// planned steps, planning time and outcome) and the faults as they acted. The plan and the whole
/// flight are the `uamp.plan/1` and `uamp.sim/1` documents written beside it.
/// Timing fields (wall clock, not reproducible): each replan's `planning_time_s` and the totals'
/// `replan_time_s`; ExecJsonOptions::include_timing = false writes them as 0, so two runs of the
/// same inputs and seeds give the same document byte for byte.

#include <string>

#include "uamp/exec/execute.h"

namespace uamp::proto {

inline constexpr const char* kExecutionFormat = "uamp.exec/1";

struct ExecJsonOptions {
  int indent = 1;              ///< Spaces per level; -1 writes one line.
  bool include_timing = true;  ///< false: the timing fields are written as 0.
};

std::string ExecutionToJson(const exec::ExecutionResult& result, const std::string& task_name,
                            const ExecJsonOptions& options = {});

}  // namespace uamp::proto
