// The one JSON parser (ParseJsonText and the JsonValue the readers take): errors, nesting, repeated
// keys, and the documents handed on.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "test_util.h"
#include "uamp/proto/json.h"
#include "uamp/proto/task.h"

namespace uamp::proto {
namespace {

// As the server reads tasks: paths inside the bundled models.
TaskContext ServerContext() {
  TaskContext context = ModelRootContext(test::SourceDir() + "/models");
  context.data_dir = test::SourceDir();
  return context;
}

std::string Repeated(const std::string& key) {
  return "key \"" + key + "\" appears more than once in this object (JSON keeps only the last; remove the others)";
}

std::string Unknown(const std::string& key) {
  return "unknown key \"" + key +
         "\" (valid keys: format, name, robot, start, scene, steps, planner, simulation, extensions)";
}

TEST(ParseJsonText, SyntaxErrorsHaveLineAndColumn) {
  const JsonParseResult result = ParseJsonText("{\n  \"a\": 1,\n}");
  ASSERT_FALSE(result.ok());
  ASSERT_TRUE(result.error.has_value());
  EXPECT_EQ(result.error->pointer, "");
  EXPECT_EQ(result.error->message,
            "parse error at line 3, column 1: syntax error while parsing object key - unexpected "
            "'}'; expected string literal");
  for (const char* text : {"", " ", "{} {}", "[1e999]", "[NaN]", "\"\xff\""}) {
    EXPECT_FALSE(ParseJsonText(text).ok()) << text;
  }
}

TEST(ParseJsonText, NestingBeyondTheLimitIsRefusedAtItsPointer) {
  const std::string text = R"({"a": [1, )" + std::string(10'000'000, '[') + "}";
  const JsonParseResult result = ParseJsonText(text, 4);
  ASSERT_TRUE(result.error.has_value());
  EXPECT_EQ(result.error->pointer, "/a/1/0/0");
  EXPECT_EQ(result.error->message, "arrays and objects nest deeper than 4 levels here");
  EXPECT_TRUE(ParseJsonText(R"({"a": [1, [[]]]})", 4).ok());
  EXPECT_FALSE(ParseJsonText(std::string(300, '[') + std::string(300, ']')).ok());
}

// A document parsed once gives the task parser what its text gives it, repeated keys included.
TEST(ParseJsonText, TheTaskParserReadsTheParsedValueAsItsText) {
  const std::string text =
      R"({"format": "uamp.task/1", "zeta": 1, "name": "a", "alpha": 2, "name": "b",
          "steps": [{"action": "release", "retreat": -1, "retreat": 0.1}]})";
  const JsonParseResult parsed = ParseJsonText(text);
  ASSERT_TRUE(parsed.ok());
  const TaskParseResult from_value = ParseTask(*parsed.value, ServerContext());
  const TaskParseResult from_text = ParseTask(text, ServerContext());
  EXPECT_EQ(from_value.problems, from_text.problems);
  ASSERT_GE(from_value.problems.size(), 4u) << FormatProblems(from_value.problems);
  // Repeated keys first, then the structure in document order.
  EXPECT_EQ(std::vector<Problem>(from_value.problems.begin(), from_value.problems.begin() + 4),
            (std::vector<Problem>{{"/name", Repeated("name")},
                                  {"/steps/0/retreat", Repeated("retreat")},
                                  {"/zeta", Unknown("zeta")},
                                  {"/alpha", Unknown("alpha")}}))
      << FormatProblems(from_value.problems);
}

TEST(ParseJsonText, ATaskDeeperThanItsLimitIsOneProblem) {
  const std::string text =
      R"({"format": "uamp.task/1", "name": "a", "name": "b", "extensions": {"x": )" +
      std::string(200, '[') + std::string(200, ']') + "}}";
  const JsonParseResult parsed = ParseJsonText(text);
  ASSERT_TRUE(parsed.ok());
  const TaskParseResult result = ParseTask(*parsed.value, ServerContext());
  ASSERT_EQ(result.problems.size(), 2u) << FormatProblems(result.problems);
  EXPECT_EQ(result.problems[0].pointer, "/name");
  std::string pointer = "/extensions/x";
  for (int level = 4; level <= kMaxTaskDepth + 1; ++level) pointer += "/0";
  EXPECT_EQ(result.problems[1].pointer, pointer);
  EXPECT_EQ(result.problems[1].message,
            "arrays and objects nest deeper than 128 levels here; a task document needs far fewer");
}

}  // namespace
}  // namespace uamp::proto
