// Fuzzes the server's request handling without a socket: the input is what a client sends, split
// into lines as the connection splits it; each line goes through ParseRequestLine (proto's
// reading: JSON parsing, repeated keys, the JSON-RPC envelope, params checks; then ping and
// server.info), and the work a pool method would do is run as far as validating its task (and
// reading the plan of `simulate`), never planning. Properties: nothing throws; every answer is one line of valid JSON-RPC 2.0 with
// the request's id; no answer is an internal error (-32603: something threw where it should not).

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "envelope.h"
#include "fuzz_util.h"
#include "reply.h"
#include "uamp/proto/plan.h"

namespace {

using json = nlohmann::json;
using uamp::fuzz::Require;
using uamp::server::Envelope;
using uamp::server::Reply;

const uamp::server::Methods& ServerMethods() {
  static const uamp::server::Methods methods = [] {
    uamp::server::ServerOptions options;
    options.models_dir = uamp::fuzz::SourceDir() + "/models";
    return uamp::server::Methods(options);
  }();
  return methods;
}

void CheckAnswer(const std::string& id_text, const Reply& reply) {
  Require(!reply.is_error || reply.code != uamp::server::error::kInternalError,
          "internal error: " + reply.message);
  const std::string line = uamp::server::ResponseLine(id_text, reply);
  Require(line.find('\n') == std::string::npos, "an answer is one line");
  json answer;
  json id;
  try {
    answer = json::parse(line);
    id = json::parse(id_text);
  } catch (const json::exception& e) {
    Require(false, std::string("an answer is not JSON: ") + e.what() + ": " + line);
  }
  Require(answer.is_object() && answer.value("jsonrpc", "") == "2.0", "not JSON-RPC 2.0: " + line);
  Require(answer.at("id") == id, "the answer carries the request's id: " + line);
  Require(answer.contains("result") != answer.contains("error"), "result xor error: " + line);
}

void HandleLine(std::string line) {
  const uamp::server::Methods& methods = ServerMethods();
  uamp::server::ParsedLine parsed = uamp::server::ParseRequestLine(line, methods, 0, 0);
  Require(parsed.blank || !parsed.requests.empty(), "a line that is not blank is answered");
  Require(parsed.batch || parsed.requests.size() <= 1, "a single request has one answer");
  const std::atomic<bool> cancel{false};
  for (Envelope& e : parsed.requests) {
    switch (e.kind) {
      case Envelope::Kind::kReply:
        CheckAnswer(e.id, e.reply);
        break;
      case Envelope::Kind::kCancel:
        break;  // the connection's state
      case Envelope::Kind::kWork: {
        Require(e.timeout_s > 0.0, "work has a timeout");
        Require(e.params.plan.has_value() == (e.method == "simulate"), "simulate, and only it, has a plan");
        uamp::proto::TaskMethodParams validate;
        validate.task = e.params.task;
        CheckAnswer(e.id, methods.Run("task.validate", validate, cancel));
        if (e.params.plan) {
          try {
            uamp::proto::PlanFromJson(*e.params.plan);
          } catch (const std::invalid_argument&) {
          }
        }
        break;
      }
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  std::size_t begin = 0;
  while (begin <= input.size()) {
    const std::size_t end = input.find('\n', begin);
    if (end == std::string::npos) {
      // An unterminated last line is handled once the peer closes (as by the connection at EOF:
      // it is not; but the parser must cope with any bytes, so it is checked too).
      if (begin < input.size()) HandleLine(input.substr(begin));
      break;
    }
    HandleLine(input.substr(begin, end - begin));
    begin = end + 1;
  }
  return 0;
}
