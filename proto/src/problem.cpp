#include "uamp/proto/problem.h"

namespace uamp::proto {

std::string FormatProblem(const Problem& problem) {
  return (problem.pointer.empty() ? std::string("(document)") : problem.pointer) + ": " +
         problem.message;
}

std::string FormatProblems(const std::vector<Problem>& problems) {
  std::string text;
  for (const Problem& problem : problems) text += FormatProblem(problem) + "\n";
  return text;
}

std::string PointerAppend(std::string_view parent, std::string_view key) {
  std::string pointer(parent);
  pointer += '/';
  for (const char c : key) {
    if (c == '~') {
      pointer += "~0";
    } else if (c == '/') {
      pointer += "~1";
    } else {
      pointer += c;
    }
  }
  return pointer;
}

std::string PointerAppend(std::string_view parent, std::size_t index) {
  return std::string(parent) + "/" + std::to_string(index);
}

}  // namespace uamp::proto
