#include "methods.h"

#include <algorithm>
#include <chrono>
#include <stdexcept>

#include "uamp/exec/execute.h"
#include "uamp/model/task.h"
#include "uamp/planner/ompl_seeds.h"
#include "uamp/planner/task_planner.h"
#include "uamp/proto/bench_run.h"
#include "uamp/proto/exec_json.h"
#include "uamp/proto/paths.h"
#include "uamp/proto/plan.h"
#include "uamp/proto/problem.h"
#include "uamp/proto/robustness.h"
#include "uamp/proto/sim_json.h"
#include "uamp/server/bench_run.h"
#include "uamp/sim/simulate.h"

namespace uamp::server {
namespace {

using json = nlohmann::json;

// Suites kept for bench.run; a client's suite stays while its runs come in.
constexpr std::size_t kMaxBenchSuites = 4;

}  // namespace

bool IsPoolMethod(const std::string& method) {
  return method == "task.validate" || method == "plan" || method == "simulate" ||
         method == "plan_and_simulate" || method == "bench.run" || method == "robustness" ||
         method == "execute";
}

std::vector<std::string> MethodNames() {
  return {"ping",      "server.info", "task.validate", "plan",  "simulate", "plan_and_simulate",
          "bench.run", "robustness",  "execute",       "cancel"};
}

Methods::Methods(const ServerOptions& options)
    : options_(options), context_(proto::ModelRootContext(options.models_dir)) {
  context_.load_model = proto::CachingModelLoader(context_.data_dir);
}

double Methods::Timeout(const std::optional<double>& timeout_s) const {
  return timeout_s ? std::min(*timeout_s, options_.timeout_s) : options_.timeout_s;
}

Reply Methods::Run(const std::string& method, const proto::TaskMethodParams& params,
                   const std::atomic<bool>& cancel, const Notify& notify) const {
  try {
    if (method == "task.validate") return Validate(params);
    if (method == "plan") return Plan(params, cancel);
    if (method == "simulate") return Simulate(params, cancel);
    if (method == "plan_and_simulate") return PlanAndSimulate(params, cancel, notify);
    if (method == "execute") return Execute(params, cancel, notify);
    if (method == "bench.run") return BenchRun(params, cancel);
    if (method == "robustness") return Robustness(params, cancel);
    return Reply::Error(error::kMethodNotFound, "method \"" + method + "\" does not run on workers");
  } catch (const std::exception& e) {
    return Reply::Error(error::kInternalError, std::string("internal error: ") + e.what());
  }
}

Reply Methods::Validate(const proto::TaskMethodParams& params) const {
  const proto::TaskParseResult parsed = proto::ParseTask(params.task, context_);
  json result = {{"valid", parsed.problems.empty()},
                 {"problems", ProblemsJson(parsed.problems, "")},
                 {"warnings", ProblemsJson(parsed.warnings, "")}};
  return Reply::Result(result);
}

std::optional<planner::Task> Methods::ParseTaskParam(const proto::TaskMethodParams& params,
                                                     Reply* problems) const {
  proto::TaskParseResult parsed = proto::ParseTask(params.task, context_);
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

// The -32602 error of a proto reader's exception ("pointer: message"), its pointer under `prefix`
// and its message after `lead`.
proto::RpcError InvalidParamsOf(const std::invalid_argument& e, const std::string& prefix,
                                const std::string& lead) {
  const std::string what = e.what();
  const std::size_t colon = what.find(": ");
  const std::string pointer = colon == std::string::npos ? "" : what.substr(0, colon);
  const std::string message = colon == std::string::npos ? what : what.substr(colon + 2);
  return proto::InvalidParams(prefix + pointer, lead + message);
}

std::string OneLine(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  return text;
}

// Plans `task` on this thread: the plan document (one line), or nullopt when cancelled.
// `on_step` (may be empty) is told of each planned step.
std::optional<std::string> PlanText(
    const planner::Task& task, const std::atomic<bool>& cancel, planner::PlanResult* plan,
    std::function<void(int step, int total, const planner::StepPlan& plan)> on_step = {}) {
  // OMPL's random numbers for this plan: the ones a fresh `uamp plan` process draws (ompl_seeds.h).
  const planner::ThreadOmplSeeds seeds(task.planner.seed);
  planner::PlanningContext context;
  context.cancel = &cancel;
  context.on_step = std::move(on_step);
  *plan = planner::PlanTask(task, context);
  if (plan->status == planner::PlanStatus::kCancelled) return std::nullopt;
  proto::PlanJsonOptions options;
  options.indent = -1;
  return OneLine(proto::PlanToJson(*plan, task.name, options));
}

// Simulates `plan`: the simulation document (one line), or nullopt when cancelled. `notify` (may
// be empty) gets a step_started notification as each step's flight starts.
std::optional<std::string> SimulationText(const planner::Task& task,
                                          const planner::PlanResult& plan,
                                          const std::atomic<bool>& cancel,
                                          const Notify& notify = {}) {
  sim::SimulationContext context;
  context.cancel = &cancel;
  if (notify) {
    context.on_step_start = [&notify, &task](int flown, int task_step, double time_s) {
      notify({{"event", "step_started"},
              {"step", flown},
              {"task_step", task_step},
              {"action", task_step < static_cast<int>(task.steps.size())
                             ? planner::StepActionName(task.steps[task_step])
                             : ""},
              {"time_s", time_s}});
    };
  }
  const sim::SimulationResult result = sim::Simulate(task, plan, context);
  if (result.status == sim::SimulationStatus::kCancelled) return std::nullopt;
  proto::SimulationJsonOptions options;
  options.indent = -1;
  return OneLine(proto::SimulationToJson(result, task.name, options));
}

}  // namespace

Reply Methods::Plan(const proto::TaskMethodParams& params, const std::atomic<bool>& cancel) const {
  Reply problems;
  const std::optional<planner::Task> task = ParseTaskParam(params, &problems);
  if (!task) return problems;
  planner::PlanResult plan;
  std::optional<std::string> text = PlanText(*task, cancel, &plan);
  if (!text) return Reply::Error(error::kCancelled, "cancelled");
  return Reply::Raw(std::move(*text));
}

Reply Methods::Simulate(const proto::TaskMethodParams& params,
                        const std::atomic<bool>& cancel) const {
  Reply problems;
  const std::optional<planner::Task> task = ParseTaskParam(params, &problems);
  if (!task) return problems;
  planner::PlanResult plan;
  try {
    plan = proto::PlanFromJson(params.plan.value_or(proto::JsonValue()));
  } catch (const std::invalid_argument& e) {
    return ErrorReply(InvalidParamsOf(e, "/plan", "not a plan document: "));
  }
  std::optional<std::string> text = SimulationText(*task, plan, cancel);
  if (!text) return Reply::Error(error::kCancelled, "cancelled");
  return Reply::Raw(std::move(*text));
}

Reply Methods::PlanAndSimulate(const proto::TaskMethodParams& params,
                               const std::atomic<bool>& cancel, const Notify& notify) const {
  Reply problems;
  const std::optional<planner::Task> task = ParseTaskParam(params, &problems);
  if (!task) return problems;
  const Notify progress = params.progress ? notify : Notify();
  planner::PlanResult plan;
  std::optional<std::string> plan_text =
      PlanText(*task, cancel, &plan,
               progress ? [&progress](int step, int total, const planner::StepPlan& planned) {
                 progress({{"event", "step_planned"},
                           {"step", step},
                           {"total", total},
                           {"action", planned.action},
                           {"status", planner::PlanStatusName(planned.status)}});
               }
                        : std::function<void(int, int, const planner::StepPlan&)>());
  if (!plan_text) return Reply::Error(error::kCancelled, "cancelled");
  // A failed plan is simulated too: the steps before the failure (status "incomplete_plan").
  const planner::Task flown = planner::WithDerivedSteps(*task, plan);
  std::optional<std::string> sim_text = SimulationText(flown, plan, cancel, progress);
  if (!sim_text) return Reply::Error(error::kCancelled, "cancelled");
  return Reply::Raw(R"({"plan":)" + *plan_text + R"(,"simulation":)" + *sim_text + "}");
}

Reply Methods::Execute(const proto::TaskMethodParams& params, const std::atomic<bool>& cancel,
                       const Notify& notify) const {
  Reply problems;
  const std::optional<planner::Task> task = ParseTaskParam(params, &problems);
  if (!task) return problems;
  exec::ExecutionOptions options;
  options.max_replans_per_step = params.max_replans_per_step;
  options.replan_budget_s = params.replan_budget_s;
  exec::ExecutionContext context;
  context.cancel = &cancel;
  if (params.progress && notify) {
    context.on_event = [&notify](const exec::ExecutionEvent& e) {
      json n = {
          {"event", e.kind}, {"step", e.flown}, {"task_step", e.task_step}, {"time_s", e.time_s}};
      if (!e.action.empty()) n["action"] = e.action;
      if (e.kind == "step_finished" || e.kind == "replanned") n["success"] = e.success;
      if (!e.message.empty()) n["message"] = e.message;
      notify(std::move(n));
    };
  }
  const planner::ThreadOmplSeeds seeds(task->planner.seed);
  const exec::ExecutionResult result = exec::Execute(*task, options, context);
  if (result.status == exec::ExecutionStatus::kCancelled)
    return Reply::Error(error::kCancelled, "cancelled");
  proto::PlanJsonOptions plan_options;
  plan_options.indent = -1;
  proto::SimulationJsonOptions sim_options;
  sim_options.indent = -1;
  proto::ExecJsonOptions exec_options;
  exec_options.indent = -1;
  return Reply::Raw(
      R"({"execution":)" + OneLine(proto::ExecutionToJson(result, task->name, exec_options)) +
      R"(,"plan":)" + OneLine(proto::PlanToJson(result.plan, task->name, plan_options)) +
      R"(,"simulation":)" +
      OneLine(proto::SimulationToJson(result.simulation, task->name, sim_options)) + "}");
}

std::shared_ptr<const Methods::BenchSuite> Methods::Suite(
    const planner::BenchmarkSuiteOptions& options, Reply* failure) const {
  const std::string key = proto::BenchmarkSuiteOptionsJson(options);
  std::lock_guard<std::mutex> lock(suites_mutex_);
  const auto found = suites_.find(key);
  if (found != suites_.end()) return found->second;
  auto suite = std::make_shared<BenchSuite>();
  for (const char* name : planner::kBenchmarkTaskNames) {
    const std::string path = proto::DataDir() + "/examples/" + name + ".json";
    proto::TaskParseResult parsed = proto::ParseTaskFile(path);
    if (!parsed.task) {
      *failure =
          Reply::Error(error::kInternalError, "the server cannot load its bundled task " + path);
      return nullptr;
    }
    suite->tasks.push_back(std::move(*parsed.task));
  }
  const std::string problem = planner::MakeBenchmarkSuite(options, &suite->tasks, &suite->results);
  if (!problem.empty()) {
    *failure = ErrorReply(proto::InvalidParams("/suite", problem));
    return nullptr;
  }
  suite->jobs = planner::BenchmarkJobs(suite->results);
  if (suites_.size() >= kMaxBenchSuites) suites_.clear();
  suites_[key] = suite;
  return suite;
}

Reply Methods::BenchRun(const proto::TaskMethodParams& params,
                        const std::atomic<bool>& cancel) const {
  proto::BenchRunParams bench;
  try {
    bench = proto::BenchRunParamsFromJson(params.bench.value_or(proto::JsonValue()));
  } catch (const std::invalid_argument& e) {
    return ErrorReply(InvalidParamsOf(e, "", ""));
  }
  Reply failure;
  const std::shared_ptr<const BenchSuite> suite = Suite(bench.suite, &failure);
  if (!suite) return failure;
  if (bench.index < 0 || bench.index >= static_cast<int>(suite->jobs.size())) {
    return ErrorReply(
        proto::InvalidParams("/index", "the suite has " + std::to_string(suite->jobs.size()) +
                                           " runs, not run " + std::to_string(bench.index)));
  }
  const planner::BenchmarkJob& job = suite->jobs[bench.index];
  const std::string name = job.whole_task ? suite->results.task_names[job.problem]
                                          : suite->results.problems[job.problem].name;
  if (name != bench.name) {
    return ErrorReply(proto::InvalidParams(
        "/name", "run " + std::to_string(bench.index) + " of this server's suite is of \"" + name +
                     "\", the client's of \"" + bench.name +
                     "\" (another version of uamp or other bundled tasks)"));
  }
  // A run does not stop part-way; a cancel that comes before it starts is honoured.
  if (cancel.load()) return Reply::Error(error::kCancelled, "cancelled");
  if (job.whole_task) {
    return Reply::Raw(
        proto::BenchRunResultJson(name, RunBenchmarkTaskJob(suite->results, suite->tasks, job)));
  }
  return Reply::Raw(proto::BenchRunResultJson(name, RunBenchmarkStepJob(suite->results, job)));
}

Reply Methods::Robustness(const proto::TaskMethodParams& params,
                          const std::atomic<bool>& cancel) const {
  Reply problems;
  const std::optional<planner::Task> task = ParseTaskParam(params, &problems);
  if (!task) return problems;
  proto::RobustnessParams robustness;
  if (params.robustness_params) {
    proto::RobustnessParamsResult parsed = proto::ParseRobustnessParams(*params.robustness_params);
    if (!parsed.ok()) {
      std::vector<proto::Problem> under;
      for (const proto::Problem& p : parsed.problems)
        under.push_back({"/params" + p.pointer, p.message});
      return ErrorReply({error::kInvalidParams,
                         "invalid params: the parameter document has a problem: " +
                             proto::FormatProblem(under[0]),
                         under});
    }
    robustness = std::move(*parsed.params);
  }
  planner::PlanResult plan;
  if (params.plan) {
    try {
      plan = proto::PlanFromJson(*params.plan);
    } catch (const std::invalid_argument& e) {
      return ErrorReply(InvalidParamsOf(e, "/plan", "not a plan document: "));
    }
  } else if (!PlanText(*task, cancel, &plan)) {
    return Reply::Error(error::kCancelled, "cancelled");
  }
  // Every trial's task is checked before any runs: a sampled value the task rejects is a problem of
  // the parameter (its pointer under /params).
  const proto::JsonParseResult canonical = proto::ParseJsonText(proto::TaskToJson(*task));
  if (!canonical.ok())
    return Reply::Error(error::kInternalError, "the canonical task does not parse");
  std::vector<proto::TrialDocument> documents;
  std::vector<planner::Task> tasks;
  for (int k = 0; k < params.trials; ++k) {
    if (cancel.load()) return Reply::Error(error::kCancelled, "cancelled");
    proto::TrialDocument trial =
        proto::MakeTrialDocument(params.task, *canonical.value, robustness, params.seed, k);
    std::vector<proto::Problem> trial_problems = trial.problems;
    std::optional<planner::Task> trial_task;
    if (trial_problems.empty()) {
      proto::TaskParseResult parsed = proto::ParseTask(trial.task_json, context_);
      trial_problems = proto::TrialProblems(trial, robustness, parsed.problems);
      trial_task = std::move(parsed.task);
    }
    if (!trial_problems.empty()) {
      std::vector<proto::Problem> under;
      for (const proto::Problem& p : trial_problems) {
        const bool in_document = !p.pointer.empty() && p.pointer[0] == '/';
        under.push_back({in_document ? "/params" + p.pointer : p.pointer, p.message});
      }
      return ErrorReply(
          {error::kInvalidParams, "invalid params: " + proto::FormatProblem(under[0]), under});
    }
    documents.push_back(std::move(trial));
    tasks.push_back(std::move(*trial_task));
  }
  // The trials run one after another on this worker; a cancel (or the timeout) stops between and
  // inside simulations.
  const auto start = std::chrono::steady_clock::now();
  std::vector<proto::TrialOutcome> outcomes;
  for (int k = 0; k < params.trials; ++k) {
    sim::SimulationContext context;
    context.cancel = &cancel;
    const sim::SimulationResult result = sim::Simulate(tasks[k], plan, context);
    if (cancel.load() || result.status == sim::SimulationStatus::kCancelled) {
      return Reply::Error(error::kCancelled, "cancelled");
    }
    outcomes.push_back(proto::TrialOutcomeFromSimulation(tasks[k], documents[k], result));
  }
  proto::RobustnessRun run;
  run.task_name = task->name;
  run.seed = params.seed;
  run.trials = params.trials;
  run.params = robustness;
  run.plan_status = planner::PlanStatusName(plan.status);
  for (const planner::StepPlan& step : plan.steps) run.step_actions.push_back(step.action);
  run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  run.jobs = 1;
  run.indent = -1;
  return Reply::Raw(OneLine(proto::RobustnessToJson(run, outcomes)));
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
          {"robustness_format", proto::kRobustnessFormat},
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
            {"max_line_bytes", options_.max_line_bytes},
            {"max_connections", options_.max_connections}}},
          {"token_required", !options_.token.empty()},
          {"models_root", !options_.models_dir.empty()},
          {"load", {{"running", running}, {"queued", queued}}}};
}

}  // namespace uamp::server
