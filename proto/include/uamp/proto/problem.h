#pragma once

/// @file
/// A problem found in a JSON document: where (a JSON Pointer, RFC 6901) and what to do about it.

#include <string>
#include <string_view>
#include <vector>

namespace uamp::proto {

struct Problem {
  /// JSON Pointer to the offending value, e.g. "/steps/3/object"; for a missing member, the pointer the
  /// member would have. "" is the whole document.
  std::string pointer;
  /// One sentence a user can act on, lower case, no final period, e.g.
  /// `no object named "toyy" in the scene (objects: floor, cabinet, toy, pillar)`.
  std::string message;

  bool operator==(const Problem&) const = default;
};

/// "pointer: message"; the whole document's pointer "" is written as "(document)".
std::string FormatProblem(const Problem& problem);

/// `text` with every control character (bytes below 0x20, and 0x7f) written as \u00XX: a JSON
/// Pointer may hold any character of a key, NUL included, and a message must still print whole
/// (and survive std::exception::what()).
std::string PrintableText(std::string_view text);

/// One FormatProblem line per problem, each ending in '\n'.
std::string FormatProblems(const std::vector<Problem>& problems);

/// The JSON Pointer of member `key` of the value at `parent` (escapes '~' and '/').
std::string PointerAppend(std::string_view parent, std::string_view key);
/// The JSON Pointer of element `index` of the array at `parent`.
std::string PointerAppend(std::string_view parent, std::size_t index);

}  // namespace uamp::proto
