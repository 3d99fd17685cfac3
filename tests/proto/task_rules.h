#pragma once

// One case per validation rule of the task document: an edit of a valid base document (the cabinet task of
// shared/spec/task-format.md) and the exact problem lines it must produce. Shared by the in-process parser
// tests (tests/proto) and the `uamp validate` tests (tests/cli).

#include <gtest/gtest.h>

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace uamp::test {

using Json = nlohmann::ordered_json;

struct RuleCase {
  std::string name;                // A test name: letters, digits and '_'.
  std::function<void(Json*)> edit;  // Applied to BaseTask().
  /// The problems, exactly and in order, as "pointer: message". "{dir}" stands for the absolute folder of
  /// the task file (relative paths resolve against it).
  std::vector<std::string> expected;
};

inline void PrintTo(const RuleCase& rule, std::ostream* os) { *os << rule.name; }

/// The valid base document: the example of shared/spec/task-format.md.
Json BaseTask();

/// Every rule case.
const std::vector<RuleCase>& RuleCases();

/// gtest's parameter name printer for RuleCase.
struct RuleCaseName {
  std::string operator()(const ::testing::TestParamInfo<RuleCase>& info) const {
    return info.param.name;
  }
};

}  // namespace uamp::test
