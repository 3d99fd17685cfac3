#pragma once

/// @file
/// Parsed JSON: the one JSON reader of uamp. Every document (task, plan) and every request line of
/// the server is parsed here, once, and handed on as a JsonValue to the function that reads it
/// (ParseTask, PlanFromJson, ReadRpcLine's params).
///
/// The parser is strict JSON (RFC 8259, UTF-8, no comments, no NaN or infinity: a number that does
/// not fit a double, like 1e999, is a syntax error). Beyond syntax it
///  - refuses nesting deeper than a limit while parsing (nested values are freed and written
///    recursively, and the server reads documents from the network), and
///  - records every key that appears more than once in one object, with its JSON Pointer: JSON
///    parsers keep only the last of equal keys, so the readers report them (a task's problems,
///    an invalid request). The value keeps the last one.
/// Thread safety: a JsonValue is immutable; copies share the parsed value and may be used from
/// several threads at once.

#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "uamp/proto/problem.h"

namespace uamp::proto {

/// The deepest nesting of arrays and objects a request line may have (protocol.md; the outermost
/// value is level 1), and ParseJsonText's default limit. A task document allows fewer
/// (kMaxTaskDepth, task.h).
inline constexpr int kMaxJsonDepth = 256;

/// A parsed JSON value, opaque: only proto's readers look inside. Carries the keys repeated in its
/// objects (pointers relative to the value), which the readers report. Cheap to copy.
class JsonValue {
 public:
  /// JSON null.
  JsonValue();

  class Impl;  ///< Opaque (proto/src/json_value.h).
  explicit JsonValue(std::shared_ptr<const Impl> impl);
  const Impl& impl() const { return *impl_; }

 private:
  std::shared_ptr<const Impl> impl_;
};

struct JsonParseResult {
  std::optional<JsonValue> value;  ///< Set unless the text is not JSON or nests too deep.
  /// Why there is no value: for a syntax error, pointer "" and the parser's message with the line
  /// and column (`parse error at line 3, column 1: syntax error while parsing object key -
  /// unexpected '}'; expected string literal`); for nesting, the pointer of the first array or
  /// object deeper than the limit and `arrays and objects nest deeper than N levels here`.
  std::optional<Problem> error;
  bool ok() const { return value.has_value(); }
};

/// Parses `text` (one JSON value, white space around it allowed), refusing nesting deeper than
/// `max_depth` levels (>= 1). Never throws for any bytes.
JsonParseResult ParseJsonText(std::string_view text, int max_depth = kMaxJsonDepth);

}  // namespace uamp::proto
