#pragma once

/// @file
/// Parsed JSON: the one JSON reader of uamp. Every document (task, plan) and every request line of
/// the server is parsed here, once, and handed on as a JsonValue to the function that reads it
/// (ParseTask, PlanFromJson, ReadRpcLine's params).
///
/// The parser is strict JSON (RFC 8259, UTF-8, no comments, no NaN or infinity: a number that does
/// not fit a double, like 1e999, is a syntax error). A syntax error says where (JsonSyntaxError):
/// the line and column of the offending token and, inside arrays and objects, the JSON Pointer of
/// the value being read there. Beyond syntax it
///  - refuses nesting deeper than a limit while parsing (nested values are freed and written
///    recursively, and the server reads documents from the network), and
///  - records every key that appears more than once in one object, with its JSON Pointer: JSON
///    parsers keep only the last of equal keys, so the readers report them (a task's problems,
///    an invalid request). The value keeps the last one.
/// Thread safety: a JsonValue is immutable; copies share the parsed value and may be used from
/// several threads at once.

#include <cstddef>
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

/// Where and why a text is not JSON.
///
/// The position is that of the first byte of the offending token (what the parser could not take:
/// a number too large, a bad literal, a string with a bad escape, a control character or bytes that
/// are not UTF-8, a misplaced bracket, text after the value), or of the end of the text when it
/// ends too early. Lines and columns count from 1; a column counts **bytes** from the start of its
/// line (a tab is one column, "é" two; a line ends at '\n').
struct JsonSyntaxError {
  std::size_t line = 1;
  std::size_t column = 1;
  /// JSON Pointer of the value being read at that token, e.g. "/robot/pose/0" for the first
  /// element of that array, "/steps/2" for a missing element after a trailing comma, or the
  /// enclosing array or object when the token is no value (a missing ',' or ':', a bad key); ""
  /// at the top level.
  std::string pointer;
  /// What is wrong, lower case, e.g. `number 1e999 does not fit a double` or `syntax error while
  /// parsing array - unexpected number literal; expected ']'` (the parser's words).
  std::string reason;

  bool operator==(const JsonSyntaxError&) const = default;
};

/// `line 3, column 21 (at /robot/pose/0): number 1e999 does not fit a double`; without the
/// "(at ...)" when the pointer is "".
std::string FormatJsonSyntaxError(const JsonSyntaxError& error);

struct JsonParseResult {
  std::optional<JsonValue> value;  ///< Set unless the text is not JSON or nests too deep.
  /// Why there is no value: for a syntax error, the pointer of syntax_error and its
  /// FormatJsonSyntaxError; for nesting, the pointer of the first array or object deeper than the
  /// limit and `arrays and objects nest deeper than N levels here`.
  std::optional<Problem> error;
  /// Set when the text is not JSON (not when it only nests too deep).
  std::optional<JsonSyntaxError> syntax_error;
  bool ok() const { return value.has_value(); }
};

/// Parses `text` (one JSON value, white space around it allowed), refusing nesting deeper than
/// `max_depth` levels (>= 1). Never throws for any bytes.
JsonParseResult ParseJsonText(std::string_view text, int max_depth = kMaxJsonDepth);

}  // namespace uamp::proto
