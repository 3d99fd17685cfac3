#include "task_input.h"

#include <exception>
#include <fstream>
#include <sstream>

#include "uamp/proto/plan.h"
#include "uamp/proto/task.h"

namespace uamp::cli {

namespace {

std::string Line(const std::string& path, const proto::Problem& problem) {
  return problem.pointer.empty() ? path + ": " + problem.message : proto::FormatProblem(problem);
}

}  // namespace

std::string SyntaxErrorLine(const std::string& path, const proto::JsonSyntaxError& error) {
  std::string line = path + ":" + std::to_string(error.line) + ":" + std::to_string(error.column) +
                     ": not valid JSON";
  if (!error.pointer.empty()) line += " (at " + error.pointer + ")";
  return line + ": " + error.reason;
}

std::optional<planner::Task> LoadTask(const std::string& path, std::ostream& err) {
  proto::TaskParseResult result = proto::ParseTaskFile(path);
  if (result.syntax_error) {
    err << SyntaxErrorLine(path, *result.syntax_error) << "\n";
    return std::nullopt;
  }
  for (const proto::Problem& problem : result.problems) err << Line(path, problem) << "\n";
  for (const proto::Problem& warning : result.warnings) err << "warning: " << Line(path, warning) << "\n";
  return std::move(result.task);
}

std::optional<planner::PlanResult> LoadPlan(const std::string& path, std::ostream& err) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    err << path << ": cannot read the plan\n";
    return std::nullopt;
  }
  std::stringstream text;
  text << in.rdbuf();
  const proto::JsonParseResult parsed = proto::ParseJsonText(text.str());
  if (parsed.syntax_error) {
    err << SyntaxErrorLine(path, *parsed.syntax_error) << "\n";
    return std::nullopt;
  }
  if (!parsed.ok()) {
    err << path << ": " << proto::FormatProblem(*parsed.error) << "\n";
    return std::nullopt;
  }
  try {
    return proto::PlanFromJson(*parsed.value);
  } catch (const std::exception& e) {
    err << path << ": " << e.what() << "\n";
    return std::nullopt;
  }
}

}  // namespace uamp::cli
