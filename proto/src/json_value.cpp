// The one JSON parser (nlohmann's, with a callback that tracks where it is): nesting depth and
// repeated keys; and the JsonValue handle.

#include "json_value.h"

#include <algorithm>
#include <set>
#include <utility>

#include "uamp/model/demand.h"

namespace uamp::proto {
namespace detail {
namespace {

// Where the parser is, to give repeated keys and a too-deep value their JSON Pointer.
struct ParseFrame {
  bool is_object = false;
  std::set<std::string> keys;
  std::string key;       // Object: the current key.
  long long index = -1;  // Array: the current element.
};

struct TooDeep {
  std::string pointer;
};

std::string FramePointer(const std::vector<ParseFrame>& frames, std::size_t count) {
  std::string pointer;
  for (std::size_t i = 0; i < count; ++i) {
    pointer = frames[i].is_object ? PointerAppend(pointer, frames[i].key)
                                  : PointerAppend(pointer, static_cast<std::size_t>(frames[i].index));
  }
  return pointer;
}

// `value` is an array or an object at level `depth`, `pointer` its pointer.
bool FindTooDeep(const Json& value, int depth, int max_depth, std::string* pointer) {
  if (depth > max_depth) return true;
  if (value.is_object()) {
    for (const auto& [key, member] : value.items()) {
      if (!member.is_structured()) continue;
      std::string inner = PointerAppend(*pointer, key);
      if (FindTooDeep(member, depth + 1, max_depth, &inner)) {
        *pointer = std::move(inner);
        return true;
      }
    }
  } else {
    for (std::size_t i = 0; i < value.size(); ++i) {
      if (!value[i].is_structured()) continue;
      std::string inner = PointerAppend(*pointer, i);
      if (FindTooDeep(value[i], depth + 1, max_depth, &inner)) {
        *pointer = std::move(inner);
        return true;
      }
    }
  }
  return false;
}

}  // namespace

std::string RepeatedKeyMessage(std::string_view key) {
  return "key \"" + std::string(key) +
         "\" appears more than once in this object (JSON keeps only the last; remove the others)";
}

std::string TooDeepMessage(int max_depth) {
  return "arrays and objects nest deeper than " + std::to_string(max_depth) + " levels here";
}

namespace {

// nlohmann's message without its tag, its position (SyntaxErrorAtByte finds the token's) and its
// "; last read: '...'" (the bytes read since a token began: often several tokens, and not always
// UTF-8): "[json.exception.parse_error.101] parse error at line 3, column 5: syntax error while
// parsing value - invalid literal; last read: '"a": tru}'; expected end of input".
std::string ParseErrorReason(const std::string& what) {
  std::string_view reason = what;
  if (reason.starts_with("[json.exception.")) {
    const std::size_t end = reason.find("] ");
    if (end != std::string_view::npos) reason.remove_prefix(end + 2);
  }
  if (reason.starts_with("parse error")) {
    const std::size_t end = reason.find(": ");
    if (end != std::string_view::npos) reason.remove_prefix(end + 2);
  }
  const std::size_t last_read = reason.find("; last read: '");
  if (last_read == std::string_view::npos) return std::string(reason);
  const std::size_t expected = reason.rfind("'; expected ");
  std::string out(reason.substr(0, last_read));
  if (expected != std::string_view::npos && expected > last_read)
    out += reason.substr(expected + 1);
  return out;
}

}  // namespace

template <typename JsonType>
Parsed<JsonType> ParseJson(std::string_view text, const ParseOptions& options) {
  Parsed<JsonType> out;
  try {
    if (options.max_depth == 0 && !options.collect_repeated_keys) {
      out.value = JsonType::parse(text);
      return out;
    }
    const std::size_t max_depth = static_cast<std::size_t>(options.max_depth);
    std::vector<ParseFrame> frames;
    auto enter_element = [&frames]() {
      if (!frames.empty() && !frames.back().is_object) ++frames.back().index;
    };
    const typename JsonType::parser_callback_t callback =
        [&](int /*depth*/, typename JsonType::parse_event_t event, JsonType& parsed) {
          using Event = typename JsonType::parse_event_t;
          switch (event) {
            case Event::object_start:
            case Event::array_start:
              enter_element();
              frames.push_back(ParseFrame{.is_object = event == Event::object_start});
              if (max_depth > 0 && frames.size() > max_depth) {
                throw TooDeep{FramePointer(frames, frames.size() - 1)};
              }
              break;
            case Event::object_end:
            case Event::array_end:
              if (!frames.empty()) frames.pop_back();
              break;
            case Event::key: {
              ParseFrame& frame = frames.back();
              frame.key = parsed.template get<std::string>();
              if (options.collect_repeated_keys && !frame.keys.insert(frame.key).second) {
                out.repeated.push_back({FramePointer(frames, frames.size()), frame.key});
              }
              break;
            }
            case Event::value:
              enter_element();
              break;
          }
          return true;
        };
    out.value = JsonType::parse(text, callback, /*allow_exceptions=*/true, /*ignore_comments=*/false);
  } catch (const nlohmann::json::parse_error& error) {
    out.value.reset();
    out.syntax_error = SyntaxErrorAtByte(text, error.byte, ParseErrorReason(error.what()));
  } catch (const nlohmann::json::exception& error) {
    // out_of_range.406, "number overflow parsing '1e999'", carries no position.
    out.value.reset();
    out.syntax_error =
        error.id == 406 ? NumberOverflowError(text)
                        : SyntaxErrorAtByte(text, text.size() + 1, ParseErrorReason(error.what()));
  } catch (const TooDeep& too_deep) {
    out.value.reset();
    out.too_deep = true;
    out.too_deep_pointer = too_deep.pointer;
  }
  if (!out.value) out.repeated.clear();
  return out;
}

template Parsed<Json> ParseJson<Json>(std::string_view, const ParseOptions&);
template Parsed<SortedJson> ParseJson<SortedJson>(std::string_view, const ParseOptions&);

int NestingDepth(std::string_view text, int limit) {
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

std::optional<std::string> TooDeepPointer(const Json& value, int max_depth) {
  if (!value.is_structured()) return std::nullopt;
  std::string pointer;
  if (FindTooDeep(value, 1, max_depth, &pointer)) return pointer;
  return std::nullopt;
}

std::vector<RepeatedKey> RepeatedBelow(const std::vector<RepeatedKey>& repeated,
                                       std::string_view prefix) {
  const std::string start = std::string(prefix) + "/";
  std::vector<RepeatedKey> below;
  for (const RepeatedKey& k : repeated) {
    if (k.pointer.starts_with(start)) below.push_back({k.pointer.substr(prefix.size()), k.key});
  }
  return below;
}

}  // namespace detail

std::shared_ptr<const detail::Json> JsonValue::Impl::Ordered() const {
  if (ordered_) return ordered_;
  if (sorted_) return std::make_shared<const detail::Json>(detail::Json(*sorted_));
  return std::make_shared<const detail::Json>();
}

JsonValue::JsonValue() : impl_(std::make_shared<const Impl>()) {}

JsonValue::JsonValue(std::shared_ptr<const Impl> impl) : impl_(std::move(impl)) {
  UAMP_DEMAND(impl_ != nullptr, "a JsonValue needs a value");
}

JsonParseResult ParseJsonText(std::string_view text, int max_depth) {
  UAMP_DEMAND(max_depth >= 1, "the depth limit counts the outermost value");
  detail::Parsed<detail::Json> parsed = detail::ParseJson<detail::Json>(
      text, {.max_depth = max_depth, .collect_repeated_keys = true});
  JsonParseResult result;
  if (parsed.value) {
    result.value = JsonValue(std::make_shared<const JsonValue::Impl>(
        std::make_shared<const detail::Json>(std::move(*parsed.value)), std::move(parsed.repeated)));
  } else if (parsed.too_deep) {
    result.error = Problem{parsed.too_deep_pointer, detail::TooDeepMessage(max_depth)};
  } else {
    result.error =
        Problem{parsed.syntax_error->pointer, FormatJsonSyntaxError(*parsed.syntax_error)};
    result.syntax_error = std::move(parsed.syntax_error);
  }
  return result;
}

}  // namespace uamp::proto
