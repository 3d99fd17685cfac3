#pragma once

// One request line of the protocol, without the socket: JSON parsing (with repeated keys), the
// JSON-RPC 2.0 envelope checks and the answers of the light methods. The connection (server.cpp)
// adds what needs its state: `cancel`, the in-flight ids, the worker pool. Also the entry point of
// the protocol fuzzer (tests/fuzz/rpc_line_fuzzer.cpp).

#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "methods.h"
#include "reply.h"
#include "uamp/proto/problem.h"

namespace uamp::server {

/// Nesting deeper than this is refused before parsing (the task format allows 128 levels).
inline constexpr int kMaxEnvelopeDepth = 256;

/// One request of a line (a batch has one per member), after the envelope checks.
struct Envelope {
  enum class Kind {
    kReply,   ///< Answer `reply` at once (an invalid request, ping, server.info, …).
    kCancel,  ///< `cancel`: the connection looks the id up.
    kWork,    ///< A pool method whose params passed Methods::CheckParams.
  };
  Kind kind = Kind::kReply;
  Reply reply;               ///< kReply: the answer.
  nlohmann::json id;         ///< null when unknown (or a notification's).
  bool notification = false;
  std::string method = "?";  ///< For the log: the method, or "(parse error)", "(too large)".
  bool has_params = false;
  nlohmann::json params;     ///< kCancel, kWork: the params (when has_params).
  /// kWork: problems of the task document the parser cannot see once the JSON is parsed
  /// (repeated keys), pointers relative to the task.
  std::vector<proto::Problem> task_problems;
  double timeout_s = 0.0;    ///< kWork: the request's timeout (Methods::CheckParams).
};

/// What one line asks for.
struct ParsedLine {
  bool blank = false;            ///< Nothing but spaces, tabs and CRs: no answer.
  bool batch = false;            ///< An array: answer one array once every member is done.
  std::vector<Envelope> requests;  ///< Not a batch: exactly one (unless blank).
};

/// Parses one line (without its '\n'; a trailing '\r' is ignored) and checks each request's
/// envelope. server.info reports `running` and `queued` as its load. Never throws for any bytes.
/// `line` is consumed: emptied once parsed, so a large line's memory is freed early.
ParsedLine ParseRequestLine(std::string& line, const Methods& methods, int running, int queued);

}  // namespace uamp::server
