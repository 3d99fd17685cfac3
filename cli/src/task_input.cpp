#include "task_input.h"

#include "uamp/proto/task.h"

namespace uamp::cli {

std::optional<planner::Task> LoadTask(const std::string& path, std::ostream& err) {
  proto::TaskParseResult result = proto::ParseTaskFile(path);
  for (const proto::Problem& problem : result.problems) {
    if (problem.pointer.empty()) {
      err << path << ": " << problem.message << "\n";
    } else {
      err << proto::FormatProblem(problem) << "\n";
    }
  }
  return std::move(result.task);
}

}  // namespace uamp::cli
