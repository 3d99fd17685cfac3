#pragma once

// What a method produces, and the JSON-RPC response lines built from it.

#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "uamp/proto/problem.h"
#include "uamp/proto/rpc.h"

namespace uamp::server {

struct Reply {
  bool is_error = false;
  std::string result_text;  ///< The result as JSON text (when !is_error).
  int code = 0;             ///< JSON-RPC error code (when is_error).
  std::string message;
  nlohmann::json data;      ///< error.data; null: none.

  static Reply Result(const nlohmann::json& result) { return Raw(result.dump()); }
  static Reply Raw(std::string text) {
    Reply r;
    r.result_text = std::move(text);
    return r;
  }
  static Reply Error(int code, std::string message, nlohmann::json data = nullptr) {
    Reply r;
    r.is_error = true;
    r.code = code;
    r.message = std::move(message);
    r.data = std::move(data);
    return r;
  }
};

/// Problems as error.data.problems (or a result's list): [{pointer, message}], each pointer after
/// `prefix`.
inline nlohmann::json ProblemsJson(const std::vector<proto::Problem>& problems,
                                   const std::string& prefix) {
  nlohmann::json list = nlohmann::json::array();
  for (const proto::Problem& p : problems) {
    list.push_back({{"pointer", prefix + p.pointer}, {"message", p.message}});
  }
  return list;
}

/// The answer of an error found while reading a request (data: its problems, when it has any; a
/// parse error's position, {line, column, pointer}).
inline Reply ErrorReply(const proto::RpcError& error) {
  if (error.syntax_error) {
    return Reply::Error(error.code, error.message,
                        {{"line", error.syntax_error->line},
                         {"column", error.syntax_error->column},
                         {"pointer", error.syntax_error->pointer}});
  }
  return Reply::Error(error.code, error.message,
                      error.problems.empty()
                          ? nlohmann::json(nullptr)
                          : nlohmann::json{{"problems", ProblemsJson(error.problems, "")}});
}

/// The response line (without the newline) to the request with `id` (JSON text; "null" when it is
/// unknown).
inline std::string ResponseLine(const std::string& id, const Reply& reply) {
  std::string line = R"({"jsonrpc":"2.0","id":)" + id;
  if (reply.is_error) {
    nlohmann::json error = {{"code", reply.code}, {"message", reply.message}};
    if (!reply.data.is_null()) error["data"] = reply.data;
    // Messages may quote bytes of a bad request: never fail on them.
    line += R"(,"error":)" + error.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  } else {
    line += R"(,"result":)" + reply.result_text;
  }
  line += '}';
  return line;
}

}  // namespace uamp::server
