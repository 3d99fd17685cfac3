#pragma once

// Reading the JSON files of any command (tasks, plans): prints what is wrong on stderr.

#include <optional>
#include <ostream>
#include <string>

#include "uamp/model/plan.h"
#include "uamp/model/task.h"
#include "uamp/proto/json.h"

namespace uamp::cli {

/// A file that is not JSON, GNU style so that editors jump there:
/// "<path>:<line>:<column>: not valid JSON (at <pointer>): <reason>", without " (at ...)" at the
/// top level (columns in bytes, json.h).
std::string SyntaxErrorLine(const std::string& path, const proto::JsonSyntaxError& error);

/// Parses and validates the task file at `path`. On problems writes them to `err`, one per line as
/// "pointer: message" (a problem with the whole file as "<path>: message", a file that is not JSON
/// as SyntaxErrorLine), and returns nullopt. Warnings (e.g. a URDF's missing mesh) go to `err` as
/// "warning: pointer: message" and do not fail.
std::optional<planner::Task> LoadTask(const std::string& path, std::ostream& err);

/// Reads the plan document (uamp.plan/1) at `path`. On failure writes one line to `err` ("<path>:
/// cannot read the plan", SyntaxErrorLine, or "<path>: POINTER: what" for a malformed plan) and
/// returns nullopt.
std::optional<planner::PlanResult> LoadPlan(const std::string& path, std::ostream& err);

}  // namespace uamp::cli
