#pragma once

// One request line of the protocol, without the socket: proto reads the line (JSON, the JSON-RPC
// 2.0 envelope, the params; uamp/proto/rpc.h), this decides what each request gets: an answer at
// once (errors, the light methods), the connection's `cancel`, or work for the pool. The connection
// (server.cpp) adds what needs its state: `cancel`, the in-flight ids, the worker pool. Also the
// entry point of the protocol fuzzer (tests/fuzz/rpc_line_fuzzer.cpp).

#include <string>
#include <vector>

#include "methods.h"
#include "reply.h"
#include "uamp/proto/rpc.h"

namespace uamp::server {

/// One request of a line (a batch has one per member).
struct Envelope {
  enum class Kind {
    kReply,   ///< Answer `reply` at once (an invalid request, ping, server.info, …).
    kCancel,  ///< `cancel`: the connection looks `cancel_id` up.
    kWork,    ///< A pool method whose params proto accepted.
  };
  Kind kind = Kind::kReply;
  Reply reply;               ///< kReply: the answer.
  std::string id = "null";   ///< JSON text; "null" when unknown (or a notification's).
  bool notification = false;
  std::string method = "?";  ///< For the log: the method, or "(parse error)", "(too large)".
  std::string cancel_id;     ///< kCancel: the id to cancel, as JSON text.
  proto::TaskMethodParams params;  ///< kWork: the params.
  double timeout_s = 0.0;    ///< kWork: the request's timeout (Methods::Timeout).
};

/// What one line asks for.
struct ParsedLine {
  bool blank = false;              ///< Nothing but spaces, tabs and CRs: no answer.
  bool batch = false;              ///< An array: answer one array once every member is done.
  std::vector<Envelope> requests;  ///< Not a batch: exactly one (unless blank).
};

/// Reads one line (without its '\n'; a trailing '\r' is ignored; proto::ReadRpcLine) and decides
/// each request's answer. server.info reports `running` and `queued` as its load. Never throws for
/// any bytes. `line` is consumed: emptied once parsed, so a large line's memory is freed early.
ParsedLine ParseRequestLine(std::string& line, const Methods& methods, int running, int queued);

}  // namespace uamp::server
