#include "envelope.h"

#include <utility>

namespace uamp::server {
namespace {

Envelope Decide(proto::RpcRequest request, const Methods& methods, int running, int queued) {
  Envelope e;
  e.id = std::move(request.id);
  e.notification = request.notification;
  if (!request.method.empty()) {
    e.method = std::move(request.method);
  } else if (request.error && request.error->code == error::kParseError) {
    e.method = "(parse error)";
  }
  // The envelope's errors come first; then the token, before anything about the method is said.
  if (request.error && request.error->code != error::kInvalidParams) {
    e.reply = ErrorReply(*request.error);
    return e;
  }
  const std::string& token = methods.options().token;
  if (!token.empty() && e.method != "ping" && !TokenMatches(request.token, token)) {
    e.reply = Reply::Error(
        error::kUnauthorized,
        request.token ? "unauthorized: the token is wrong"
                      : "unauthorized: this server needs a token; send it as the request's "
                        "\"token\" member (README, \"Access control\")");
    return e;
  }
  if (request.error) {
    e.reply = ErrorReply(*request.error);
    return e;
  }
  const std::string& method = e.method;
  if (method == "ping") {
    e.reply = Reply::Result({{"pong", true}});
    return e;
  }
  if (method == "server.info") {
    e.reply = Reply::Result(methods.Info(running, queued));
    return e;
  }
  if (method == "cancel") {
    e.kind = Envelope::Kind::kCancel;
    e.cancel_id = std::move(request.cancel_id);
    return e;
  }
  if (!IsPoolMethod(method)) {
    std::string names;
    for (const std::string& m : MethodNames()) names += (names.empty() ? "" : ", ") + m;
    e.reply = Reply::Error(error::kMethodNotFound,
                           "method not found: \"" + method + "\" (methods: " + names + ")");
    return e;
  }
  if (e.notification) {
    // Nobody would receive the outcome of this work, and it cannot be cancelled by id.
    e.reply = Reply::Error(error::kInvalidRequest, "not run: a notification gets no answer");
    return e;
  }
  e.kind = Envelope::Kind::kWork;
  e.timeout_s = methods.Timeout(request.task_params.timeout_s);
  e.params = std::move(request.task_params);
  return e;
}

}  // namespace

ParsedLine ParseRequestLine(std::string& line, const Methods& methods, int running, int queued) {
  proto::RpcLine read = proto::ReadRpcLine(line);
  ParsedLine out;
  out.blank = read.blank;
  out.batch = read.batch;
  for (proto::RpcRequest& request : read.requests) {
    out.requests.push_back(Decide(std::move(request), methods, running, queued));
  }
  return out;
}

}  // namespace uamp::server
