#pragma once

// Reading a task file for any command: prints the problems, one per line, on stderr.

#include <optional>
#include <ostream>
#include <string>

#include "uamp/model/task.h"

namespace uamp::cli {

/// Parses and validates the task file at `path`. On problems writes them to `err`, one per line as
/// "pointer: message" (a problem with the whole file as "<path>: message"), and returns nullopt. Warnings
/// (e.g. a URDF's missing mesh) go to `err` as "warning: pointer: message" and do not fail.
std::optional<planner::Task> LoadTask(const std::string& path, std::ostream& err);

}  // namespace uamp::cli
