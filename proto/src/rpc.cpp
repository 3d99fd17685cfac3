// The JSON-RPC 2.0 envelope of a request line and the params of the contract's methods.

#include "uamp/proto/rpc.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <utility>

#include "json_value.h"

namespace uamp::proto {
namespace {

using detail::RepeatedKey;
using detail::SortedJson;

bool IsBlank(const std::string& line) {
  return line.find_first_not_of(" \t\r") == std::string::npos;
}

RpcRequest Failed(int code, std::string message, std::vector<Problem> problems = {}) {
  RpcRequest request;
  request.error = RpcError{code, std::move(message), std::move(problems)};
  return request;
}

std::string Join(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

bool IsTaskMethod(const std::string& method) {
  return method == "task.validate" || method == "plan" || method == "simulate" ||
         method == "plan_and_simulate" || method == "robustness" || method == "execute";
}

// Keys each task method accepts in its params object; the first is required.
std::vector<std::string> ParamKeys(const std::string& method) {
  if (method == "task.validate") return {"task"};
  if (method == "simulate") return {"task", "plan", "timeout_s"};
  if (method == "robustness") return {"task", "plan", "trials", "params", "seed", "timeout_s"};
  if (method == "plan_and_simulate") return {"task", "progress", "timeout_s"};
  if (method == "execute") {
    return {"task", "max_replans_per_step", "replan_budget_s", "progress", "timeout_s"};
  }
  return {"task", "timeout_s"};  // plan
}

// The keys of ParamKeys a method requires.
bool RequiredKey(const std::string& method, const std::string& key) {
  if (key == "task") return true;
  if (key == "plan") return method == "simulate";
  return method == "robustness" && key == "trials";
}

// A number with an integral value in [lower, upper]; nullopt otherwise.
std::optional<std::int64_t> IntegerIn(const SortedJson& value, std::int64_t lower,
                                      std::int64_t upper) {
  if (!value.is_number()) return std::nullopt;
  const double v = value.get<double>();
  if (!(v >= static_cast<double>(lower) && v <= static_cast<double>(upper)) || std::floor(v) != v) {
    return std::nullopt;
  }
  return static_cast<std::int64_t>(v);
}

// A member of a request as a value of its own, with the repeated keys below it.
JsonValue Take(SortedJson* member, const std::vector<RepeatedKey>& repeated,
               const std::string& pointer) {
  return JsonValue(std::make_shared<const JsonValue::Impl>(
      std::make_shared<const SortedJson>(std::move(*member)), detail::RepeatedBelow(repeated, pointer)));
}

// The params of a task method; `params` is null when the request has none.
std::optional<RpcError> ReadTaskParams(const std::string& method, SortedJson* params,
                                       const std::vector<RepeatedKey>& repeated,
                                       TaskMethodParams* out) {
  const std::vector<std::string> keys = ParamKeys(method);
  if (params == nullptr || !params->is_object()) {
    return InvalidParams("", method + " takes its params by name: an object with the keys " + Join(keys));
  }
  for (const auto& [key, value] : params->items()) {
    if (std::find(keys.begin(), keys.end(), key) == keys.end()) {
      return InvalidParams(PointerAppend("", key),
                           "unknown key \"" + key + "\" (valid keys: " + Join(keys) + ")");
    }
  }
  for (const std::string& key : keys) {
    if (RequiredKey(method, key) && !params->contains(key)) {
      return InvalidParams("/" + key, "missing required key \"" + key + "\"");
    }
  }
  if (params->contains("timeout_s")) {
    const SortedJson& t = params->at("timeout_s");
    if (!t.is_number() || !(t.get<double>() > 0.0) || !std::isfinite(t.get<double>())) {
      return InvalidParams("/timeout_s", "timeout_s must be a number of seconds > 0");
    }
    out->timeout_s = t.get<double>();
  }
  if (method == "robustness") {
    const std::optional<std::int64_t> trials =
        IntegerIn(params->at("trials"), 1, kMaxRobustnessRequestTrials);
    if (!trials) {
      return InvalidParams("/trials", "trials must be an integer from 1 to " +
                                          std::to_string(kMaxRobustnessRequestTrials));
    }
    out->trials = static_cast<int>(*trials);
    if (params->contains("seed")) {
      const std::optional<std::int64_t> seed = IntegerIn(params->at("seed"), 0, 4294967295LL);
      if (!seed) return InvalidParams("/seed", "seed must be an integer from 0 to 4294967295");
      out->seed = static_cast<std::uint32_t>(*seed);
    }
    if (params->contains("params")) {
      out->robustness_params = Take(&params->at("params"), repeated, "/params/params");
    }
  }
  if (params->contains("progress")) {
    const SortedJson& p = params->at("progress");
    if (!p.is_boolean()) return InvalidParams("/progress", "progress must be true or false");
    out->progress = p.get<bool>();
  }
  if (params->contains("max_replans_per_step")) {
    const std::optional<std::int64_t> n =
        IntegerIn(params->at("max_replans_per_step"), 0, kMaxReplansPerStepParam);
    if (!n) {
      return InvalidParams("/max_replans_per_step",
                           "max_replans_per_step must be an integer from 0 to " +
                               std::to_string(kMaxReplansPerStepParam));
    }
    out->max_replans_per_step = static_cast<int>(*n);
  }
  if (params->contains("replan_budget_s")) {
    const SortedJson& b = params->at("replan_budget_s");
    if (!b.is_number() || !(b.get<double>() > 0.0) || !(b.get<double>() <= 86400.0)) {
      return InvalidParams("/replan_budget_s",
                           "replan_budget_s must be a number of seconds in (0, 86400]");
    }
    out->replan_budget_s = b.get<double>();
  }
  out->task = Take(&params->at("task"), repeated, "/params/task");
  if (params->contains("plan")) out->plan = Take(&params->at("plan"), repeated, "/params/plan");
  return std::nullopt;
}

// The params of bench.run: an object, kept whole (the worker reads it, bench_run.h), and its
// timeout_s.
std::optional<RpcError> ReadBenchRunParams(SortedJson* params,
                                           const std::vector<RepeatedKey>& repeated,
                                           TaskMethodParams* out) {
  if (params == nullptr || !params->is_object()) {
    return InvalidParams("",
                         "bench.run takes its params by name: an object with the keys suite, "
                         "index, name, timeout_s");
  }
  if (params->contains("timeout_s")) {
    const SortedJson& t = params->at("timeout_s");
    if (!t.is_number() || !(t.get<double>() > 0.0) || !std::isfinite(t.get<double>())) {
      return InvalidParams("/timeout_s", "timeout_s must be a number of seconds > 0");
    }
    out->timeout_s = t.get<double>();
  }
  out->bench = Take(params, repeated, "/params");
  return std::nullopt;
}

// The checks of one request (a line's value or a batch member); `repeated`: its repeated keys,
// pointers relative to it.
RpcRequest Check(SortedJson message, const std::vector<RepeatedKey>& repeated) {
  RpcRequest request;
  auto invalid = [&request](const std::string& why) {
    request.error = RpcError{rpc_error::kInvalidRequest, "invalid request: " + why, {}};
    return std::move(request);
  };
  if (!message.is_object()) return invalid("a request must be a JSON object");
  // Invalid requests are answered even without an id (JSON-RPC 2.0, section 5).
  const bool notification = !message.contains("id");
  if (!notification) {
    const SortedJson& id = message["id"];
    if (!id.is_string() && !id.is_number() && !id.is_null()) {
      return invalid("\"id\" must be a string, a number or null");
    }
    request.id = id.dump();
  }
  for (const auto& [key, value] : message.items()) {
    if (key != "jsonrpc" && key != "method" && key != "params" && key != "id" && key != "token") {
      return invalid("unknown member \"" + key +
                     "\" (members: jsonrpc, method, params, id, token)");
    }
  }
  if (message.contains("token")) {
    if (!message["token"].is_string()) return invalid("\"token\" must be a string");
    request.token = message["token"].get<std::string>();
  }
  if (!message.contains("jsonrpc") || message["jsonrpc"] != "2.0") {
    return invalid("\"jsonrpc\" must be \"2.0\"");
  }
  if (!message.contains("method")) return invalid("missing member \"method\"");
  if (!message["method"].is_string()) return invalid("\"method\" must be a string");
  SortedJson* params = nullptr;
  if (message.contains("params")) {
    params = &message["params"];
    if (!params->is_object() && !params->is_array()) {
      return invalid("\"params\" must be an object or an array");
    }
  }
  // Repeated keys inside params.task are problems of the task document (as in a task file);
  // anywhere else the request is ambiguous.
  for (const RepeatedKey& k : repeated) {
    if (!k.pointer.starts_with("/params/task/")) {
      return invalid("key \"" + k.key + "\" appears more than once at " + k.pointer);
    }
  }
  request.method = message["method"].get<std::string>();
  request.notification = notification;

  const std::string& method = request.method;
  if (method == "ping" || method == "server.info") {
    if (params != nullptr && !params->empty()) {
      request.error = RpcError{rpc_error::kInvalidParams, "invalid params: " + method + " takes none",
                               {{"", method + " takes no params"}}};
    }
  } else if (method == "cancel") {
    if (params == nullptr || !params->is_object() || !params->contains("id") || params->size() != 1) {
      request.error = RpcError{rpc_error::kInvalidParams,
                               "invalid params: cancel takes {\"id\": <id of a request in flight>}",
                               {{params != nullptr && params->is_object() ? "/id" : "",
                                 "expected {\"id\": <id of a request in flight>}"}}};
    } else {
      request.cancel_id = (*params)["id"].dump();
    }
  } else if (IsTaskMethod(method)) {
    request.error = ReadTaskParams(method, params, repeated, &request.task_params);
  } else if (method == "bench.run") {
    request.error = ReadBenchRunParams(params, repeated, &request.task_params);
  }
  return request;
}

}  // namespace

RpcError InvalidParams(const std::string& pointer, const std::string& message) {
  return {rpc_error::kInvalidParams, "invalid params: " + FormatProblem({pointer, message}),
          {{pointer, message}}};
}

RpcLine ReadRpcLine(std::string& line) {
  RpcLine out;
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (IsBlank(line)) {
    out.blank = true;
    return out;
  }
  const auto too_deep = [] {
    return Failed(rpc_error::kInvalidRequest, "the request nests arrays and objects deeper than " +
                                                  std::to_string(kMaxJsonDepth) + " levels");
  };
  // Counted on the text first, so that a line this deep is refused whatever else is wrong with it.
  if (detail::NestingDepth(line, kMaxJsonDepth) > kMaxJsonDepth) {
    out.requests.push_back(too_deep());
    return out;
  }
  detail::Parsed<SortedJson> parsed = detail::ParseJson<SortedJson>(
      line, {.max_depth = kMaxJsonDepth, .collect_repeated_keys = true});
  if (parsed.too_deep) {
    out.requests.push_back(too_deep());
    return out;
  }
  if (!parsed.value) {
    RpcRequest failed = Failed(rpc_error::kParseError,
                               "parse error: " + FormatJsonSyntaxError(*parsed.syntax_error));
    failed.error->syntax_error = std::move(parsed.syntax_error);
    out.requests.push_back(std::move(failed));
    return out;
  }
  line.clear();
  line.shrink_to_fit();
  SortedJson& message = *parsed.value;
  if (!message.is_array()) {
    out.requests.push_back(Check(std::move(message), parsed.repeated));
    return out;
  }
  if (message.empty()) {
    out.requests.push_back(Failed(rpc_error::kInvalidRequest, "invalid request: an empty batch"));
    return out;
  }
  out.batch = true;
  for (std::size_t i = 0; i < message.size(); ++i) {
    out.requests.push_back(
        Check(std::move(message[i]), detail::RepeatedBelow(parsed.repeated, "/" + std::to_string(i))));
  }
  return out;
}

std::string RequestLineWithoutParams(const std::string& method, int id, const std::string& token) {
  nlohmann::json request = {{"jsonrpc", "2.0"}, {"id", id}, {"method", method}};
  if (!token.empty()) request["token"] = token;
  return request.dump() + "\n";
}

}  // namespace uamp::proto
