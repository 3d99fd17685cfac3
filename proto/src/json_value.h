#pragma once

// The JSON parser behind uamp/proto/json.h and what a JsonValue holds. Private to proto: the public
// headers never include nlohmann.

#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "uamp/proto/json.h"

namespace uamp::proto {
namespace detail {

// Documents keep their keys in document order, so problems and extensions come out in the order the
// user wrote them.
using Json = nlohmann::ordered_json;
// Request lines keep their keys in key order: lookups stay logarithmic in objects of any size (the
// I/O thread parses what any client sends), and the server has always read a request's members and
// the documents inside it in that order.
using SortedJson = nlohmann::json;

// A key that appears more than once in one object: the JSON Pointer of the member, and the key.
struct RepeatedKey {
  std::string pointer;
  std::string key;
};

// The message of a repeated key as a document's problem.
std::string RepeatedKeyMessage(std::string_view key);

// The message of nesting deeper than `max_depth`, without the document's advice.
std::string TooDeepMessage(int max_depth);

struct ParseOptions {
  // Refuse arrays and objects nested deeper than this (the outermost value is level 1); 0: no limit.
  int max_depth = 0;
  bool collect_repeated_keys = true;
};

template <typename JsonType>
struct Parsed {
  std::optional<JsonType> value;      // Unset when the text is not JSON or nests too deep.
  std::vector<RepeatedKey> repeated;  // In document order.
  bool too_deep = false;
  std::string too_deep_pointer;       // too_deep: the first array or object past the limit.
  std::optional<JsonSyntaxError> syntax_error;  // Set when the text is not JSON.
};

// Where the offending token of a syntax error starts (json_location.cpp), and the pointer of the
// value being read there, for a parser that stopped after reading `bytes_read` bytes (nlohmann's
// parse_error::byte: the count of bytes read, the failing one included; text.size() + 1 when the
// text ran out).
JsonSyntaxError SyntaxErrorAtByte(std::string_view text, std::size_t bytes_read,
                                  std::string reason);
// The syntax error of a number that does not fit a double (nlohmann's out_of_range.406, which has
// no position): at the first such number of `text`.
JsonSyntaxError NumberOverflowError(std::string_view text);

// The one JSON parser. Never throws for any bytes.
template <typename JsonType>
Parsed<JsonType> ParseJson(std::string_view text, const ParseOptions& options);
extern template Parsed<Json> ParseJson<Json>(std::string_view, const ParseOptions&);
extern template Parsed<SortedJson> ParseJson<SortedJson>(std::string_view, const ParseOptions&);

// The deepest nesting of arrays and objects in `text`, counted on the text outside strings (so also
// in text that is not JSON); stops counting once past `limit`.
int NestingDepth(std::string_view text, int limit);

// The pointer of the first array or object (in document order) deeper than `max_depth` in `value`,
// as the parser would refuse it; nullopt when there is none.
std::optional<std::string> TooDeepPointer(const Json& value, int max_depth);

// The repeated keys below `prefix` (a member's pointer), relative to it.
std::vector<RepeatedKey> RepeatedBelow(const std::vector<RepeatedKey>& repeated,
                                       std::string_view prefix);

}  // namespace detail

class JsonValue::Impl {
 public:
  Impl() = default;
  Impl(std::shared_ptr<const detail::Json> value, std::vector<detail::RepeatedKey> repeated)
      : ordered_(std::move(value)), repeated_(std::move(repeated)) {}
  Impl(std::shared_ptr<const detail::SortedJson> value, std::vector<detail::RepeatedKey> repeated)
      : sorted_(std::move(value)), repeated_(std::move(repeated)) {}

  // The value with its keys in document order; a value from a request line, in key order (a copy,
  // made by the reader that needs it: on a worker thread, not the server's I/O thread).
  std::shared_ptr<const detail::Json> Ordered() const;
  // Relative to this value, in document order.
  const std::vector<detail::RepeatedKey>& repeated() const { return repeated_; }

 private:
  std::shared_ptr<const detail::Json> ordered_;      // Exactly one of the two is set
  std::shared_ptr<const detail::SortedJson> sorted_;  // (neither: null).
  std::vector<detail::RepeatedKey> repeated_;
};

}  // namespace uamp::proto
