#include "methods.h"

#include <cmath>

#include "uamp/planner/ompl_seeds.h"
#include "uamp/model/task.h"
#include "uamp/planner/task_planner.h"
#include "uamp/proto/plan.h"
#include "uamp/proto/problem.h"
#include "uamp/proto/sim_json.h"
#include "uamp/sim/simulate.h"

namespace uamp::server {
namespace {

using json = nlohmann::json;

json ProblemsJson(const std::vector<proto::Problem>& problems, const std::string& prefix) {
  json list = json::array();
  for (const proto::Problem& p : problems) {
    list.push_back({{"pointer", prefix + p.pointer}, {"message", p.message}});
  }
  return list;
}

Reply InvalidParams(const std::string& pointer, const std::string& message) {
  return Reply::Error(error::kInvalidParams, "invalid params: " + proto::FormatProblem({pointer, message}),
                      {{"problems", json::array({{{"pointer", pointer}, {"message", message}}})}});
}

std::string Join(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

// Keys each pool method accepts in its params object; the first is required.
std::vector<std::string> ParamKeys(const std::string& method) {
  if (method == "task.validate") return {"task"};
  if (method == "simulate") return {"task", "plan", "timeout_s"};
  return {"task", "timeout_s"};  // plan, plan_and_simulate
}

}  // namespace

bool IsPoolMethod(const std::string& method) {
  return method == "task.validate" || method == "plan" || method == "simulate" ||
         method == "plan_and_simulate";
}

std::vector<std::string> MethodNames() {
  return {"ping", "server.info", "task.validate", "plan", "simulate", "plan_and_simulate", "cancel"};
}

Methods::Methods(const ServerOptions& options)
    : options_(options), context_(proto::ModelRootContext(options.models_dir)) {
  context_.load_model = proto::CachingModelLoader(context_.data_dir);
}

Reply Methods::CheckParams(const std::string& method, const json* params, double* timeout_s) const {
  *timeout_s = options_.timeout_s;
  const std::vector<std::string> keys = ParamKeys(method);
  if (params == nullptr || !params->is_object()) {
    return InvalidParams("", method + " takes its params by name: an object with the keys " +
                                 Join(keys));
  }
  for (const auto& [key, value] : params->items()) {
    if (std::find(keys.begin(), keys.end(), key) == keys.end()) {
      return InvalidParams(proto::PointerAppend("", key), "unknown key \"" + key + "\" (valid keys: " +
                                                              Join(keys) + ")");
    }
  }
  for (const std::string& key : keys) {
    if (key != "timeout_s" && !params->contains(key)) {
      return InvalidParams("/" + key, "missing required key \"" + key + "\"");
    }
  }
  if (params->contains("timeout_s")) {
    const json& t = params->at("timeout_s");
    if (!t.is_number() || !(t.get<double>() > 0.0) || !std::isfinite(t.get<double>())) {
      return InvalidParams("/timeout_s", "timeout_s must be a number of seconds > 0");
    }
    *timeout_s = std::min(t.get<double>(), options_.timeout_s);
  }
  return {};
}

Reply Methods::Run(const std::string& method, const json& params,
                   const std::vector<proto::Problem>& task_problems,
                   const std::atomic<bool>& cancel) const {
  try {
    if (method == "task.validate") return Validate(params, task_problems);
    if (method == "plan") return Plan(params, task_problems, cancel);
    if (method == "simulate") return Simulate(params, task_problems, cancel);
    if (method == "plan_and_simulate") return PlanAndSimulate(params, task_problems, cancel);
    return Reply::Error(error::kMethodNotFound, "method \"" + method + "\" does not run on workers");
  } catch (const std::exception& e) {
    return Reply::Error(error::kInternalError, std::string("internal error: ") + e.what());
  }
}

Reply Methods::Validate(const json& params, const std::vector<proto::Problem>& task_problems) const {
  proto::TaskParseResult parsed = proto::ParseTask(params.at("task").dump(), context_);
  parsed.problems.insert(parsed.problems.begin(), task_problems.begin(), task_problems.end());
  json result = {{"valid", parsed.problems.empty()},
                 {"problems", ProblemsJson(parsed.problems, "")},
                 {"warnings", ProblemsJson(parsed.warnings, "")}};
  return Reply::Result(result);
}

std::optional<planner::Task> Methods::ParseTaskParam(const json& params,
                                                     const std::vector<proto::Problem>& task_problems,
                                                     Reply* problems) const {
  proto::TaskParseResult parsed = proto::ParseTask(params.at("task").dump(), context_);
  parsed.problems.insert(parsed.problems.begin(), task_problems.begin(), task_problems.end());
  if (parsed.problems.empty()) return std::move(parsed.task);
  const std::size_t n = parsed.problems.size();
  *problems = Reply::Error(error::kInvalidParams,
                           "the task document has " + std::to_string(n) + " problem" +
                               (n == 1 ? "" : "s") + ", first: " +
                               proto::FormatProblem({"/task" + parsed.problems[0].pointer,
                                                     parsed.problems[0].message}),
                           {{"problems", ProblemsJson(parsed.problems, "/task")},
                            {"warnings", ProblemsJson(parsed.warnings, "/task")}});
  return std::nullopt;
}

namespace {

std::string OneLine(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  return text;
}

// Plans `task` on this thread: the plan document (one line), or nullopt when cancelled.
std::optional<std::string> PlanText(const planner::Task& task, const std::atomic<bool>& cancel,
                                    planner::PlanResult* plan) {
  // OMPL's random numbers for this plan: the ones a fresh `uamp plan` process draws (ompl_seeds.h).
  const planner::ThreadOmplSeeds seeds(task.planner.seed);
  planner::PlanningContext context;
  context.cancel = &cancel;
  *plan = planner::PlanTask(task, context);
  if (plan->status == planner::PlanStatus::kCancelled) return std::nullopt;
  proto::PlanJsonOptions options;
  options.indent = -1;
  return OneLine(proto::PlanToJson(*plan, task.name, options));
}

// Simulates `plan`: the simulation document (one line), or nullopt when cancelled.
std::optional<std::string> SimulationText(const planner::Task& task, const planner::PlanResult& plan,
                                          const std::atomic<bool>& cancel) {
  sim::SimulationContext context;
  context.cancel = &cancel;
  const sim::SimulationResult result = sim::Simulate(task, plan, context);
  if (result.status == sim::SimulationStatus::kCancelled) return std::nullopt;
  proto::SimulationJsonOptions options;
  options.indent = -1;
  return OneLine(proto::SimulationToJson(result, task.name, options));
}

}  // namespace

Reply Methods::Plan(const json& params, const std::vector<proto::Problem>& task_problems,
                    const std::atomic<bool>& cancel) const {
  Reply problems;
  const std::optional<planner::Task> task = ParseTaskParam(params, task_problems, &problems);
  if (!task) return problems;
  planner::PlanResult plan;
  std::optional<std::string> text = PlanText(*task, cancel, &plan);
  if (!text) return Reply::Error(error::kCancelled, "cancelled");
  return Reply::Raw(std::move(*text));
}

Reply Methods::Simulate(const json& params, const std::vector<proto::Problem>& task_problems,
                        const std::atomic<bool>& cancel) const {
  Reply problems;
  const std::optional<planner::Task> task = ParseTaskParam(params, task_problems, &problems);
  if (!task) return problems;
  planner::PlanResult plan;
  try {
    plan = proto::PlanFromJson(params.at("plan").dump());
  } catch (const std::invalid_argument& e) {
    // PlanFromJson says "pointer: message".
    const std::string what = e.what();
    const std::size_t colon = what.find(": ");
    const std::string pointer = colon == std::string::npos ? "" : what.substr(0, colon);
    const std::string message = colon == std::string::npos ? what : what.substr(colon + 2);
    return InvalidParams("/plan" + pointer, "not a plan document: " + message);
  }
  std::optional<std::string> text = SimulationText(*task, plan, cancel);
  if (!text) return Reply::Error(error::kCancelled, "cancelled");
  return Reply::Raw(std::move(*text));
}

Reply Methods::PlanAndSimulate(const json& params, const std::vector<proto::Problem>& task_problems,
                               const std::atomic<bool>& cancel) const {
  Reply problems;
  const std::optional<planner::Task> task = ParseTaskParam(params, task_problems, &problems);
  if (!task) return problems;
  planner::PlanResult plan;
  std::optional<std::string> plan_text = PlanText(*task, cancel, &plan);
  if (!plan_text) return Reply::Error(error::kCancelled, "cancelled");
  // A failed plan is simulated too: the steps before the failure (status "incomplete_plan").
  std::optional<std::string> sim_text = SimulationText(*task, plan, cancel);
  if (!sim_text) return Reply::Error(error::kCancelled, "cancelled");
  return Reply::Raw(R"({"plan":)" + *plan_text + R"(,"simulation":)" + *sim_text + "}");
}

json Methods::Info(int running, int queued) const {
  json robots = json::array();
  for (const planner::BuiltinRobot& r : planner::kBuiltinRobots) robots.push_back(std::string(r.name));
  json samplers = json::array();
  for (std::string_view s : planner::kSamplerNames) samplers.push_back(std::string(s));
  json optimizers = json::array();
  for (std::string_view s : planner::kOptimizerNames) optimizers.push_back(std::string(s));
  json modes = json::array();
  for (std::string_view s : planner::kPlanningModeNames) modes.push_back(std::string(s));
  return {{"name", "uamp"},
          {"version", UAMP_VERSION},
          {"protocol_version", kProtocolVersion},
          {"task_format", proto::kTaskFormat},
          {"plan_format", proto::kPlanFormat},
          {"simulation_format", proto::kSimulationFormat},
          {"methods", MethodNames()},
          {"robots", robots},
          {"samplers", samplers},
          {"optimizers", optimizers},
          {"planning_modes", modes},
          {"workers", options_.workers},
          {"limits",
           {{"workers", options_.workers},
            {"queue", options_.queue},
            {"timeout_s", options_.timeout_s},
            {"max_line_bytes", options_.max_line_bytes}}},
          {"models_root", !options_.models_dir.empty()},
          {"load", {{"running", running}, {"queued", queued}}}};
}

}  // namespace uamp::server
