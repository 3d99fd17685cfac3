#pragma once

/// @file
/// The requests of the service: JSON-RPC 2.0, one JSON value per line (protocol.md, "Wire
/// protocol"). ReadRpcLine parses a line once (json.h) and checks each request's envelope and the
/// params of the contract's methods, so the server works on typed requests and parses no JSON
/// itself; writing the responses is the server's.
///
/// A request is answered with one of these errors, in this order of checks:
///  - kParseError: the line is not JSON (not UTF-8, a syntax error), id null; the message gives the
///    column (the line is 1) and the pointer of the value where the line stops being JSON
///    (`parse error: line 1, column 73 (at /params/task/a/0): number 1e999 does not fit a double`),
///    RpcError::syntax_error the same as data;
///  - kInvalidRequest: nesting deeper than kMaxJsonDepth anywhere in the line (counted on the text,
///    before parsing), an empty batch, a request that is not an object, an "id" that is not a
///    string, number or null, a member other than jsonrpc/method/params/id/token, a "token" that
///    is not a string, "jsonrpc" not "2.0",
///    "method" missing or not a string, "params" neither an object nor an array, a key repeated
///    anywhere in the request except inside params.task (a task's repeated key is a problem of the
///    task document: it stays with TaskMethodParams::task for ParseTask to report);
///  - kInvalidParams (error.data.problems, pointers relative to params): `ping` or `server.info`
///    with params other than empty ones; `cancel` without exactly {"id": ...}; `task.validate`,
///    `plan`, `simulate`, `plan_and_simulate` whose params are not an object, have a key the method
///    does not take (task.validate: task; simulate: task, plan, timeout_s; plan and
///    plan_and_simulate: task, timeout_s, plus plan_and_simulate's progress; execute: task,
///    max_replans_per_step, replan_budget_s, progress, timeout_s; robustness: task, plan, trials,
///    params, seed, timeout_s), lack `task` (or simulate's `plan`, robustness's `trials`), have a
///    `timeout_s` that is not a number > 0, or (robustness) `trials` that is not an integer 1 …
///    kMaxRobustnessRequestTrials or a `seed` that is not an integer 0 … 4294967295; `bench.run`
///    whose params are not an object or have a `timeout_s` that is not a number > 0 (the rest of
///    its params is read on a worker).
/// Where a check looks at the members of an object in turn (unknown members, unknown params), it
/// takes them in key order, and the task and plan documents of a request are read in key order.
/// A method outside the contract passes with its name only (the server answers it -32601).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "uamp/proto/json.h"
#include "uamp/proto/problem.h"

namespace uamp::proto {

/// JSON-RPC error codes of the contract (protocol.md).
namespace rpc_error {
inline constexpr int kParseError = -32700;      ///< Not JSON, or not UTF-8.
inline constexpr int kInvalidRequest = -32600;  ///< JSON, but not a JSON-RPC 2.0 request.
inline constexpr int kMethodNotFound = -32601;
inline constexpr int kInvalidParams = -32602;   ///< error.data.problems: [{pointer, message}].
inline constexpr int kInternalError = -32603;
inline constexpr int kCancelled = -32800;       ///< Stopped by `cancel` or by the shutdown.
inline constexpr int kTimeout = -32001;         ///< The request's timeout_s ran out.
inline constexpr int kBusy = -32002;            ///< The work queue is full.
inline constexpr int kTooLarge = -32003;        ///< A line longer than the server's limit.
/// The server needs a token (`uamp serve --token-file`) and the request's was missing or wrong.
inline constexpr int kUnauthorized = -32004;
}  // namespace rpc_error

/// An error answer.
struct RpcError {
  int code = 0;         ///< A rpc_error code.
  std::string message;  ///< error.message.
  /// error.data.problems, pointers relative to params; empty: the error has no data.
  std::vector<Problem> problems;
  /// kParseError: where the line stops being JSON (error.data {line, column, pointer}, the pointer
  /// into the request line).
  std::optional<JsonSyntaxError> syntax_error;
};

/// The most trials one `robustness` request may ask for (the server's timeout bounds it too).
inline constexpr int kMaxRobustnessRequestTrials = 100000;

/// The params of `task.validate`, `plan`, `simulate`, `plan_and_simulate` and `robustness`.
/// The largest max_replans_per_step of an `execute` request (exec::kMaxReplansPerStep).
inline constexpr int kMaxReplansPerStepParam = 100;

struct TaskMethodParams {
  JsonValue task;                   ///< params.task, not checked yet: ParseTask reads it.
  std::optional<JsonValue> plan;    ///< simulate: params.plan, not checked yet: PlanFromJson reads it.
  std::optional<double> timeout_s;  ///< When given: finite and > 0 [s].
  /// bench.run: the params object, not checked yet: BenchRunParamsFromJson (bench_run.h) reads it.
  std::optional<JsonValue> bench;
  /// robustness: params.trials (1 … kMaxRobustnessRequestTrials), params.seed (default 0) and
  /// params.params, the parameter document, not checked yet (ParseRobustnessParams, robustness.h).
  int trials = 0;
  std::uint32_t seed = 0;
  std::optional<JsonValue> robustness_params;
  /// plan_and_simulate, execute: params.progress, send progress notifications (default false).
  bool progress = false;
  /// execute: params.max_replans_per_step (0 … kMaxReplansPerStepParam, default 3) and
  /// params.replan_budget_s ((0, 86400] s, default 30); uamp/exec/execute.h.
  int max_replans_per_step = 3;
  double replan_budget_s = 30.0;
};

/// One request of a line, after the checks of its envelope and of its method's params.
struct RpcRequest {
  /// When set, the request is answered with this error and nothing else is done.
  std::optional<RpcError> error;
  /// The id as JSON text (a string, a number or null): "null" when the request has none, or none
  /// could be read.
  std::string id = "null";
  /// The request has no "id" (and its envelope is valid): it gets no answer.
  bool notification = false;
  /// The method; empty when the line is not JSON or the envelope is invalid.
  std::string method;
  /// The params of the task methods (when there is no error).
  TaskMethodParams task_params;
  /// `cancel` (when there is no error): the id of the request to cancel, as JSON text.
  std::string cancel_id;
  /// The request's "token" member (the server's shared secret), when it has one. Read before the
  /// checks of the params, so that the server can check it before answering their errors.
  std::optional<std::string> token;
};

/// What one line asks for.
struct RpcLine {
  bool blank = false;                ///< Nothing but spaces, tabs and CRs: no answer.
  bool batch = false;                ///< An array: answered by one array once every member is done.
  std::vector<RpcRequest> requests;  ///< Not a batch: exactly one (unless blank).
};

/// The kInvalidParams error of one problem: message "invalid params: POINTER: message".
RpcError InvalidParams(const std::string& pointer, const std::string& message);

/// A request line (with '\n') of a method without params (ping, server.info) with id `id`,
/// carrying `token` unless it is empty.
std::string RequestLineWithoutParams(const std::string& method, int id, const std::string& token);

/// Reads one line (without its '\n'; a trailing '\r' is ignored). Never throws for any bytes.
/// `line` is consumed: emptied once parsed, so that a large line's memory is freed early.
RpcLine ReadRpcLine(std::string& line);

}  // namespace uamp::proto
