// The JSON Schema of the task document against the parser: the examples pass or fail both as expected,
// every rule case is accepted or rejected by the schema as declared here, and the schema's names,
// enumerations and defaults are the parser's.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>
#include <string>

#include "json_schema.h"
#include "task_rules.h"
#include "test_util.h"
#include "uamp/model/task.h"
#include "uamp/proto/paths.h"
#include "uamp/proto/task.h"

namespace uamp::proto {
namespace {

namespace fs = std::filesystem;
using test::Json;

const Json& SchemaJson() {
  static const Json schema = Json::parse(test::ReadFile(test::SourceDir() + "/proto/schema/task.schema.json"));
  return schema;
}

const test::JsonSchema& Schema() {
  static const test::JsonSchema schema(SchemaJson());
  return schema;
}

std::vector<fs::path> JsonFiles(const fs::path& folder) {
  std::vector<fs::path> files;
  if (!fs::exists(folder)) return files;
  for (const auto& entry : fs::directory_iterator(folder)) {
    if (entry.path().extension() == ".json") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// As `uamp validate` prints them: a file that is not JSON as FILE:LINE:COLUMN.
std::vector<std::string> Lines(const TaskParseResult& result, const std::string& file) {
  if (const std::optional<JsonSyntaxError>& e = result.syntax_error) {
    return {file + ":" + std::to_string(e->line) + ":" + std::to_string(e->column) +
            ": not valid JSON" + (e->pointer.empty() ? "" : " (at " + e->pointer + ")") + ": " +
            e->reason};
  }
  std::vector<std::string> lines;
  for (const Problem& p : result.problems) {
    lines.push_back(p.pointer.empty() ? file + ": " + p.message : FormatProblem(p));
  }
  return lines;
}

std::vector<std::string> ExpectedLines(const fs::path& file) {
  std::vector<std::string> lines;
  std::istringstream text(test::ReadFile(file));
  for (std::string line; std::getline(text, line);) {
    // Messages name absolute paths: the examples' folder is written {dir}, the data folder {data}.
    for (const auto& [key, value] :
         {std::pair<std::string, std::string>{"{dir}", fs::absolute(file.parent_path()).lexically_normal().string()},
          {"{data}", fs::weakly_canonical(DataDir()).string()}}) {
      for (std::size_t at = line.find(key); at != std::string::npos; at = line.find(key, at)) {
        line.replace(at, key.size(), value);
      }
    }
    if (!line.empty()) lines.push_back(line);
  }
  return lines;
}

// --- The validator itself must be able to fail.

TEST(JsonSchemaValidator, RejectsWhatItShould) {
  const test::JsonSchema schema(Json::parse(R"({
    "type": "object", "required": ["a"], "additionalProperties": false,
    "properties": {
      "a": {"type": "integer", "minimum": 1, "maximum": 3},
      "b": {"type": "array", "minItems": 2, "maxItems": 2, "items": {"enum": ["x", "y"]}},
      "c": {"oneOf": [{"type": "string", "pattern": "^[a-z]+$"}, {"type": "number", "exclusiveMinimum": 0}]},
      "d": {"$ref": "#/$defs/d"}, "e": {"not": {"const": 0}}, "f": {"anyOf": [{"type": "null"}, {"minLength": 2}]}
    },
    "$defs": {"d": {"type": "boolean"}}})"));
  EXPECT_TRUE(schema.Validate(Json::parse(R"({"a": 2, "b": ["x", "y"], "c": "abc", "d": true, "e": 1, "f": "ab"})")).empty());
  EXPECT_TRUE(schema.Validate(Json::parse(R"({"a": 2.0})")).empty());  // 2.0 is an integer in JSON Schema.
  for (const char* bad : {R"({})", R"({"a": 0})", R"({"a": 4})", R"({"a": 1.5})", R"({"a": 1, "z": 1})",
                          R"({"a": 1, "b": ["x"]})", R"({"a": 1, "b": ["x", "z"]})", R"({"a": 1, "c": "A"})",
                          R"({"a": 1, "c": 0})", R"({"a": 1, "d": 1})", R"({"a": 1, "e": 0.0})",
                          R"({"a": 1, "f": "a"})", R"([])"}) {
    EXPECT_FALSE(schema.Validate(Json::parse(bad)).empty()) << bad;
  }
  EXPECT_THROW(test::JsonSchema(Json::parse(R"({"patternProperties": {}})")), std::invalid_argument);
}

// --- Examples.

TEST(TaskExamples, ValidOnesPassTheParserAndTheSchema) {
  std::vector<fs::path> files = JsonFiles(test::SourceDir() + "/proto/examples/valid");
  // The bundled tasks (examples/*.json) must be valid too.
  for (const fs::path& file : JsonFiles(test::SourceDir() + "/examples")) files.push_back(file);
  ASSERT_GE(files.size(), 5u);
  for (const fs::path& file : files) {
    SCOPED_TRACE(file.string());
    const TaskParseResult result = ParseTaskFile(file.string());
    EXPECT_TRUE(result.ok()) << FormatProblems(result.problems);
    EXPECT_EQ(Schema().Validate(Json::parse(test::ReadFile(file))), std::vector<std::string>{});
  }
}

// Which invalid examples only break rules a schema cannot express (names, files, limits, the sequence).
const std::set<std::string> kSchemaAcceptsExample = {"files", "limits", "sequence", "typo_object"};

TEST(TaskExamples, InvalidOnesGiveExactlyTheirExpectedProblems) {
  const std::vector<fs::path> files = JsonFiles(test::SourceDir() + "/proto/examples/invalid");
  ASSERT_GE(files.size(), 8u);
  for (const fs::path& file : files) {
    SCOPED_TRACE(file.string());
    fs::path expected_file = file;
    expected_file.replace_extension(".expected");
    ASSERT_TRUE(fs::exists(expected_file)) << "every invalid example needs a .expected file";
    const TaskParseResult result = ParseTaskFile(file.string());
    EXPECT_FALSE(result.ok());
    EXPECT_EQ(Lines(result, file.filename().string()), ExpectedLines(expected_file));

    const std::string stem = file.stem().string();
    Json document;
    try {
      document = Json::parse(test::ReadFile(file));
    } catch (const Json::exception&) {
      EXPECT_EQ(stem, "not_json");
      continue;
    }
    EXPECT_EQ(Schema().Validate(document).empty(), kSchemaAcceptsExample.count(stem) == 1)
        << "schema verdict for " << stem;
  }
}

// --- Rule cases against the schema.

// Rule cases whose document is structurally fine for a JSON Schema; every other case must be rejected by it.
const std::set<std::string> kSchemaAcceptsRule = {
    // Names and references across the document.
    "object_name_duplicate", "pick_unknown_object", "pick_fixed_primitive", "pick_while_holding",
    "place_with_nothing_held", "place_of_other_object", "place_of_fixed_object", "move_joint_not_held",
    "release_with_nothing_held", "into_unknown_object", "into_itself", "link_of_primitive",
    "move_joint_of_primitive",
    // Contradicting flags (a schema could, ours does not).
    "movable_contradicts_fixed",
    // Files.
    "robot_file_missing", "mesh_file_does_not_exist", "urdf_file_does_not_exist", "package_file_does_not_exist",
    "package_unknown", "package_escapes_data", "package_without_path", "uri_scheme_unsupported",
    "file_uri_relative", "path_is_folder", "urdf_cannot_be_imported", "mesh_cannot_be_loaded",
    // Models.
    "pick_unknown_link", "into_unknown_link", "move_joint_unknown_joint", "move_joint_fixed_joint",
    "move_joint_beyond_limits", "move_joint_does_not_move_grasped_link", "pick_fixed_urdf_object",
    "pick_fixed_object_at_its_base", "start_joint_unknown", "start_joint_fixed", "start_joint_mimic",
    "start_joint_beyond_limits", "start_gripper_beyond_limits", "object_joint_unknown",
    "object_joint_beyond_limits", "robot_end_effector_unknown", "robot_gripper_joint_fixed"};

TEST(TaskSchema, AgreesWithTheParserOnEveryRuleCase) {
  std::set<std::string> names;
  for (const test::RuleCase& rule : test::RuleCases()) {
    names.insert(rule.name);
    Json document = test::BaseTask();
    rule.edit(&document);
    const bool accepted = Schema().Validate(document).empty();
    EXPECT_EQ(accepted, kSchemaAcceptsRule.count(rule.name) == 1) << rule.name;
  }
  for (const std::string& name : kSchemaAcceptsRule) EXPECT_EQ(names.count(name), 1u) << "no rule " << name;
  EXPECT_TRUE(Schema().Validate(test::BaseTask()).empty());
}

// --- Names, enumerations and defaults.

std::vector<std::string> Strings(const Json& array) {
  std::vector<std::string> strings;
  for (const Json& s : array) strings.push_back(s.get<std::string>());
  return strings;
}

template <std::size_t N>
std::vector<std::string> Strings(const std::array<std::string_view, N>& names) {
  return std::vector<std::string>(names.begin(), names.end());
}

const Json& Def(const std::string& name) { return SchemaJson()["$defs"][name]; }

TEST(TaskSchema, EnumerationsAreThePlannersLists) {
  EXPECT_EQ(Strings(Def("planner")["properties"]["sampler"]["enum"]), Strings(planner::kSamplerNames));
  EXPECT_EQ(Strings(Def("planner")["properties"]["optimizer"]["enum"]), Strings(planner::kOptimizerNames));
  EXPECT_EQ(Strings(Def("planner")["properties"]["mode"]["enum"]), Strings(planner::kPlanningModeNames));
  std::vector<std::string> robots;
  for (const planner::BuiltinRobot& robot : planner::kBuiltinRobots) robots.emplace_back(robot.name);
  EXPECT_EQ(Strings(SchemaJson()["properties"]["robot"]["oneOf"][0]["enum"]), robots);
  // The actions, in the Step variant's order.
  const std::vector<std::string> actions = {
      planner::StepActionName(planner::GotoStep{}), planner::StepActionName(planner::PickStep{}),
      planner::StepActionName(planner::PlaceStep{}), planner::StepActionName(planner::MoveJointStep{}),
      planner::StepActionName(planner::ReleaseStep{})};
  EXPECT_EQ(Strings(Def("step")["properties"]["action"]["enum"]), actions);
  EXPECT_EQ(SchemaJson()["properties"]["format"]["const"], kTaskFormat);
}

// Every key the schema lists is a key the parser knows (no "unknown key" problem), at every level.
void ExpectKnownKeys(const Json& document, const std::string& pointer_prefix, const std::string& where) {
  const TaskParseResult result = ParseTask(document.dump(), TaskFileContext(test::SourceDir() + "/t.json"));
  for (const Problem& problem : result.problems) {
    EXPECT_FALSE(problem.pointer.starts_with(pointer_prefix) && problem.message.starts_with("unknown key"))
        << where << ": " << FormatProblem(problem);
  }
}

TEST(TaskSchema, EveryKeyItListsIsKnownToTheParser) {
  for (const auto& [key, value] : SchemaJson()["properties"].items()) {
    ExpectKnownKeys(Json{{"format", "uamp.task/1"}, {key, 0}}, "/" + key, "top level " + key);
  }
  for (const char* section : {"planner", "simulation"}) {
    for (const auto& [key, value] : Def(section)["properties"].items()) {
      ExpectKnownKeys(Json{{"format", "uamp.task/1"}, {section, {{key, Json()}}}},
                      std::string("/") + section + "/" + key, std::string(section) + "." + key);
    }
  }
  for (const Json& kind : Def("object")["oneOf"]) {
    Json object = Json::object();
    for (const auto& [key, value] : kind["properties"].items()) object[key] = Json();
    ExpectKnownKeys(Json{{"format", "uamp.task/1"}, {"scene", {object}}}, "/scene/0", "object " + object.dump());
  }
  for (const Json& step : Def("step")["oneOf"]) {
    Json object = Json::object();
    for (const auto& [key, value] : step["properties"].items()) object[key] = key == "action" ? value["const"] : Json();
    ExpectKnownKeys(Json{{"format", "uamp.task/1"}, {"steps", {object}}}, "/steps/0", "step " + object.dump());
  }
  for (const auto& [key, value] : Def("pose_tolerance")["properties"].items()) {
    ExpectKnownKeys(Json{{"format", "uamp.task/1"},
                         {"steps", {{{"action", "goto"}, {"base", Json::object()}, {"tolerance", {{key, 1}}}}}}},
                    "/steps/0/tolerance", "tolerance." + key);
  }
}

// The schema's "default" of an option equals what the parser fills in when the option is absent.
TEST(TaskSchema, DefaultsAreTheParsersDefaults) {
  const TaskParseResult result = ParseTaskFile(test::SourceDir() + "/proto/examples/valid/minimal.json");
  ASSERT_TRUE(result.ok()) << FormatProblems(result.problems);
  const planner::Task& task = *result.task;
  const Json& p = Def("planner")["properties"];
  EXPECT_EQ(Def("seed")["default"].get<std::uint32_t>(), task.planner.seed);
  EXPECT_EQ(p["sampler"]["default"], task.planner.sampler);
  EXPECT_EQ(p["sampling_time_s"]["default"].get<double>(), task.planner.sampling_time_s);
  EXPECT_EQ(p["optimizer"]["default"], task.planner.optimizer);
  EXPECT_EQ(p["waypoints"]["default"].get<int>(), task.planner.waypoints);
  EXPECT_EQ(p["waypoints"]["maximum"].get<int>(), planner::kMaxWaypoints);
  EXPECT_EQ(p["time_limit_s"]["default"].get<double>(), task.planner.time_limit_s);
  EXPECT_EQ(p["safety_distance"]["default"].get<double>(), task.planner.safety_distance);
  EXPECT_EQ(p["velocity_weight"]["default"].get<double>(), task.planner.velocity_weight);
  EXPECT_EQ(p["acceleration_weight"]["default"].get<double>(), task.planner.acceleration_weight);
  EXPECT_EQ(p["mode"]["default"], task.planner.mode);
  const Json& s = Def("simulation")["properties"];
  EXPECT_EQ(s["duration_margin_s"]["default"].get<double>(), task.simulation.duration_margin_s);
  EXPECT_EQ(s["duration_margin_s"]["maximum"].get<double>(), planner::kMaxDurationMargin);
  EXPECT_EQ(s["noise"]["default"].get<bool>(), task.simulation.noise);
  EXPECT_EQ(s["delay_s"]["default"].get<double>(), task.simulation.delay_s);
  EXPECT_EQ(s["physics_step_s"]["default"].get<double>(), task.simulation.physics_step_s);
  EXPECT_EQ(s["physics_step_s"]["minimum"].get<double>(), planner::kMinPhysicsStep);
  EXPECT_EQ(s["physics_step_s"]["maximum"].get<double>(), planner::kMaxPhysicsStep);
  EXPECT_EQ(s["allocation"]["default"], task.simulation.allocation);
  EXPECT_EQ(s["allocation"]["enum"].size(), planner::kAllocationMethodNames.size());
  EXPECT_EQ(s["downwash"]["default"].get<bool>(), task.simulation.downwash);
  EXPECT_TRUE(task.simulation.wind_W.isZero());
  EXPECT_EQ(s["wind"]["default"], Json::array({0, 0, 0}));
  EXPECT_EQ(SchemaJson()["properties"]["name"]["default"], task.name);
  EXPECT_EQ(SchemaJson()["properties"]["robot"]["default"], task.robot.builtin_name);
  const Json& tolerance = Def("pose_tolerance")["properties"];
  EXPECT_EQ(tolerance["position"]["default"].get<double>(), planner::kDefaultPositionTolerance);
  EXPECT_EQ(tolerance["orientation"]["default"].get<double>(), planner::kDefaultOrientationTolerance);
  const Json& steps = Def("step")["oneOf"];
  EXPECT_EQ(steps[2]["properties"]["release"]["default"].get<bool>(), planner::PlaceStep{}.release);
  EXPECT_EQ(steps[2]["properties"]["straight"]["default"].get<bool>(), planner::PlaceStep{}.straight);
  EXPECT_EQ(steps[3]["properties"]["tolerance"]["default"].get<double>(), planner::kDefaultJointTolerance);
  EXPECT_EQ(steps[4]["properties"]["retreat"]["default"].get<double>(), planner::kDefaultRetreat);
}

}  // namespace
}  // namespace uamp::proto
