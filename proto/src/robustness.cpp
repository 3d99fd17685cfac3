#include "uamp/proto/robustness.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "json_checks.h"
#include "json_value.h"
#include "robustness_json.h"
#include "uamp/model/kinematics.h"
#include "uamp/model/vkc.h"

namespace uamp::proto {

using detail::Describe;
using detail::Json;

namespace {

constexpr std::string_view kSimulationPrefix = "/simulation/";
constexpr double kInfinity = std::numeric_limits<double>::infinity();

JsonValue ValueOf(Json json) {
  return JsonValue(std::make_shared<const JsonValue::Impl>(
      std::make_shared<const Json>(std::move(json)), std::vector<detail::RepeatedKey>{}));
}

// The value with its keys in document order (a request's value in key order is copied: keep the
// pointer while using it).
std::shared_ptr<const Json> JsonOf(const JsonValue& value) {
  std::shared_ptr<const Json> ordered = value.impl().Ordered();
  return ordered ? ordered : std::make_shared<const Json>();
}

// The tokens of a JSON Pointer (RFC 6901), unescaped; nullopt when it is not one.
std::optional<std::vector<std::string>> PointerTokens(std::string_view pointer) {
  if (pointer.empty() || pointer[0] != '/') return std::nullopt;
  std::vector<std::string> tokens;
  std::string token;
  for (std::size_t i = 1; i <= pointer.size(); ++i) {
    if (i == pointer.size() || pointer[i] == '/') {
      tokens.push_back(std::move(token));
      token.clear();
      continue;
    }
    if (pointer[i] == '~') {
      if (i + 1 >= pointer.size() || (pointer[i + 1] != '0' && pointer[i + 1] != '1')) {
        return std::nullopt;
      }
      token += pointer[i + 1] == '0' ? '~' : '/';
      ++i;
      continue;
    }
    token += pointer[i];
  }
  return tokens;
}

// A number, or an array of numbers; nullopt otherwise.
std::optional<std::vector<double>> Numbers(const Json& value, bool* array) {
  if (value.is_number()) {
    *array = false;
    return std::vector<double>{value.get<double>()};
  }
  if (!value.is_array() || value.empty()) return std::nullopt;
  std::vector<double> numbers;
  for (const Json& v : value) {
    if (!v.is_number()) return std::nullopt;
    numbers.push_back(v.get<double>());
  }
  *array = true;
  return numbers;
}

bool AllFinite(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

// Reads one distribution at `pointer`; reports its problems.
std::optional<Distribution> ReadDistribution(const Json& value, const std::string& pointer,
                                             detail::Checker* check) {
  static constexpr std::string_view kKinds[] = {"fixed", "uniform", "normal", "choice"};
  const std::size_t before = check->problem_count();
  if (!check->Object(value, pointer, kKinds,
                     "a distribution object ({\"fixed\": V}, "
                     "{\"uniform\": [lo, hi]}, {\"normal\": {\"mean\", \"std\"}} "
                     "or {\"choice\": [V, ...]})")) {
    return std::nullopt;
  }
  if (check->problem_count() > before) return std::nullopt;
  if (value.size() != 1) {
    check->Report(pointer,
                  "a distribution has exactly one of the keys fixed, uniform, normal, choice");
    return std::nullopt;
  }
  Distribution d;
  d.json = value.dump();
  // The key and value through the object's own iterator: a structured binding to
  // *value.items().begin() would bind to a temporary that dies with the statement.
  const std::string kind = value.begin().key();
  const Json& body = value.begin().value();
  const std::string at = PointerAppend(pointer, kind);
  if (kind == "fixed") {
    d.kind = Distribution::Kind::kFixed;
    d.values.push_back(ValueOf(body));
    return d;
  }
  if (kind == "choice") {
    d.kind = Distribution::Kind::kChoice;
    if (!body.is_array() || body.empty()) {
      check->Report(
          at, "expected a non-empty array of the values to choose from, got " + Describe(body));
      return std::nullopt;
    }
    for (const Json& v : body) d.values.push_back(ValueOf(v));
    return d;
  }
  if (kind == "uniform") {
    d.kind = Distribution::Kind::kUniform;
    if (!body.is_array() || body.size() != 2) {
      check->Report(
          at, "expected [low, high] (numbers, or two arrays of numbers of the same length), got " +
                  Describe(body));
      return std::nullopt;
    }
    bool low_array = false, high_array = false;
    const std::optional<std::vector<double>> low = Numbers(body[0], &low_array);
    const std::optional<std::vector<double>> high = Numbers(body[1], &high_array);
    if (!low || !high || low_array != high_array || low->size() != high->size()) {
      check->Report(
          at, "expected [low, high] (numbers, or two arrays of numbers of the same length), got " +
                  Describe(body));
      return std::nullopt;
    }
    if (!AllFinite(*low) || !AllFinite(*high)) {
      check->Report(at, "the bounds must be finite");
      return std::nullopt;
    }
    for (std::size_t i = 0; i < low->size(); ++i) {
      if ((*low)[i] > (*high)[i]) {
        check->Report(at, "low " + detail::FormatNumber((*low)[i]) + " is above high " +
                              detail::FormatNumber((*high)[i]));
        return std::nullopt;
      }
    }
    d.low = *low;
    d.high = *high;
    d.array = low_array;
    return d;
  }
  // normal
  d.kind = Distribution::Kind::kNormal;
  static constexpr std::string_view kNormalKeys[] = {"mean", "std", "min", "max"};
  if (!check->Object(body, at, kNormalKeys, "an object {\"mean\", \"std\", \"min\"?, \"max\"?}")) {
    return std::nullopt;
  }
  const Json* mean = check->Required(body, at, "mean");
  const Json* std_dev = check->Required(body, at, "std");
  if (check->problem_count() > before) return std::nullopt;
  bool mean_array = false, std_array = false;
  const std::optional<std::vector<double>> means = Numbers(*mean, &mean_array);
  const std::optional<std::vector<double>> stds = Numbers(*std_dev, &std_array);
  if (!means || !AllFinite(*means)) {
    check->Report(PointerAppend(at, "mean"),
                  "expected a finite number or an array of them, got " + Describe(*mean));
    return std::nullopt;
  }
  if (!stds || std_array != mean_array || stds->size() != means->size() || !AllFinite(*stds) ||
      std::any_of(stds->begin(), stds->end(), [](double s) { return s < 0.0; })) {
    check->Report(
        PointerAppend(at, "std"),
        std::string("expected ") +
            (mean_array ? "an array of numbers ≥ 0 as long as mean" : "a finite number ≥ 0") +
            ", got " + Describe(*std_dev));
    return std::nullopt;
  }
  d.mean = *means;
  d.std = *stds;
  d.array = mean_array;
  d.low.assign(means->size(), -kInfinity);
  d.high.assign(means->size(), kInfinity);
  for (const char* bound : {"min", "max"}) {
    const Json* b = detail::Checker::Member(body, bound);
    if (b == nullptr) continue;
    bool b_array = false;
    const std::optional<std::vector<double>> values = Numbers(*b, &b_array);
    if (!values || !AllFinite(*values) || (b_array && values->size() != means->size())) {
      check->Report(PointerAppend(at, bound),
                    "expected a finite number (or an array as long as mean), got " + Describe(*b));
      return std::nullopt;
    }
    std::vector<double>& target = std::string_view(bound) == "min" ? d.low : d.high;
    for (std::size_t i = 0; i < target.size(); ++i)
      target[i] = b_array ? (*values)[i] : (*values)[0];
  }
  for (std::size_t i = 0; i < d.low.size(); ++i) {
    if (d.low[i] > d.high[i]) {
      check->Report(at, "min " + detail::FormatNumber(d.low[i]) + " is above max " +
                            detail::FormatNumber(d.high[i]));
      return std::nullopt;
    }
  }
  return d;
}

// Checks a parameter's pointer; the problem's message, or nothing.
std::optional<std::string> PointerProblem(const std::string& pointer) {
  if (!PointerTokens(pointer)) {
    return "\"" + PrintableText(pointer) +
           "\" is not a JSON Pointer (RFC 6901: \"/simulation/delay_s\", '~' only as ~0 or ~1)";
  }
  if (pointer.rfind(kSimulationPrefix, 0) != 0 || pointer.size() == kSimulationPrefix.size()) {
    return "a parameter names a value under /simulation (e.g. /simulation/delay_s, "
           "/simulation/wind/0): the rest of the task is the plan's, which stays fixed; got \"" +
           PrintableText(pointer) + "\"";
  }
  return std::nullopt;
}

// Uniform in [0, 1) from 53 random bits.
double Unit(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1p-53; }

// A standard normal number (Box–Muller, the cosine branch; one pair of draws per number).
double StandardNormal(std::mt19937_64& rng) {
  const double u1 = (static_cast<double>(rng() >> 11) + 1.0) * 0x1p-53;  // (0, 1]
  const double u2 = Unit(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

// Draws of a truncated normal before it is clamped to the bounds instead.
constexpr int kMaxTruncatedDraws = 1000;

Json Sample(const Distribution& d, std::mt19937_64& rng) {
  switch (d.kind) {
    case Distribution::Kind::kFixed:
      return *JsonOf(d.values[0]);
    case Distribution::Kind::kChoice:
      return *JsonOf(d.values[rng() % d.values.size()]);
    case Distribution::Kind::kUniform:
    case Distribution::Kind::kNormal: {
      Json values = Json::array();
      for (std::size_t i = 0; i < d.low.size(); ++i) {
        double v = 0.0;
        if (d.kind == Distribution::Kind::kUniform) {
          v = d.low[i] + (d.high[i] - d.low[i]) * Unit(rng);
        } else {
          int draws = 0;
          do {
            v = d.mean[i] + d.std[i] * StandardNormal(rng);
          } while ((v < d.low[i] || v > d.high[i]) && ++draws < kMaxTruncatedDraws);
          v = std::clamp(v, d.low[i], d.high[i]);
        }
        values.push_back(v);
      }
      return d.array ? values : values[0];
    }
  }
  return nullptr;
}

std::uint64_t SplitMix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// Writes `value` at `tokens` of `document` (see MakeTrialDocument); the problem's message or
// nothing.
std::optional<std::string> WriteAt(Json* document, const Json* canonical,
                                   const std::vector<std::string>& tokens, Json value) {
  Json* node = document;
  std::string at;
  for (std::size_t i = 0; i < tokens.size(); ++i) {
    const std::string& token = tokens[i];
    const bool last = i + 1 == tokens.size();
    const Json* canonical_child = nullptr;
    if (node->is_object()) {
      if (canonical != nullptr && canonical->is_object() && canonical->contains(token)) {
        canonical_child = &canonical->at(token);
      }
      if (!node->contains(token)) {
        (*node)[token] = canonical_child != nullptr ? *canonical_child
                         : last                     ? Json(nullptr)
                                                    : Json::object();
      }
      node = &(*node)[token];
    } else if (node->is_array()) {
      const bool digits =
          !token.empty() && token.size() < 10 &&
          std::all_of(token.begin(), token.end(), [](char c) { return c >= '0' && c <= '9'; }) &&
          (token == "0" || token[0] != '0');
      const std::size_t index = digits ? std::stoul(token) : 0;
      if (!digits || index >= node->size()) {
        return "the array at " + (at.empty() ? std::string("\"\"") : at) + " has " +
               std::to_string(node->size()) + " elements, no element \"" + PrintableText(token) +
               "\"";
      }
      if (canonical != nullptr && canonical->is_array() && index < canonical->size()) {
        canonical_child = &(*canonical)[index];
      }
      node = &(*node)[index];
    } else {
      return at + " is " + Describe(*node) + ", not an object or an array";
    }
    canonical = canonical_child;
    at = PointerAppend(at, token);
  }
  *node = std::move(value);
  return std::nullopt;
}

}  // namespace

RobustnessParamsResult ParseRobustnessParams(const JsonValue& document) {
  RobustnessParamsResult result;
  detail::Checker check(&result.problems);
  for (const detail::RepeatedKey& k : document.impl().repeated()) {
    result.problems.push_back({k.pointer, detail::RepeatedKeyMessage(k.key)});
  }
  const std::shared_ptr<const Json> held = JsonOf(document);
  const Json& doc = *held;
  static constexpr std::string_view kKeys[] = {"format", "parameters", "extensions"};
  if (!check.Object(doc, "", kKeys, "a parameter document (an object)")) return result;
  if (const Json* format =
          check.Required(doc, "", "format", std::string("(\"") + kRobustnessParamsFormat + "\")")) {
    if (!format->is_string() || format->get<std::string>() != kRobustnessParamsFormat) {
      check.Report("/format", std::string("expected \"") + kRobustnessParamsFormat + "\", got " +
                                  Describe(*format));
    }
  }
  RobustnessParams params;
  if (const Json* parameters = detail::Checker::Member(doc, "parameters")) {
    if (!parameters->is_object()) {
      check.Report("/parameters", "expected an object of JSON Pointer → distribution, got " +
                                      Describe(*parameters));
    } else {
      for (const auto& [pointer, value] : parameters->items()) {
        const std::string at = PointerAppend("/parameters", pointer);
        if (const std::optional<std::string> problem = PointerProblem(pointer)) {
          check.Report(at, *problem);
          continue;
        }
        std::optional<Distribution> d = ReadDistribution(value, at, &check);
        if (d) params.parameters.push_back({pointer, at, std::move(*d)});
      }
    }
  }
  if (result.problems.empty()) result.params = std::move(params);
  return result;
}

RobustnessParamsResult ParseRobustnessParams(std::string_view json_text) {
  JsonParseResult parsed = ParseJsonText(json_text);
  if (!parsed.ok()) {
    RobustnessParamsResult result;
    result.problems.push_back(*parsed.error);
    result.syntax_error = parsed.syntax_error;
    return result;
  }
  return ParseRobustnessParams(*parsed.value);
}

std::optional<Problem> AddParameterOption(std::string_view option, RobustnessParams* params) {
  const std::size_t equals = option.find('=');
  const std::string pointer(option.substr(0, equals));
  const std::string source = "--param " + PrintableText(pointer);
  if (equals == std::string_view::npos) {
    return Problem{
        source,
        "expected POINTER=DISTRIBUTION, e.g. /simulation/delay_s='{\"uniform\": [0.01, 0.03]}'"};
  }
  if (const std::optional<std::string> problem = PointerProblem(pointer))
    return Problem{source, *problem};
  const JsonParseResult parsed = ParseJsonText(option.substr(equals + 1));
  if (!parsed.ok()) {
    return Problem{source, "the distribution is not JSON: " + parsed.error->message};
  }
  std::vector<Problem> problems;
  detail::Checker check(&problems);
  const std::shared_ptr<const Json> held = JsonOf(*parsed.value);
  const Json& value = *held;
  std::optional<Distribution> d;
  if (value.is_object()) {
    d = ReadDistribution(value, source, &check);
  } else {
    d = Distribution{};
    d->values.push_back(*parsed.value);
    d->json = Json{{"fixed", value}}.dump();
  }
  if (!d) {
    const Problem& first = problems.front();
    return Problem{source, first.pointer == source
                               ? first.message
                               : first.pointer.substr(source.size()) + ": " + first.message};
  }
  std::erase_if(params->parameters,
                [&](const RobustnessParameter& p) { return p.pointer == pointer; });
  params->parameters.push_back({pointer, source, std::move(*d)});
  return std::nullopt;
}

TrialSeeds MakeTrialSeeds(std::uint32_t seed, int trial) {
  TrialSeeds seeds;
  seeds.key =
      SplitMix64((static_cast<std::uint64_t>(seed) << 32) + static_cast<std::uint32_t>(trial));
  seeds.simulation_seed = static_cast<std::uint32_t>(seeds.key & 0xffffffffULL);
  return seeds;
}

TrialDocument MakeTrialDocument(const JsonValue& task_document, const JsonValue& canonical_document,
                                const RobustnessParams& params, std::uint32_t seed, int trial) {
  TrialDocument out;
  out.trial = trial;
  const TrialSeeds seeds = MakeTrialSeeds(seed, trial);
  out.seed = seeds.simulation_seed;
  std::mt19937_64 rng(seeds.key);
  Json document = *JsonOf(task_document);
  const std::shared_ptr<const Json> canonical_held = JsonOf(canonical_document);
  const Json& canonical = *canonical_held;
  const bool seed_given =
      std::any_of(params.parameters.begin(), params.parameters.end(),
                  [](const RobustnessParameter& p) { return p.pointer == "/simulation/seed"; });
  if (!seed_given) {
    if (document.is_object()) {
      (void)WriteAt(&document, &canonical, {"simulation", "seed"}, Json(out.seed));
      out.sampled.emplace_back("/simulation/seed", Json(out.seed).dump());
    }
  }
  for (const RobustnessParameter& p : params.parameters) {
    Json value = Sample(p.distribution, rng);
    out.sampled.emplace_back(p.pointer, value.dump());
    if (p.pointer == "/simulation/seed" && value.is_number_unsigned() &&
        value.get<std::uint64_t>() <= 0xffffffffULL) {
      out.seed = static_cast<std::uint32_t>(value.get<std::uint64_t>());
    }
    const std::optional<std::vector<std::string>> tokens = PointerTokens(p.pointer);
    if (const std::optional<std::string> problem =
            WriteAt(&document, &canonical, *tokens, std::move(value))) {
      out.problems.push_back(
          {p.source, "cannot write " + PrintableText(p.pointer) + ": " + *problem});
    }
  }
  out.task_json = document.dump(2);
  return out;
}

std::vector<Problem> TrialProblems(const TrialDocument& document, const RobustnessParams& params,
                                   const std::vector<Problem>& task_problems) {
  auto within = [](const std::string& inner, const std::string& outer) {
    return inner == outer || inner.rfind(outer + "/", 0) == 0;
  };
  std::vector<Problem> problems;
  for (const Problem& problem : task_problems) {
    Problem out = problem;
    for (const RobustnessParameter& p : params.parameters) {
      if (!within(problem.pointer, p.pointer) && !within(p.pointer, problem.pointer)) continue;
      std::string value;
      for (const auto& [pointer, text] : document.sampled) {
        if (pointer == p.pointer) value = text;
      }
      out.pointer = p.source;
      out.message = "trial " + std::to_string(document.trial) + ": " + PrintableText(p.pointer) +
                    " = " + value + ": " +
                    (problem.pointer == p.pointer ? "" : PrintableText(problem.pointer) + ": ") +
                    problem.message;
      break;
    }
    problems.push_back(std::move(out));
  }
  return problems;
}

namespace {

// Accumulates maxima and squared sums of errors.
struct ErrorSums {
  double position_max = 0.0, position_sq = 0.0, attitude_max = 0.0, attitude_sq = 0.0, ee_max = 0.0,
         ee_sq = 0.0;
  int samples = 0;
  void Add(double position, double attitude, double ee) {
    position_max = std::max(position_max, position);
    attitude_max = std::max(attitude_max, attitude);
    ee_max = std::max(ee_max, ee);
    position_sq += position * position;
    attitude_sq += attitude * attitude;
    ee_sq += ee * ee;
    ++samples;
  }
  TrialErrors Errors() const {
    TrialErrors e;
    if (samples == 0) return e;
    e.position_max_m = position_max;
    e.attitude_max_rad = attitude_max;
    e.ee_max_m = ee_max;
    e.position_rmse_m = std::sqrt(position_sq / samples);
    e.attitude_rmse_rad = std::sqrt(attitude_sq / samples);
    e.ee_rmse_m = std::sqrt(ee_sq / samples);
    return e;
  }
};

// The failure category of a finished simulation (TrialOutcome::failure).
std::string FailureCategory(const sim::SimulationResult& result) {
  switch (result.status) {
    case sim::SimulationStatus::kSuccess:
      return "";
    case sim::SimulationStatus::kStepFailed:
      for (const sim::StepSimulation& s : result.steps) {
        if (!s.success) return s.action + "_failed";
      }
      return "step_failed";
    case sim::SimulationStatus::kIncompletePlan:
      return "plan_failed";
    case sim::SimulationStatus::kDiverged:
      return "diverged";
    case sim::SimulationStatus::kCancelled:
      return "cancelled";
    case sim::SimulationStatus::kInvalidPlan:
    case sim::SimulationStatus::kInvalidTask:
      return "invalid";
  }
  return "invalid";
}

}  // namespace

TrialOutcome TrialOutcomeFromSimulation(const planner::Task& task, const TrialDocument& document,
                                        const sim::SimulationResult& result) {
  TrialOutcome out;
  out.trial = document.trial;
  out.seed = result.seed;
  out.sampled = document.sampled;
  out.status = sim::SimulationStatusName(result.status);
  out.message = result.message;
  out.failed_step = result.failed_step;
  out.failure = FailureCategory(result);
  out.simulated_s = result.simulated_time_s;

  // Position, attitude and end-effector errors per sample of the time series.
  const sim::TimeSeries& ts = result.timeseries;
  auto column = [&ts](const std::string& name) {
    const auto it = std::find(ts.columns.begin(), ts.columns.end(), name);
    return it == ts.columns.end() ? -1 : static_cast<int>(it - ts.columns.begin());
  };
  static const char* kBase[] = {"x", "y", "z", "roll", "pitch", "yaw"};
  std::vector<int> ref_base, base;
  for (const char* name : kBase) {
    ref_base.push_back(column(std::string("ref_") + name));
    base.push_back(column(name));
  }
  const planner::Model* model = task.robot.model.get();
  std::vector<int> ref_arm, arm, arm_q;
  int ee_link = -1;
  if (model != nullptr) {
    if (const std::optional<int> link = model->FindLink(task.robot.end_effector)) ee_link = *link;
    for (std::size_t j = 0; j < task.robot.arm_joints.size(); ++j) {
      const std::optional<int> joint = model->FindJoint(task.robot.arm_joints[j]);
      ref_arm.push_back(column("ref_arm_" + std::to_string(j + 1)));
      arm.push_back(column("arm_" + std::to_string(j + 1)));
      arm_q.push_back(joint ? model->joint(*joint).q_index : -1);
    }
  }
  const int step_column = column("step");
  const bool columns_ok =
      step_column >= 0 &&
      std::none_of(ref_base.begin(), ref_base.end(), [](int c) { return c < 0; }) &&
      std::none_of(base.begin(), base.end(), [](int c) { return c < 0; });
  const int num_steps = static_cast<int>(result.steps.size());
  std::vector<ErrorSums> step_sums(num_steps);
  ErrorSums total;
  if (columns_ok) {
    planner::KinematicsData data;
    Eigen::VectorXd q_ref, q;
    if (model != nullptr && ee_link >= 0) {
      data = planner::MakeKinematicsData(*model);
      q_ref = model->HomePositions();
      q = q_ref;
    }
    Eigen::Matrix<double, 6, 1> ref_config, config;
    for (int r = 0; r < ts.num_rows(); ++r) {
      for (int i = 0; i < 6; ++i) {
        ref_config(i) = ts.at(r, ref_base[i]);
        config(i) = ts.at(r, base[i]);
      }
      const Eigen::Isometry3d X_W_ref = planner::PoseFromBaseConfiguration(ref_config);
      const Eigen::Isometry3d X_W_base = planner::PoseFromBaseConfiguration(config);
      const double position = (X_W_ref.translation() - X_W_base.translation()).norm();
      const double attitude =
          Eigen::AngleAxisd(X_W_ref.linear().transpose() * X_W_base.linear()).angle();
      double ee = 0.0;
      if (q.size() > 0) {
        for (std::size_t j = 0; j < arm_q.size(); ++j) {
          if (arm_q[j] < 0 || ref_arm[j] < 0 || arm[j] < 0) continue;
          q_ref(arm_q[j]) = ts.at(r, ref_arm[j]);
          q(arm_q[j]) = ts.at(r, arm[j]);
        }
        planner::CalcForwardKinematics(*model, X_W_ref, q_ref, &data);
        const Eigen::Vector3d p_W_ref = data.X_WL[ee_link].translation();
        planner::CalcForwardKinematics(*model, X_W_base, q, &data);
        ee = (p_W_ref - data.X_WL[ee_link].translation()).norm();
      }
      total.Add(position, attitude, ee);
      const int step = static_cast<int>(ts.at(r, step_column));
      if (step >= 0 && step < num_steps) step_sums[step].Add(position, attitude, ee);
    }
  }
  out.errors = total.Errors();
  for (int s = 0; s < num_steps; ++s) {
    TrialStepOutcome step;
    step.success = result.steps[s].success;
    step.message = result.steps[s].message;
    step.errors = step_sums[s].Errors();
    out.steps.push_back(std::move(step));
  }
  return out;
}

TrialOutcome CrashedTrial(const TrialDocument& document, const std::string& message) {
  TrialOutcome out;
  out.trial = document.trial;
  out.seed = document.seed;
  out.sampled = document.sampled;
  out.status = "crashed";
  out.failure = "crashed";
  out.message = message;
  return out;
}

namespace {

// Non-finite numbers have no JSON form: null, read back as NaN.
Json Number(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }
double NumberFrom(const Json& v) {
  return v.is_number() ? v.get<double>() : std::numeric_limits<double>::quiet_NaN();
}

Json ErrorsJson(const TrialErrors& e) {
  return Json{{"position_max_m", Number(e.position_max_m)},
              {"position_rmse_m", Number(e.position_rmse_m)},
              {"attitude_max_rad", Number(e.attitude_max_rad)},
              {"attitude_rmse_rad", Number(e.attitude_rmse_rad)},
              {"ee_max_m", Number(e.ee_max_m)},
              {"ee_rmse_m", Number(e.ee_rmse_m)}};
}

TrialErrors ErrorsFrom(const Json& j) {
  TrialErrors e;
  e.position_max_m = NumberFrom(j.at("position_max_m"));
  e.position_rmse_m = NumberFrom(j.at("position_rmse_m"));
  e.attitude_max_rad = NumberFrom(j.at("attitude_max_rad"));
  e.attitude_rmse_rad = NumberFrom(j.at("attitude_rmse_rad"));
  e.ee_max_m = NumberFrom(j.at("ee_max_m"));
  e.ee_rmse_m = NumberFrom(j.at("ee_rmse_m"));
  return e;
}

}  // namespace

namespace detail {

Json TrialJson(const TrialOutcome& t) {
  Json sampled = Json::object();
  for (const auto& [pointer, text] : t.sampled) sampled[pointer] = Json::parse(text);
  Json steps = Json::array();
  for (const TrialStepOutcome& s : t.steps) {
    steps.push_back(
        Json{{"success", s.success}, {"message", s.message}, {"errors", ErrorsJson(s.errors)}});
  }
  return Json{{"trial", t.trial},
              {"seed", t.seed},
              {"sampled", std::move(sampled)},
              {"status", t.status},
              {"message", t.message},
              {"failed_step", t.failed_step >= 0 ? Json(t.failed_step) : Json(nullptr)},
              {"failure", t.failure.empty() ? Json(nullptr) : Json(t.failure)},
              {"simulated_s", Number(t.simulated_s)},
              {"errors", ErrorsJson(t.errors)},
              {"steps", std::move(steps)}};
}

}  // namespace detail

std::string TrialOutcomeToJson(const TrialOutcome& outcome) {
  return detail::TrialJson(outcome).dump();
}

TrialOutcome TrialOutcomeFromJson(std::string_view line) {
  const detail::Parsed<Json> parsed =
      detail::ParseJson<Json>(line, {.max_depth = 64, .collect_repeated_keys = false});
  if (!parsed.value) throw std::invalid_argument("a trial's line is not JSON");
  try {
    const Json& j = *parsed.value;
    TrialOutcome t;
    t.trial = j.at("trial").get<int>();
    t.seed = j.at("seed").get<std::uint32_t>();
    for (const auto& [pointer, value] : j.at("sampled").items())
      t.sampled.emplace_back(pointer, value.dump());
    t.status = j.at("status").get<std::string>();
    t.message = j.at("message").get<std::string>();
    t.failed_step = j.at("failed_step").is_null() ? -1 : j.at("failed_step").get<int>();
    t.failure = j.at("failure").is_null() ? "" : j.at("failure").get<std::string>();
    t.simulated_s = NumberFrom(j.at("simulated_s"));
    t.errors = ErrorsFrom(j.at("errors"));
    for (const Json& s : j.at("steps")) {
      TrialStepOutcome step;
      step.success = s.at("success").get<bool>();
      step.message = s.at("message").get<std::string>();
      step.errors = ErrorsFrom(s.at("errors"));
      t.steps.push_back(std::move(step));
    }
    return t;
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(std::string("a trial's line is malformed: ") + e.what());
  }
}

std::pair<double, double> WilsonInterval95(int successes, int trials) {
  if (trials <= 0) return {0.0, 1.0};
  constexpr double z = 1.959963984540054;
  const double n = trials;
  const double p = successes / n;
  const double denominator = 1.0 + z * z / n;
  const double centre = (p + z * z / (2.0 * n)) / denominator;
  const double half = z * std::sqrt(p * (1.0 - p) / n + z * z / (4.0 * n * n)) / denominator;
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

double Percentile(std::vector<double> values, double p) {
  std::erase_if(values, [](double v) { return !std::isfinite(v); });
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(values.begin(), values.end());
  const double rank = std::clamp(p, 0.0, 100.0) / 100.0 * static_cast<double>(values.size() - 1);
  const std::size_t below = static_cast<std::size_t>(std::floor(rank));
  const std::size_t above = std::min(below + 1, values.size() - 1);
  return values[below] + (rank - static_cast<double>(below)) * (values[above] - values[below]);
}

}  // namespace uamp::proto
