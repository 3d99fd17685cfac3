#include "envelope.h"

#include <algorithm>
#include <set>
#include <utility>

namespace uamp::server {
namespace {

using json = nlohmann::json;

// Deepest nesting of arrays and objects in `text`, outside strings; stops counting past `limit`.
int NestingDepth(const std::string& text, int limit) {
  int depth = 0;
  int deepest = 0;
  bool in_string = false;
  bool escape = false;
  for (const char c : text) {
    if (in_string) {
      if (escape) {
        escape = false;
      } else if (c == '\\') {
        escape = true;
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
      if (deepest > limit) return deepest;
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return deepest;
}

// nlohmann's messages start with "[json.exception.parse_error.101] ".
std::string CleanParseMessage(const std::string& what) {
  const std::size_t end = what.find("] ");
  return what.rfind("[json.exception", 0) == 0 && end != std::string::npos ? what.substr(end + 2)
                                                                           : what;
}

// A key repeated within one object: JSON parsers keep only the last one, so it is reported
// (as the task parser does for task files). `pointer` is relative to the line's value.
struct RepeatedKey {
  std::string pointer;
  std::string key;
};

// json::parse with the repeated keys of every object collected.
json ParseLine(const std::string& line, std::vector<RepeatedKey>* repeated) {
  struct Frame {
    bool is_object = false;
    long index = -1;
    std::string key;
    std::set<std::string> keys;
  };
  std::vector<Frame> frames;
  auto pointer = [&frames] {
    std::string p;
    for (const Frame& f : frames) {
      p = f.is_object ? proto::PointerAppend(p, f.key)
                      : proto::PointerAppend(p, static_cast<std::size_t>(f.index));
    }
    return p;
  };
  auto element = [&frames] {
    if (!frames.empty() && !frames.back().is_object) ++frames.back().index;
  };
  const json::parser_callback_t callback = [&](int, json::parse_event_t event, json& parsed) {
    using Event = json::parse_event_t;
    switch (event) {
      case Event::object_start:
      case Event::array_start:
        element();
        frames.push_back(Frame{event == Event::object_start, -1, {}, {}});
        break;
      case Event::object_end:
      case Event::array_end:
        if (!frames.empty()) frames.pop_back();
        break;
      case Event::key:
        frames.back().key = parsed.get<std::string>();
        if (!frames.back().keys.insert(frames.back().key).second) {
          repeated->push_back({pointer(), frames.back().key});
        }
        break;
      case Event::value:
        element();
        break;
    }
    return true;
  };
  return json::parse(line, callback);
}

bool IsBlank(const std::string& line) {
  return line.find_first_not_of(" \t\r") == std::string::npos;
}

Envelope Answer(Reply reply, std::string method = "?") {
  Envelope e;
  e.reply = std::move(reply);
  e.method = std::move(method);
  return e;
}

// The envelope checks of one request (a line's value or a batch member).
Envelope Check(json message, const std::vector<RepeatedKey>& repeated, const Methods& methods,
               int running, int queued) {
  Envelope e;
  auto invalid = [&e](const std::string& why) {
    e.kind = Envelope::Kind::kReply;
    e.reply = Reply::Error(error::kInvalidRequest, "invalid request: " + why);
    return std::move(e);
  };
  if (!message.is_object()) return invalid("a request must be a JSON object");
  // Invalid requests are answered even without an id (JSON-RPC 2.0, section 5).
  const bool notification = !message.contains("id");
  if (!notification) {
    const json& id = message["id"];
    if (!id.is_string() && !id.is_number() && !id.is_null()) {
      return invalid("\"id\" must be a string, a number or null");
    }
    e.id = id;
  }
  for (const auto& [key, value] : message.items()) {
    if (key != "jsonrpc" && key != "method" && key != "params" && key != "id") {
      return invalid("unknown member \"" + key + "\" (members: jsonrpc, method, params, id)");
    }
  }
  if (!message.contains("jsonrpc") || message["jsonrpc"] != "2.0") {
    return invalid("\"jsonrpc\" must be \"2.0\"");
  }
  if (!message.contains("method")) return invalid("missing member \"method\"");
  if (!message["method"].is_string()) return invalid("\"method\" must be a string");
  if (message.contains("params")) {
    e.has_params = true;
    e.params = std::move(message["params"]);
    if (!e.params.is_object() && !e.params.is_array()) {
      return invalid("\"params\" must be an object or an array");
    }
  }
  // Repeated keys inside params.task are problems of the task document (as in a task file);
  // anywhere else the request is ambiguous.
  for (const RepeatedKey& k : repeated) {
    if (k.pointer.rfind("/params/task/", 0) == 0) {
      e.task_problems.push_back(
          {k.pointer.substr(std::string("/params/task").size()),
           "key \"" + k.key +
               "\" appears more than once in this object (JSON keeps only the last; remove the others)"});
    } else {
      return invalid("key \"" + k.key + "\" appears more than once at " + k.pointer);
    }
  }
  e.method = message["method"].get<std::string>();
  e.notification = notification;

  const std::string& method = e.method;
  if (method == "ping" || method == "server.info") {
    if (e.has_params && !e.params.empty()) {
      e.reply = Reply::Error(error::kInvalidParams, "invalid params: " + method + " takes none",
                             {{"problems", json::array({{{"pointer", ""},
                                                         {"message", method + " takes no params"}}})}});
    } else if (method == "ping") {
      e.reply = Reply::Result({{"pong", true}});
    } else {
      e.reply = Reply::Result(methods.Info(running, queued));
    }
    return e;
  }
  if (method == "cancel") {
    e.kind = Envelope::Kind::kCancel;
    return e;
  }
  if (!IsPoolMethod(method)) {
    std::string names;
    for (const std::string& m : MethodNames()) names += (names.empty() ? "" : ", ") + m;
    e.reply = Reply::Error(error::kMethodNotFound,
                           "method not found: \"" + method + "\" (methods: " + names + ")");
    return e;
  }
  Reply bad = methods.CheckParams(method, e.has_params ? &e.params : nullptr, &e.timeout_s);
  if (bad.is_error) {
    e.reply = std::move(bad);
    return e;
  }
  if (e.notification) {
    // Nobody would receive the outcome of this work, and it cannot be cancelled by id.
    e.reply = Reply::Error(error::kInvalidRequest, "not run: a notification gets no answer");
    return e;
  }
  e.kind = Envelope::Kind::kWork;
  return e;
}

}  // namespace

ParsedLine ParseRequestLine(std::string& line, const Methods& methods, int running, int queued) {
  ParsedLine out;
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (IsBlank(line)) {
    out.blank = true;
    return out;
  }
  if (NestingDepth(line, kMaxEnvelopeDepth) > kMaxEnvelopeDepth) {
    out.requests.push_back(Answer(Reply::Error(error::kInvalidRequest,
                                               "the request nests arrays and objects deeper than " +
                                                   std::to_string(kMaxEnvelopeDepth) + " levels")));
    return out;
  }
  std::vector<RepeatedKey> repeated;
  json message;
  try {
    message = ParseLine(line, &repeated);
  } catch (const json::exception& e) {
    out.requests.push_back(Answer(
        Reply::Error(error::kParseError, "parse error: " + CleanParseMessage(e.what())), "(parse error)"));
    return out;
  }
  line.clear();
  line.shrink_to_fit();
  if (!message.is_array()) {
    out.requests.push_back(Check(std::move(message), repeated, methods, running, queued));
    return out;
  }
  if (message.empty()) {
    out.requests.push_back(Answer(Reply::Error(error::kInvalidRequest, "invalid request: an empty batch")));
    return out;
  }
  out.batch = true;
  for (std::size_t i = 0; i < message.size(); ++i) {
    // The repeated keys of member i, with pointers relative to it.
    const std::string prefix = "/" + std::to_string(i);
    std::vector<RepeatedKey> own;
    for (const RepeatedKey& k : repeated) {
      if (k.pointer == prefix || k.pointer.rfind(prefix + "/", 0) == 0) own.push_back({k.pointer.substr(prefix.size()), k.key});
    }
    out.requests.push_back(Check(std::move(message[i]), own, methods, running, queued));
  }
  return out;
}

}  // namespace uamp::server
