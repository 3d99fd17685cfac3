// The one JSON parser (ParseJsonText and the JsonValue the readers take) and the reading of the
// server's request lines (ReadRpcLine): errors, repeated keys, and the documents handed on.

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "test_util.h"
#include "uamp/proto/json.h"
#include "uamp/proto/plan.h"
#include "uamp/proto/rpc.h"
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

RpcRequest ReadOne(std::string line) {
  RpcLine read = ReadRpcLine(line);
  EXPECT_FALSE(read.blank);
  EXPECT_FALSE(read.batch);
  EXPECT_EQ(read.requests.size(), 1u) << line;
  return read.requests.empty() ? RpcRequest{} : read.requests.front();
}

std::string Request(const std::string& method, const std::string& params) {
  return R"({"jsonrpc": "2.0", "id": 7, "method": ")" + method + R"(", "params": )" + params + "}";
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

TEST(ReadRpcLine, BlankLinesAndParseErrors) {
  std::string blank = " \t\r";
  EXPECT_TRUE(ReadRpcLine(blank).blank);
  const RpcRequest truncated = ReadOne(R"({"jsonrpc": "2.0", "id": 1, "method": "pi)");
  ASSERT_TRUE(truncated.error.has_value());
  EXPECT_EQ(truncated.error->code, rpc_error::kParseError);
  EXPECT_EQ(truncated.error->message.substr(0, 27), "parse error: parse error at");
  EXPECT_EQ(truncated.id, "null");
  EXPECT_TRUE(truncated.method.empty());
  // Too deep is refused on the text, whatever else is wrong with it.
  const RpcRequest deep = ReadOne("{\"a\" " + std::string(300, '['));
  ASSERT_TRUE(deep.error.has_value());
  EXPECT_EQ(deep.error->code, rpc_error::kInvalidRequest);
  EXPECT_EQ(deep.error->message, "the request nests arrays and objects deeper than 256 levels");
}

TEST(ReadRpcLine, EnvelopeErrorsKeepTheIdTheyCouldRead) {
  const RpcRequest unknown = ReadOne(R"({"zz": 1, "jsonrpc": "2.0", "id": "x", "aa": 2, "method": "ping"})");
  ASSERT_TRUE(unknown.error.has_value());
  EXPECT_EQ(unknown.error->code, rpc_error::kInvalidRequest);
  // Members are looked at in key order.
  EXPECT_EQ(unknown.error->message,
            R"(invalid request: unknown member "aa" (members: jsonrpc, method, params, id, token))");
  EXPECT_EQ(unknown.id, R"("x")");
  EXPECT_FALSE(unknown.notification);
  const RpcRequest repeated = ReadOne(R"({"jsonrpc": "2.0", "id": 4, "method": "ping", "method": "plan"})");
  ASSERT_TRUE(repeated.error.has_value());
  EXPECT_EQ(repeated.error->message, R"(invalid request: key "method" appears more than once at /method)");
  EXPECT_EQ(repeated.id, "4");
}

TEST(ReadRpcLine, MethodsAndTheirParams) {
  const RpcRequest ping = ReadOne(R"({"jsonrpc": "2.0", "method": "ping", "params": {}})");
  EXPECT_FALSE(ping.error.has_value());
  EXPECT_TRUE(ping.notification);
  EXPECT_EQ(ping.method, "ping");
  const RpcRequest info = ReadOne(Request("server.info", R"({"x": 1})"));
  ASSERT_TRUE(info.error.has_value());
  EXPECT_EQ(info.error->code, rpc_error::kInvalidParams);
  EXPECT_EQ(info.error->problems, (std::vector<Problem>{{"", "server.info takes no params"}}));
  const RpcRequest cancel = ReadOne(Request("cancel", R"({"id": "a"})"));
  EXPECT_FALSE(cancel.error.has_value());
  EXPECT_EQ(cancel.cancel_id, R"("a")");
  EXPECT_EQ(ReadOne(Request("cancel", "{}")).error->problems.at(0).pointer, "/id");
  const RpcRequest timeout = ReadOne(Request("plan", R"({"task": {}, "timeout_s": 0})"));
  ASSERT_TRUE(timeout.error.has_value());
  EXPECT_EQ(timeout.error->message, "invalid params: /timeout_s: timeout_s must be a number of seconds > 0");
  const RpcRequest unknown_param = ReadOne(Request("simulate", R"({"zz": 1, "task": {}, "bb": 2})"));
  ASSERT_TRUE(unknown_param.error.has_value());
  EXPECT_EQ(unknown_param.error->problems.at(0).pointer, "/bb");
  EXPECT_EQ(ReadOne(Request("simulate", R"({"task": {}})")).error->problems.at(0).pointer, "/plan");
  const RpcRequest plan = ReadOne(Request("plan", R"({"task": {}, "timeout_s": 2.5})"));
  EXPECT_FALSE(plan.error.has_value());
  EXPECT_EQ(plan.task_params.timeout_s, 2.5);
  EXPECT_FALSE(plan.task_params.plan.has_value());
  // A method outside the contract passes with its name (the server answers it).
  const RpcRequest other = ReadOne(Request("plan.everything", "[1, 2]"));
  EXPECT_FALSE(other.error.has_value());
  EXPECT_EQ(other.method, "plan.everything");
}

// The task of a request keeps its repeated keys (relative to it) for the task parser, and is read
// in key order.
TEST(ReadRpcLine, TheTaskDocumentIsHandedOnWithItsRepeatedKeys) {
  const std::string task =
      R"({"format": "uamp.task/1", "zeta": 1, "name": "a", "alpha": 2, "name": "b"})";
  std::string line = R"([{"jsonrpc": "2.0", "id": 1, "method": "ping"}, )" +
                     Request("task.validate", R"({"task": )" + task + "}") + "]";
  RpcLine read = ReadRpcLine(line);
  EXPECT_TRUE(line.empty());
  ASSERT_TRUE(read.batch);
  ASSERT_EQ(read.requests.size(), 2u);
  const RpcRequest& validate = read.requests[1];
  ASSERT_FALSE(validate.error.has_value());
  EXPECT_EQ(ParseTask(validate.task_params.task, ServerContext()).problems,
            (std::vector<Problem>{{"/name", Repeated("name")},
                                  {"/alpha", Unknown("alpha")},
                                  {"/zeta", Unknown("zeta")}}));
}

TEST(ReadRpcLine, ThePlanDocumentIsHandedOn) {
  const RpcRequest simulate = ReadOne(Request("simulate", R"({"task": {}, "plan": {"format": "uamp.plan/2"}})"));
  ASSERT_FALSE(simulate.error.has_value());
  ASSERT_TRUE(simulate.task_params.plan.has_value());
  try {
    PlanFromJson(*simulate.task_params.plan);
    ADD_FAILURE() << "a plan of another format was read";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), R"(/format: expected "uamp.plan/1")");
  }
}

}  // namespace
}  // namespace uamp::proto
