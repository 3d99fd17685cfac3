#include "uamp/proto/bench_run.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "json_value.h"

namespace uamp::proto {
namespace {

using detail::Json;
using planner::BenchmarkNumbers;
using planner::TaskRunNumbers;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

template <typename Numbers>
struct Fields {
  std::vector<std::pair<const char*, double Numbers::*>> reals;
  std::vector<std::pair<const char*, int Numbers::*>> integers;
  std::vector<std::pair<const char*, bool Numbers::*>> flags;
};

const Fields<BenchmarkNumbers>& StepFields() {
  using N = BenchmarkNumbers;
  static const Fields<N> fields{{{"time_s", &N::time_s},
                                 {"cpu_time_s", &N::cpu_time_s},
                                 {"sampling_time_s", &N::sampling_time_s},
                                 {"optimization_time_s", &N::optimization_time_s},
                                 {"memory_mb", &N::memory_mb},
                                 {"seed_length", &N::seed_length},
                                 {"seed_smoothness", &N::seed_smoothness},
                                 {"length", &N::length},
                                 {"smoothness", &N::smoothness},
                                 {"base_length_m", &N::base_length_m},
                                 {"arm_length_rad", &N::arm_length_rad},
                                 {"min_clearance_m", &N::min_clearance_m},
                                 {"mean_clearance_m", &N::mean_clearance_m},
                                 {"min_any_clearance_m", &N::min_any_clearance_m},
                                 {"max_chain_error", &N::max_chain_error},
                                 {"goal_error", &N::goal_error},
                                 {"duration_s", &N::duration_s},
                                 {"valid_segment_fraction", &N::valid_segment_fraction}},
                                {{"waypoints", &N::waypoints},
                                 {"retries", &N::retries},
                                 {"sampled_segments", &N::sampled_segments}},
                                {{"solved", &N::solved}, {"optimized", &N::optimized}}};
  return fields;
}

const Fields<TaskRunNumbers>& TaskFields() {
  using N = TaskRunNumbers;
  static const Fields<N> fields{{{"planning_time_s", &N::planning_time_s},
                                 {"cpu_time_s", &N::cpu_time_s},
                                 {"path_length", &N::path_length},
                                 {"duration_s", &N::duration_s},
                                 {"position_rmse_m", &N::position_rmse_m},
                                 {"attitude_rmse_rad", &N::attitude_rmse_rad},
                                 {"worst_step_position_rmse_m", &N::worst_step_position_rmse_m},
                                 {"worst_step_attitude_rmse_rad", &N::worst_step_attitude_rmse_rad},
                                 {"real_time_factor", &N::real_time_factor},
                                 {"memory_mb", &N::memory_mb}},
                                {{"steps", &N::steps}, {"steps_succeeded", &N::steps_succeeded}},
                                {{"planned", &N::planned},
                                 {"crashed", &N::crashed},
                                 {"simulated", &N::simulated},
                                 {"physical_success", &N::physical_success}}};
  return fields;
}

Json Real(double v) {
  if (std::isnan(v)) return nullptr;
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return v;
}

[[noreturn]] void Fail(const std::string& pointer, const std::string& message) {
  throw std::invalid_argument(PrintableText(pointer) + ": " + PrintableText(message));
}

const Json& Member(const Json& object, const std::string& pointer, const char* key) {
  if (!object.is_object()) Fail(pointer, "expected an object");
  const auto it = object.find(key);
  if (it == object.end()) Fail(pointer, std::string("missing key \"") + key + "\"");
  return *it;
}

double ReadReal(const Json& object, const std::string& pointer, const char* key) {
  const Json& v = Member(object, pointer, key);
  if (v.is_null()) return kNaN;
  if (v == "inf") return std::numeric_limits<double>::infinity();
  if (v == "-inf") return -std::numeric_limits<double>::infinity();
  if (!v.is_number()) Fail(pointer + "/" + key, "expected a number, null, \"inf\" or \"-inf\"");
  return v.get<double>();
}

int ReadInt(const Json& object, const std::string& pointer, const char* key) {
  const Json& v = Member(object, pointer, key);
  if (!v.is_number_integer()) Fail(pointer + "/" + key, "expected an integer");
  return v.get<int>();
}

bool ReadBool(const Json& object, const std::string& pointer, const char* key) {
  const Json& v = Member(object, pointer, key);
  if (!v.is_boolean()) Fail(pointer + "/" + key, "expected true or false");
  return v.get<bool>();
}

std::string ReadString(const Json& object, const std::string& pointer, const char* key) {
  const Json& v = Member(object, pointer, key);
  if (!v.is_string()) Fail(pointer + "/" + key, "expected a string");
  return v.get<std::string>();
}

template <typename Numbers>
Json NumbersJson(const Numbers& n, const Fields<Numbers>& fields) {
  Json j = Json::object();
  for (const auto& [name, member] : fields.reals) j[name] = Real(n.*member);
  for (const auto& [name, member] : fields.integers) j[name] = n.*member;
  for (const auto& [name, member] : fields.flags) j[name] = n.*member;
  return j;
}

template <typename Numbers>
void ReadNumbers(const Json& j, const std::string& pointer, const Fields<Numbers>& fields,
                 Numbers* n) {
  for (const auto& [name, member] : fields.reals) n->*member = ReadReal(j, pointer, name);
  for (const auto& [name, member] : fields.integers) n->*member = ReadInt(j, pointer, name);
  for (const auto& [name, member] : fields.flags) n->*member = ReadBool(j, pointer, name);
}

Json RunJson(const planner::BenchmarkRun& run) {
  Json j = NumbersJson(run.numbers, StepFields());
  j["status"] = static_cast<int>(run.numbers.status);
  j["plan_status"] = run.plan_status;
  j["message"] = run.message;
  return j;
}

Json RunJson(const planner::TaskRun& run) {
  Json j = NumbersJson(run.numbers, TaskFields());
  j["status"] = run.status;
  j["message"] = run.message;
  return j;
}

planner::BenchmarkRun ReadStepRun(const Json& j, const std::string& pointer) {
  planner::BenchmarkRun run;
  ReadNumbers(j, pointer, StepFields(), &run.numbers);
  const int status = ReadInt(j, pointer, "status");
  if (status < 0 || status > static_cast<int>(planner::BenchmarkStatus::kCrash)) {
    Fail(pointer + "/status", "not a benchmark status");
  }
  run.numbers.status = static_cast<planner::BenchmarkStatus>(status);
  run.plan_status = ReadString(j, pointer, "plan_status");
  run.message = ReadString(j, pointer, "message");
  return run;
}

planner::TaskRun ReadTaskRun(const Json& j, const std::string& pointer) {
  planner::TaskRun run;
  ReadNumbers(j, pointer, TaskFields(), &run.numbers);
  run.status = ReadString(j, pointer, "status");
  run.message = ReadString(j, pointer, "message");
  return run;
}

Json OptionsJson(const planner::BenchmarkSuiteOptions& o) {
  Json j = Json::object();
  j["suite"] = o.suite;
  j["runs"] = o.runs;
  j["seed"] = o.seed;
  j["time_s"] = o.sampling_time_s;
  j["samplers"] = o.samplers;
  j["refinements"] = o.refinements;
  j["models"] = o.models;
  j["explicit_factors"] = o.explicit_factors;
  j["max_problems"] = o.max_problems;
  j["task_runs"] = o.task_runs;
  return j;
}

planner::BenchmarkSuiteOptions ReadOptions(const Json& j, const std::string& pointer) {
  planner::BenchmarkSuiteOptions o;
  o.suite = ReadString(j, pointer, "suite");
  o.runs = ReadInt(j, pointer, "runs");
  const Json& seed = Member(j, pointer, "seed");
  if (!seed.is_number_unsigned()) Fail(pointer + "/seed", "expected an unsigned integer");
  o.seed = seed.get<std::uint32_t>();
  o.sampling_time_s = ReadReal(j, pointer, "time_s");
  o.samplers = ReadString(j, pointer, "samplers");
  o.refinements = ReadString(j, pointer, "refinements");
  o.models = ReadString(j, pointer, "models");
  o.explicit_factors = ReadBool(j, pointer, "explicit_factors");
  o.max_problems = ReadInt(j, pointer, "max_problems");
  o.task_runs = ReadInt(j, pointer, "task_runs");
  return o;
}

Json ParseText(std::string_view text) {
  detail::Parsed<Json> parsed = detail::ParseJson<Json>(text, {kMaxJsonDepth, false});
  if (!parsed.value) {
    if (!parsed.syntax_error) Fail("", "nests too deep");
    Fail(parsed.syntax_error->pointer, FormatJsonSyntaxError(*parsed.syntax_error));
  }
  return std::move(*parsed.value);
}

}  // namespace

std::string BenchmarkSuiteOptionsJson(const planner::BenchmarkSuiteOptions& options) {
  return OptionsJson(options).dump();
}

std::string BenchRunRequestLine(int id, const BenchRunParams& params, double timeout_s,
                                const std::string& token) {
  Json j = Json::object();
  j["jsonrpc"] = "2.0";
  j["id"] = id;
  j["method"] = "bench.run";
  j["params"] = {{"suite", OptionsJson(params.suite)},
                 {"index", params.index},
                 {"name", params.name},
                 {"timeout_s", timeout_s}};
  if (!token.empty()) j["token"] = token;
  return j.dump() + "\n";
}

BenchRunParams BenchRunParamsFromJson(const JsonValue& value) {
  const std::shared_ptr<const Json> ordered = value.impl().Ordered();
  const Json& j = *ordered;
  if (!j.is_object()) Fail("", "bench.run takes its params by name: suite, index, name, timeout_s");
  for (const auto& [key, member] : j.items()) {
    if (key != "suite" && key != "index" && key != "name" && key != "timeout_s") {
      Fail("/" + key, "unknown key \"" + key + "\" (valid keys: suite, index, name, timeout_s)");
    }
  }
  BenchRunParams params;
  params.suite = ReadOptions(Member(j, "", "suite"), "/suite");
  params.index = ReadInt(j, "", "index");
  params.name = ReadString(j, "", "name");
  return params;
}

std::string BenchRunResultJson(const std::string& name, const planner::BenchmarkRun& run) {
  Json j = {{"name", name}, {"run", RunJson(run)}};
  return j.dump();
}

std::string BenchRunResultJson(const std::string& name, const planner::TaskRun& run) {
  Json j = {{"name", name}, {"run", RunJson(run)}};
  return j.dump();
}

BenchRunAnswer ReadBenchRunAnswer(std::string_view line, bool whole_task) {
  const Json j = ParseText(line);
  BenchRunAnswer answer;
  answer.id = Member(j, "", "id").dump();
  if (j.contains("error")) {
    const Json& error = j["error"];
    answer.error_code = ReadInt(error, "/error", "code");
    answer.error_message = ReadString(error, "/error", "message");
    return answer;
  }
  const Json& result = Member(j, "", "result");
  answer.name = ReadString(result, "/result", "name");
  const Json& run = Member(result, "/result", "run");
  if (whole_task) {
    answer.task_run = ReadTaskRun(run, "/result/run");
  } else {
    answer.run = ReadStepRun(run, "/result/run");
  }
  return answer;
}

std::string BenchmarkShardJson(const BenchmarkShard& shard,
                               const std::vector<planner::BenchmarkJob>& jobs) {
  Json j = Json::object();
  j["format"] = kBenchmarkShardFormat;
  j["suite"] = OptionsJson(shard.suite);
  j["shard"] = shard.shard;
  j["shards"] = shard.shards;
  j["jobs"] = shard.jobs;
  j["problems"] = shard.problems;
  j["host"] = shard.host;
  j["cpu"] = shard.cpu;
  j["date"] = shard.date;
  j["total_time_s"] = Real(shard.total_time_s);
  Json times = Json::array();
  for (double t : shard.problem_time_s) times.push_back(Real(t));
  j["problem_time_s"] = times;
  Json entries = Json::array();
  for (const BenchmarkShard::Entry& e : shard.entries) {
    const bool whole = jobs.at(e.index).whole_task;
    entries.push_back({{"index", e.index},
                       {"kind", whole ? "task" : "step"},
                       {"run", whole ? RunJson(e.task_run) : RunJson(e.run)}});
  }
  j["runs"] = entries;
  return j.dump(1) + "\n";
}

BenchmarkShard ReadBenchmarkShard(std::string_view text) {
  const Json j = ParseText(text);
  if (ReadString(j, "", "format") != kBenchmarkShardFormat) {
    Fail("/format", std::string("not a shard file (format \"") + kBenchmarkShardFormat + "\")");
  }
  BenchmarkShard shard;
  shard.suite = ReadOptions(Member(j, "", "suite"), "/suite");
  shard.shard = ReadInt(j, "", "shard");
  shard.shards = ReadInt(j, "", "shards");
  shard.jobs = ReadInt(j, "", "jobs");
  const Json& problems = Member(j, "", "problems");
  if (!problems.is_array()) Fail("/problems", "expected an array");
  for (std::size_t i = 0; i < problems.size(); ++i) {
    if (!problems[i].is_string()) Fail("/problems/" + std::to_string(i), "expected a string");
    shard.problems.push_back(problems[i].get<std::string>());
  }
  shard.host = ReadString(j, "", "host");
  shard.cpu = ReadString(j, "", "cpu");
  shard.date = ReadString(j, "", "date");
  shard.total_time_s = ReadReal(j, "", "total_time_s");
  const Json& times = Member(j, "", "problem_time_s");
  if (!times.is_array()) Fail("/problem_time_s", "expected an array");
  for (const Json& t : times)
    shard.problem_time_s.push_back(t.is_number() ? t.get<double>() : kNaN);
  const Json& runs = Member(j, "", "runs");
  if (!runs.is_array()) Fail("/runs", "expected an array");
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const std::string pointer = "/runs/" + std::to_string(i);
    BenchmarkShard::Entry e;
    e.index = ReadInt(runs[i], pointer, "index");
    const std::string kind = ReadString(runs[i], pointer, "kind");
    const Json& run = Member(runs[i], pointer, "run");
    if (kind == "task") {
      e.task_run = ReadTaskRun(run, pointer + "/run");
    } else if (kind == "step") {
      e.run = ReadStepRun(run, pointer + "/run");
    } else {
      Fail(pointer + "/kind", "expected \"step\" or \"task\"");
    }
    shard.entries.push_back(std::move(e));
  }
  return shard;
}

}  // namespace uamp::proto
