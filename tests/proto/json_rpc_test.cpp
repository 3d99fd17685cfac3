// The one JSON parser (ParseJsonText and the JsonValue the readers take) and the reading of the
// server's request lines (ReadRpcLine): errors, repeated keys, and the documents handed on.

#include <gtest/gtest.h>

#include <algorithm>
#include <ostream>
#include <random>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "test_util.h"
#include "uamp/proto/json.h"
#include "uamp/proto/plan.h"
#include "uamp/proto/rpc.h"
#include "uamp/proto/task.h"

namespace uamp::proto {

// For the failures of EXPECT_EQ.
void PrintTo(const JsonSyntaxError& error, std::ostream* out) { *out << FormatJsonSyntaxError(error); }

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
         "\" (valid keys: format, name, robot, start, scene, steps, goals, places, planner, simulation, extensions)";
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
            "line 3, column 1: syntax error while parsing object key - unexpected '}'; expected "
            "string literal");
  ASSERT_TRUE(result.syntax_error.has_value());
  EXPECT_EQ(*result.syntax_error,
            (JsonSyntaxError{3, 1, "",
                             "syntax error while parsing object key - unexpected '}'; "
                             "expected string literal"}));
  for (const char* text : {"", " ", "{} {}", "[1e999]", "[NaN]", "\"\xff\""}) {
    EXPECT_FALSE(ParseJsonText(text).ok()) << text;
  }
}

TEST(ParseJsonText, ANumberTooLargeIsASyntaxErrorAtItsPosition) {
  const JsonParseResult result = ParseJsonText(
      "{\"format\": \"uamp.task/1\",\n \"name\": \"x\",\n \"robot\": {\"pose\": [1e999, 0, 0]}}\n");
  ASSERT_TRUE(result.syntax_error.has_value());
  EXPECT_EQ(*result.syntax_error,
            (JsonSyntaxError{3, 21, "/robot/pose/0", "number 1e999 does not fit a double"}));
  EXPECT_EQ(*result.error,
            (Problem{"/robot/pose/0",
                     "line 3, column 21 (at /robot/pose/0): number 1e999 does not fit a double"}));
  // Underflow is 0, and an integer too large for 64 bits a double: both are JSON; the first
  // number that overflows is the one reported.
  const JsonParseResult later =
      ParseJsonText("[1e-999, 123456789012345678901234567890, -1E+400, 1e999]");
  ASSERT_TRUE(later.syntax_error.has_value());
  EXPECT_EQ(*later.syntax_error,
            (JsonSyntaxError{1, 42, "/2", "number -1E+400 does not fit a double"}));
  EXPECT_TRUE(
      ParseJsonText("[1e-999, 123456789012345678901234567890, 1.7976931348623157e308]").ok());
}

TEST(ParseJsonText, EverySyntaxErrorIsLocated) {
  struct Case {
    const char* text;
    JsonSyntaxError expected;
  };
  const std::vector<Case> cases = {
      {"",
       {1, 1, "",
        "syntax error while parsing value - unexpected end of input; expected '[', '{', or a "
        "literal"}},
      {"{} x",
       {1, 4, "", "syntax error while parsing value - invalid literal; expected end of input"}},
      {"[1, 2 3]",
       {1, 7, "", "syntax error while parsing array - unexpected number literal; expected ']'"}},
      {"[1,\n 2,\n]",
       {3, 1, "/2",
        "syntax error while parsing value - unexpected ']'; expected '[', '{', or a literal"}},
      {"{\"a\" 1}",
       {1, 6, "/a",
        "syntax error while parsing object separator - unexpected number literal; expected ':'"}},
      {"{\"a\": {\"b\": [0, {\"c\": NaN}]}}",
       {1, 23, "/a/b/1/c", "syntax error while parsing value - invalid literal"}},
      {"[\"\\uD800\"]",
       {1, 2, "/0",
        "syntax error while parsing value - invalid string: surrogate U+D800..U+DBFF must be "
        "followed by U+DC00..U+DFFF"}},
      {"{\"a\\/b\": [1, {\"\\u00e9~\": \"x",
       {1, 26, "/a~1b/1/\xc3\xa9~0",
        "syntax error while parsing value - invalid string: missing closing quote"}},
      {"[\"\xff\"]",
       {1, 2, "/0", "syntax error while parsing value - invalid string: ill-formed UTF-8 byte"}},
  };
  for (const Case& c : cases) {
    const JsonParseResult result = ParseJsonText(c.text);
    ASSERT_TRUE(result.syntax_error.has_value()) << c.text;
    EXPECT_EQ(*result.syntax_error, c.expected) << c.text << "\n"
                                                << FormatJsonSyntaxError(*result.syntax_error);
    EXPECT_EQ(result.error->pointer, c.expected.pointer) << c.text;
  }
}

// A random JSON text with the offset and pointer of each of its scalars.
struct Document {
  std::string text;
  struct Leaf {
    std::size_t offset;  // [offset, end) in text.
    std::size_t end;
    std::string pointer;
  };
  std::vector<Leaf> leaves;
};

class DocumentWriter {
 public:
  explicit DocumentWriter(unsigned seed) : random_(seed) {}

  Document Write() {
    Value("", 0);
    return std::move(document_);
  }

 private:
  void Space() {
    static const char* const kSpaces[] = {"", " ", "\n", "\t", "  ", "\r\n  "};
    document_.text += kSpaces[Pick(6)];
  }

  // JSON text of a key and the key it stands for.
  std::pair<std::string, std::string> Key() {
    static const std::pair<const char*, const char*> kKeys[] = {
        {"\"pose\"", "pose"},
        {"\"a/b\"", "a/b"},
        {"\"~x\"", "~x"},
        {"\"\\u00e9\"", "\xc3\xa9"},
        {"\"\xc3\xa9t\xc3\xa9\"", "\xc3\xa9t\xc3\xa9"},
        {"\"q\\\"\\\\\"", "q\"\\"},
        {"\"\"", ""},
        {"\"x\\/y\"", "x/y"},
        {"\"[{\"", "[{"}};
    const auto& [text, key] = kKeys[Pick(9)];
    return {text, key};
  }

  void Scalar(const std::string& pointer) {
    static const char* const kScalars[] = {
        "0",        "-1.5e3",     "1e-999", "123456789012345678901234567890",
        "true",     "false",      "null",   "\"s,]}\"",
        "\"\\\"\"", "\"\\u005b\""};
    const std::size_t offset = document_.text.size();
    document_.text += kScalars[Pick(10)];
    document_.leaves.push_back({offset, document_.text.size(), pointer});
  }

  void Value(const std::string& pointer, int depth) {
    const unsigned kind = depth >= 4 ? 2 : Pick(3);
    if (kind == 2) {
      Scalar(pointer);
    } else if (kind == 0) {
      document_.text += '[';
      const unsigned n = Pick(4);
      for (unsigned i = 0; i < n; ++i) {
        if (i > 0) document_.text += ',';
        Space();
        Value(PointerAppend(pointer, i), depth + 1);
        Space();
      }
      document_.text += ']';
    } else {
      document_.text += '{';
      const unsigned n = Pick(4);
      for (unsigned i = 0; i < n; ++i) {
        if (i > 0) document_.text += ',';
        Space();
        auto [text, key] = Key();
        document_.text += text;
        Space();
        document_.text += ':';
        Space();
        Value(PointerAppend(pointer, key), depth + 1);
        Space();
      }
      document_.text += '}';
    }
  }

  unsigned Pick(unsigned n) { return std::uniform_int_distribution<unsigned>(0, n - 1)(random_); }

  std::mt19937 random_;
  Document document_;
};

// Line and column (1-based, bytes) of `offset`.
std::pair<std::size_t, std::size_t> LineAndColumn(const std::string& text, std::size_t offset) {
  const std::string before = text.substr(0, offset);
  const std::size_t newline = before.rfind('\n');
  return {static_cast<std::size_t>(std::count(before.begin(), before.end(), '\n')) + 1,
          newline == std::string::npos ? offset + 1 : offset - newline};
}

// Property: corrupting one value of a valid document is reported exactly at that value, whatever
// the corruption: a number too large, a bad literal, a bad string, or the text ending inside one.
TEST(ParseJsonText, ACorruptedValueIsReportedAtItsLineColumnAndPointer) {
  struct Corruption {
    const char* value;  // Replaces the value; "\"abc" also cuts the text after it.
    const char* reason_start;
  };
  const std::vector<Corruption> corruptions = {
      {"1e999", "number 1e999 does not fit a double"},
      {"-1e999", "number -1e999 does not fit a double"},
      {"tru", "syntax error while parsing value - invalid literal"},
      {"nul", "syntax error while parsing value - invalid literal"},
      {"NaN", "syntax error while parsing value - invalid literal"},
      {"1.", "syntax error while parsing value - invalid number; expected digit after '.'"},
      {"\"a\\q\"",
       "syntax error while parsing value - invalid string: forbidden character after backslash"},
      {"\"a\x01\"", "syntax error while parsing value - invalid string: control character U+0001"},
      {"\"\xff\"", "syntax error while parsing value - invalid string: ill-formed UTF-8 byte"},
      {"\"abc", "syntax error while parsing value - invalid string: missing closing quote"},
  };
  int checked = 0;
  for (unsigned seed = 1; seed <= 300; ++seed) {
    const Document document = DocumentWriter(seed).Write();
    ASSERT_TRUE(ParseJsonText(document.text).ok()) << document.text;
    if (document.leaves.empty()) continue;  // [] or {}
    const Document::Leaf& leaf = document.leaves[seed % document.leaves.size()];
    const Corruption& corruption = corruptions[seed % corruptions.size()];
    std::string text = document.text.substr(0, leaf.offset) + corruption.value;
    if (std::string_view(corruption.value) != "\"abc") text += document.text.substr(leaf.end);
    const JsonParseResult result = ParseJsonText(text);
    ASSERT_TRUE(result.syntax_error.has_value()) << text;
    const auto [line, column] = LineAndColumn(text, leaf.offset);
    const JsonSyntaxError& error = *result.syntax_error;
    EXPECT_EQ(error.line, line) << text << "\n" << FormatJsonSyntaxError(error);
    EXPECT_EQ(error.column, column) << text << "\n" << FormatJsonSyntaxError(error);
    EXPECT_EQ(error.pointer, leaf.pointer) << text << "\n" << FormatJsonSyntaxError(error);
    EXPECT_TRUE(error.reason.starts_with(corruption.reason_start)) << error.reason;
    ++checked;
  }
  EXPECT_GE(checked, 200);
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
  EXPECT_EQ(
      truncated.error->message,
      "parse error: line 1, column 39 (at /method): syntax error while parsing value - invalid "
      "string: missing closing quote");
  ASSERT_TRUE(truncated.error->syntax_error.has_value());
  EXPECT_EQ(truncated.error->syntax_error->line, 1u);
  EXPECT_EQ(truncated.error->syntax_error->column, 39u);
  EXPECT_EQ(truncated.error->syntax_error->pointer, "/method");
  EXPECT_TRUE(truncated.error->problems.empty());
  EXPECT_EQ(truncated.id, "null");
  EXPECT_TRUE(truncated.method.empty());
  const RpcRequest overflow = ReadOne(
      R"({"jsonrpc":"2.0","id":1,"method":"task.validate","params":{"task":{"a":[1e999]}}})");
  ASSERT_TRUE(overflow.error.has_value());
  EXPECT_EQ(overflow.error->code, rpc_error::kParseError);
  EXPECT_EQ(
      overflow.error->message,
      "parse error: line 1, column 73 (at /params/task/a/0): number 1e999 does not fit a double");
  ASSERT_TRUE(overflow.error->syntax_error.has_value());
  EXPECT_EQ(*overflow.error->syntax_error,
            (JsonSyntaxError{1, 73, "/params/task/a/0", "number 1e999 does not fit a double"}));
  EXPECT_EQ(overflow.id, "null");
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
