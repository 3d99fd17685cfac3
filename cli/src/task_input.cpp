#include "task_input.h"

#include "uamp/proto/task.h"

namespace uamp::cli {

namespace {

std::string Line(const std::string& path, const proto::Problem& problem) {
  return problem.pointer.empty() ? path + ": " + problem.message : proto::FormatProblem(problem);
}

}  // namespace

std::optional<planner::Task> LoadTask(const std::string& path, std::ostream& err) {
  proto::TaskParseResult result = proto::ParseTaskFile(path);
  for (const proto::Problem& problem : result.problems) err << Line(path, problem) << "\n";
  for (const proto::Problem& warning : result.warnings) err << "warning: " << Line(path, warning) << "\n";
  return std::move(result.task);
}

}  // namespace uamp::cli
