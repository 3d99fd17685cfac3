// The task document parser: one test per validation rule (pointer and message), and the values a valid
// document produces (defaults, poses, paths, extensions).

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string_view>

#include "task_rules.h"
#include "test_util.h"
#include "uamp/model/math.h"
#include "uamp/proto/task.h"

namespace uamp::proto {
namespace {

using planner::Task;
using test::Json;

std::string Canonical(const std::string& path) {
  return std::filesystem::weakly_canonical(path).string();
}

// Where the in-process tests pretend the task file lives: paths relative to it resolve here.
std::string TaskDir() { return Canonical(test::SourceDir() + "/tests/proto"); }

TaskContext Context() {
  TaskContext context = TaskFileContext(TaskDir() + "/task.json");
  context.data_dir = test::SourceDir();
  return context;
}

std::vector<std::string> Lines(const TaskParseResult& result) {
  std::vector<std::string> lines;
  for (const Problem& problem : result.problems) lines.push_back(FormatProblem(problem));
  return lines;
}

std::string Substitute(std::string text, const std::string& dir) {
  for (const auto& [key, value] : {std::pair<std::string, std::string>{"{dir}", dir},
                                   {"{data}", Canonical(test::SourceDir())}}) {
    for (std::size_t at = text.find(key); at != std::string::npos; at = text.find(key, at)) {
      text.replace(at, key.size(), value);
    }
  }
  return text;
}

TaskParseResult Parse(const Json& document, const TaskContext& context = Context()) {
  return ParseTask(document.dump(2), context);
}

Task ParseValid(const Json& document) {
  TaskParseResult result = Parse(document);
  EXPECT_TRUE(result.ok()) << FormatProblems(result.problems);
  if (!result.ok()) return Task{};
  return *result.task;
}

class TaskRule : public ::testing::TestWithParam<test::RuleCase> {};

TEST_P(TaskRule, ReportsExactlyItsProblems) {
  const test::RuleCase& rule = GetParam();
  Json document = test::BaseTask();
  rule.edit(&document);
  const TaskParseResult result = Parse(document);
  std::vector<std::string> expected;
  for (const std::string& line : rule.expected) expected.push_back(Substitute(line, TaskDir()));
  EXPECT_EQ(Lines(result), expected);
  EXPECT_FALSE(result.ok());
}

INSTANTIATE_TEST_SUITE_P(Rules, TaskRule, ::testing::ValuesIn(test::RuleCases()), test::RuleCaseName());

TEST(TaskParser, RuleCasesHaveUniqueNames) {
  std::set<std::string> names;
  for (const test::RuleCase& rule : test::RuleCases()) {
    EXPECT_TRUE(names.insert(rule.name).second) << rule.name;
  }
}

TEST(TaskParser, BaseTaskIsValidWithEveryDefaultApplied) {
  const Task task = ParseValid(test::BaseTask());
  EXPECT_EQ(task.name, "cabinet");
  EXPECT_EQ(task.robot.builtin_name, "uam");
  EXPECT_EQ(task.robot.urdf_path, Canonical(test::SourceDir() + "/models/uam.urdf"));
  // From the model's <uamp end_effector="ee_link" gripper_joint="gripper" arm_joints="arm_1 arm_2 arm_3"/>.
  EXPECT_EQ(task.robot.end_effector, "ee_link");
  EXPECT_EQ(task.robot.gripper_joint, "gripper");
  EXPECT_EQ(task.robot.arm_joints, (std::vector<std::string>{"arm_1", "arm_2", "arm_3"}));
  ASSERT_NE(task.robot.model, nullptr);

  EXPECT_TRUE(test::MatricesNear(task.start.X_WB.matrix(),
                                 planner::PoseFromXyzRpy({0, 0, 1.0}, {0, 0, 0}).matrix(), 0.0));
  EXPECT_EQ(task.start.joints, (std::map<std::string, double>{{"arm_1", 0.0}}));

  ASSERT_EQ(task.scene.size(), 4u);
  EXPECT_EQ(task.scene[0].kind, planner::ObjectKind::kBox);
  EXPECT_TRUE(test::MatricesNear(task.scene[0].box_size, Eigen::Vector3d(8, 8, 0.02), 0.0));
  EXPECT_FALSE(task.scene[0].movable);  // A primitive is fixed unless "movable": true.
  EXPECT_EQ(task.scene[1].kind, planner::ObjectKind::kUrdf);
  EXPECT_EQ(task.scene[1].urdf_path, Canonical(test::SourceDir() + "/models/objects/cabinet.urdf"));
  EXPECT_TRUE(task.scene[1].movable);  // A URDF object is movable unless "fixed": true.
  ASSERT_NE(task.scene[1].model, nullptr);
  EXPECT_EQ(task.scene[1].model->name(), "cabinet");
  EXPECT_EQ(task.scene[0].model, nullptr);
  EXPECT_EQ(task.scene[1].joints, (std::map<std::string, double>{{"door_hinge", 0.0}}));
  EXPECT_TRUE(test::MatricesNear(task.scene[1].X_WO.translation(), Eigen::Vector3d(1.5, 0, 0), 0.0));
  EXPECT_TRUE(test::MatricesNear(task.scene[1].X_WO.linear(), Eigen::Matrix3d::Identity(), 0.0));
  EXPECT_EQ(task.scene[3].kind, planner::ObjectKind::kCylinder);
  EXPECT_EQ(task.scene[3].radius, 0.1);
  EXPECT_EQ(task.scene[3].length, 2.0);

  ASSERT_EQ(task.steps.size(), 8u);
  const auto& pick = std::get<planner::PickStep>(task.steps[0]);
  EXPECT_EQ(pick.object, "cabinet");
  EXPECT_EQ(pick.link, "door_handle");
  EXPECT_FALSE(pick.X_LE.has_value());
  const auto& move = std::get<planner::MoveJointStep>(task.steps[1]);
  EXPECT_EQ(move.joint, "door_hinge");
  EXPECT_EQ(move.to, 1.57);
  EXPECT_EQ(move.tolerance, 0.02);
  EXPECT_EQ(std::get<planner::ReleaseStep>(task.steps[2]).retreat, 0.05);
  EXPECT_EQ(std::get<planner::PickStep>(task.steps[3]).link, "toy");  // The root link by default.
  const auto& place = std::get<planner::PlaceStep>(task.steps[4]);
  EXPECT_EQ(place.into_object, "cabinet");
  EXPECT_EQ(place.into_link, "shelf");
  EXPECT_TRUE(place.release);
  EXPECT_FALSE(place.straight);
  EXPECT_EQ(place.tolerance.position, 0.01);
  EXPECT_EQ(place.tolerance.orientation, 0.02);
  EXPECT_STREQ(planner::StepActionName(task.steps[4]), "place");

  const planner::PlannerOptions defaults;
  EXPECT_EQ(task.planner.seed, 1u);
  EXPECT_EQ(task.planner.sampler, "RRTConnect");
  EXPECT_EQ(task.planner.optimizer, defaults.optimizer);
  EXPECT_EQ(task.planner.waypoints, defaults.waypoints);
  EXPECT_EQ(task.planner.mode, "vkc");
  EXPECT_EQ(task.simulation.physics_step_s, 0.001);
  EXPECT_EQ(task.simulation.delay_s, 0.02);
  EXPECT_TRUE(task.simulation.noise);
  EXPECT_EQ(task.extensions_json, "{}");
}

TEST(TaskParser, DisturbanceAndMismatchOptionsAreReadWithTheirDefaults) {
  {
    const Task task = ParseValid(test::BaseTask());
    EXPECT_FALSE(task.simulation.wind_velocity.has_value());
    EXPECT_TRUE(task.simulation.mismatch == planner::ModelMismatch{});
    EXPECT_FALSE(task.simulation.degraded_generator.has_value());
    EXPECT_EQ(task.simulation.noise_scale, 1.0);
  }
  Json document = test::BaseTask();
  document["simulation"]["wind_velocity"] = Json::parse(R"({
      "mean_m_s": [1, 0.5, 0],
      "gust": {"start_s": 2, "amplitude_m_s": 3, "direction": [0, 2, 0]},
      "turbulence": {"sigma_m_s": [0.5, 0.4, 0.3], "seed": 9}})");
  document["simulation"]["mismatch"] =
      Json::parse(R"({"mass_scale": 1.2, "com_offset_m": [0.01, 0, -0.02],
      "gimbal_rate_scale": 0.5, "drag_torque_scale": 0})");
  document["simulation"]["degraded_generator"] =
      Json::parse(R"({"index": 3, "thrust_scale": 0.7})");
  document["simulation"]["noise_scale"] = 2.5;
  const Task task = ParseValid(document);
  ASSERT_TRUE(task.simulation.wind_velocity.has_value());
  const planner::WindVelocity& w = *task.simulation.wind_velocity;
  EXPECT_EQ(w.mean_W, Eigen::Vector3d(1, 0.5, 0));
  ASSERT_TRUE(w.gust.has_value());
  EXPECT_EQ(w.gust->start_s, 2.0);
  EXPECT_EQ(w.gust->duration_s, 1.0);  // the default
  EXPECT_EQ(w.gust->amplitude_m_s, 3.0);
  EXPECT_EQ(w.gust->direction_W, Eigen::Vector3d::UnitY());  // normalised
  ASSERT_TRUE(w.turbulence.has_value());
  EXPECT_EQ(w.turbulence->sigma_m_s, Eigen::Vector3d(0.5, 0.4, 0.3));
  EXPECT_EQ(w.turbulence->length_scale_m, Eigen::Vector3d(23.0, 23.0, 3.05));
  EXPECT_EQ(w.turbulence->airspeed_m_s, 0.0);  // derived from the mean
  EXPECT_EQ(w.turbulence->seed, 9u);
  const planner::ModelMismatch& m = task.simulation.mismatch;
  EXPECT_EQ(m.mass_scale, 1.2);
  EXPECT_EQ(m.inertia_scale, 1.0);
  EXPECT_EQ(m.com_offset_B, Eigen::Vector3d(0.01, 0, -0.02));
  EXPECT_EQ(m.drag_torque_scale, 0.0);
  ASSERT_TRUE(m.gimbal_rate_scale.has_value());
  EXPECT_EQ(*m.gimbal_rate_scale, 0.5);
  ASSERT_TRUE(task.simulation.degraded_generator.has_value());
  EXPECT_EQ(task.simulation.degraded_generator->index, 3);
  EXPECT_EQ(task.simulation.degraded_generator->thrust_scale, 0.7);
  EXPECT_EQ(task.simulation.noise_scale, 2.5);
}

TEST(TaskParser, MinimalDocumentUsesTheBuiltinRobotAndNothingElse) {
  const Task task = ParseValid(Json{{"format", "uamp.task/1"}});
  EXPECT_EQ(task.name, "task");
  EXPECT_EQ(task.robot.builtin_name, "uam");
  ASSERT_NE(task.robot.model, nullptr);
  EXPECT_TRUE(task.scene.empty());
  EXPECT_TRUE(task.steps.empty());
  EXPECT_TRUE(task.start.X_WB.isApprox(Eigen::Isometry3d::Identity()));
}

TEST(TaskParser, QuaternionIsXyzwAndNormalised) {
  Json document{{"format", "uamp.task/1"}, {"start", {{"base", {{"quat", {0, 0, 2, 2}}}}}}};
  const Task task = ParseValid(document);
  // [0, 0, 2, 2] normalises to a rotation of 90° about z.
  const Eigen::Matrix3d expected = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_TRUE(test::MatricesNear(task.start.X_WB.linear(), expected, 1e-15));
}

TEST(TaskParser, RpyIsUrdfFixedAxis) {
  Json document{{"format", "uamp.task/1"},
                {"start", {{"base", {{"xyz", {1, 2, 3}}, {"rpy", {0.1, -0.2, 0.3}}}}}}};
  const Task task = ParseValid(document);
  const Eigen::Matrix3d expected = (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) *
                                    Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitY()) *
                                    Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()))
                                       .toRotationMatrix();
  EXPECT_TRUE(test::MatricesNear(task.start.X_WB.linear(), expected, 1e-15));
  EXPECT_TRUE(test::MatricesNear(task.start.X_WB.translation(), Eigen::Vector3d(1, 2, 3), 0.0));
}

TEST(TaskParser, ExtensionsAreKeptVerbatimAndNotChecked) {
  Json document = test::BaseTask();
  document["extensions"] = Json::parse(R"({"my-tool": {"colour": "red", "nested": [1, {"any": null}]}})");
  const Task task = ParseValid(document);
  EXPECT_EQ(task.extensions_json, document["extensions"].dump());
}

TEST(TaskParser, IntegersMayBeWrittenWithAFractionOfZero) {
  Json document{{"format", "uamp.task/1"}, {"planner", {{"seed", 3.0}, {"waypoints", 40.0}}}};
  const Task task = ParseValid(document);
  EXPECT_EQ(task.planner.seed, 3u);
  EXPECT_EQ(task.planner.waypoints, 40);
}

TEST(TaskParser, GotoMayGiveBaseAndEndEffectorTogether) {
  Json document = test::BaseTask();
  document["steps"].push_back(Json::parse(
      R"({"action": "goto", "base": {"xyz": [0, 0, 1]}, "ee": {"xyz": [0.3, 0, 0.7]}, "tolerance": {"position": 0.05}})"));
  const Task task = ParseValid(document);
  const auto& step = std::get<planner::GotoStep>(task.steps.back());
  ASSERT_TRUE(step.X_WB.has_value());
  ASSERT_TRUE(step.X_WE.has_value());
  EXPECT_EQ(step.tolerance.position, 0.05);
  EXPECT_EQ(step.tolerance.orientation, 0.02);
}

TEST(TaskParser, IntoAnObjectMeansItsRootLink) {
  Json document = test::BaseTask();
  document["steps"][4]["into"] = "cabinet";
  const Task task = ParseValid(document);
  EXPECT_EQ(std::get<planner::PlaceStep>(task.steps[4]).into_link, "cabinet");
}

TEST(TaskParser, PlaceWithoutReleaseKeepsTheObjectHeld) {
  Json document = test::BaseTask();
  document["steps"][4] = Json::parse(R"({"action": "place", "object": "toy", "pose": {}, "release": false})");
  document["steps"].insert(document["steps"].begin() + 5, Json::parse(R"({"action": "release"})"));
  const Task task = ParseValid(document);
  EXPECT_FALSE(std::get<planner::PlaceStep>(task.steps[4]).release);
}

TEST(TaskParser, FixedArticulatedObjectCanBeOperatedThroughItsHandle) {
  Json document = test::BaseTask();
  document["scene"][1]["fixed"] = true;
  document["steps"] = Json::parse(R"([
    {"action": "pick", "object": "cabinet", "link": "door_handle"},
    {"action": "move_joint", "object": "cabinet", "joint": "door_hinge", "to": 2.0},
    {"action": "release"}])");
  const Task task = ParseValid(document);
  EXPECT_FALSE(task.scene[1].movable);
}

TEST(TaskParser, RelativePathsResolveAgainstTheTaskFile) {
  Json document{{"format", "uamp.task/1"},
                {"robot", {{"urdf", "../../models/uam.urdf"}, {"end_effector", "ee_link"}}},
                {"scene", {{{"name", "wedge"}, {"mesh", {{"file", "data/wedge.stl"}, {"scale", {2, 2, 2}}}}}}}};
  const Task task = ParseValid(document);
  EXPECT_EQ(task.robot.urdf_path, Canonical(test::SourceDir() + "/models/uam.urdf"));
  EXPECT_EQ(task.robot.end_effector, "ee_link");
  ASSERT_EQ(task.scene.size(), 1u);
  EXPECT_EQ(task.scene[0].mesh_path, TaskDir() + "/data/wedge.stl");
  ASSERT_NE(task.scene[0].mesh, nullptr);  // Loaded, with the scale applied.
  EXPECT_EQ(task.scene[0].mesh->mesh->vertices.size() >= 4u, true);
  EXPECT_TRUE(test::MatricesNear(task.scene[0].mesh->scale, Eigen::Vector3d(2, 2, 2), 0.0));
}

TEST(TaskParser, ReportsEveryProblemAtOnce) {
  Json document = test::BaseTask();
  document["format"] = "uamp.task/0";
  document["scene"][0]["box"]["size"][0] = -1;
  document["steps"][3]["object"] = "toyy";
  document["planner"]["sampler"] = "RRT*";
  const std::vector<std::string> lines = Lines(Parse(document));
  ASSERT_EQ(lines.size(), 4u) << ::testing::PrintToString(lines);
  EXPECT_EQ(lines[0].substr(0, 8), "/format:");
  EXPECT_EQ(lines[1].substr(0, 20), "/scene/0/box/size/0:");
  EXPECT_EQ(lines[2].substr(0, 17), "/planner/sampler:");
  EXPECT_EQ(lines[3].substr(0, 16), "/steps/3/object:");
}

TEST(TaskParser, MalformedJsonIsOneProblemWithLineAndColumn) {
  const TaskParseResult result = ParseTask("{\n  \"format\": \"uamp.task/1\",\n}", Context());
  ASSERT_EQ(result.problems.size(), 1u);
  EXPECT_EQ(result.problems[0].pointer, "");
  EXPECT_EQ(
      result.problems[0].message,
      "the document is not valid JSON: line 3, column 1: syntax error while parsing object key - "
      "unexpected '}'; expected string literal");
  EXPECT_EQ(FormatProblem(result.problems[0]).substr(0, 12), "(document): ");
  ASSERT_TRUE(result.syntax_error.has_value());
  EXPECT_EQ(result.syntax_error->line, 3u);
  EXPECT_EQ(result.syntax_error->column, 1u);
}

TEST(TaskParser, MalformedJsonInsideAValueIsAProblemAtItsPointer) {
  const TaskParseResult result =
      ParseTask("{\"format\": \"uamp.task/1\",\n \"robot\": {\"pose\": [0, -1e999]}}", Context());
  ASSERT_EQ(result.problems.size(), 1u);
  EXPECT_EQ(result.problems[0], (Problem{"/robot/pose/1",
                                         "the document is not valid JSON: line 2, column 24 (at "
                                         "/robot/pose/1): number -1e999 does not fit a double"}));
  ASSERT_TRUE(result.syntax_error.has_value());
  EXPECT_EQ(*result.syntax_error,
            (JsonSyntaxError{2, 24, "/robot/pose/1", "number -1e999 does not fit a double"}));
  EXPECT_FALSE(ParseTask("{\"format\": \"uamp.task/1\"}", Context()).syntax_error.has_value());
}

TEST(TaskParser, EmptyTextAndTrailingTextAreNotJson) {
  for (const char* text : {"", "   ", "{\"format\": \"uamp.task/1\"} {}", "{\"format\": 1e999}"}) {
    const TaskParseResult result = ParseTask(text, Context());
    ASSERT_EQ(result.problems.size(), 1u) << text;
    EXPECT_EQ(result.problems[0].pointer,
              text == std::string_view("{\"format\": 1e999}") ? "/format" : "")
        << text;
    EXPECT_EQ(result.problems[0].message.substr(0, 31), "the document is not valid JSON:") << text;
  }
}

TEST(TaskParser, AbsurdNestingIsRefusedWithoutExhaustingTheStack) {
  // Ten million levels would overflow a recursive parser, printer or destructor.
  const std::string deep = R"({"format": "uamp.task/1", "extensions": {"x": )" + std::string(10'000'000, '[') +
                           std::string(10'000'000, ']') + "}}";
  const TaskParseResult result = ParseTask(deep, Context());
  ASSERT_EQ(result.problems.size(), 1u);
  EXPECT_EQ(result.problems[0].pointer.substr(0, 16), "/extensions/x/0/");
  EXPECT_EQ(result.problems[0].message,
            "arrays and objects nest deeper than 128 levels here; a task document needs far fewer");
  // 100 levels inside extensions are fine.
  const std::string fine = R"({"format": "uamp.task/1", "extensions": {"x": )" + std::string(100, '[') +
                           std::string(100, ']') + "}}";
  EXPECT_TRUE(ParseTask(fine, Context()).ok());
}

TEST(TaskParser, DocumentMustBeAnObject) {
  const TaskParseResult result = ParseTask("[1, 2]", Context());
  EXPECT_EQ(Lines(result),
            std::vector<std::string>{"(document): expected the document to be a JSON object, got an array"});
}

TEST(TaskParser, RepeatedKeysAreReportedWithTheirPointer) {
  const TaskParseResult result = ParseTask(
      R"({"format": "uamp.task/1", "scene": [{"name": "a", "box": {"size": [1, 1, 1], "size": [2, 2, 2]}}], "format": "uamp.task/1"})",
      Context());
  EXPECT_EQ(Lines(result),
            (std::vector<std::string>{
                R"(/scene/0/box/size: key "size" appears more than once in this object (JSON keeps only the last; remove the others))",
                R"(/format: key "format" appears more than once in this object (JSON keeps only the last; remove the others))"}));
}

TEST(TaskParser, KeysWithSlashOrTildeAreEscapedInPointers) {
  Json document{{"format", "uamp.task/1"}, {"a/b~c", 1}};
  EXPECT_EQ(Lines(Parse(document)),
            std::vector<std::string>{
                R"(/a~1b~0c: unknown key "a/b~c" (valid keys: format, name, robot, start, scene, steps, goals, places, planner, simulation, extensions))"});
}

TEST(TaskParser, ReadsTaskFilesAndReportsUnreadableOnes) {
  const TaskParseResult valid = ParseTaskFile(test::SourceDir() + "/proto/examples/valid/minimal.json");
  EXPECT_TRUE(valid.ok()) << FormatProblems(valid.problems);
  EXPECT_EQ(Lines(ParseTaskFile(test::SourceDir() + "/proto/examples/nope.json")),
            std::vector<std::string>{"(document): cannot read the task file: no such file"});
  EXPECT_EQ(Lines(ParseTaskFile(test::SourceDir() + "/proto/examples")),
            std::vector<std::string>{"(document): cannot read the task file: it is a folder"});
}

TEST(TaskParser, UsesTheGivenModelLoader) {
  std::vector<std::string> loaded;
  TaskContext context = Context();
  context.load_model = [&loaded](const std::string& path) -> std::shared_ptr<const planner::UrdfImport> {
    loaded.push_back(path);
    throw std::runtime_error("no models today");
  };
  const TaskParseResult result = Parse(test::BaseTask(), context);
  EXPECT_EQ(loaded.size(), 3u);  // The robot, the cabinet, the toy.
  ASSERT_GE(result.problems.size(), 1u);
  EXPECT_EQ(FormatProblem(result.problems[0]),
            R"(/robot: cannot import "package://uamp/models/uam.urdf": no models today)");
}

TEST(TaskParser, CachingLoaderSharesImportsUntilTheFileChanges) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("uamp_cache_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path urdf = dir / "lid.urdf";
  std::ofstream(urdf) << R"(<robot name="lid"><link name="base"/></robot>)";
  const ModelLoader load = CachingModelLoader();
  const auto first = load(urdf.string());
  EXPECT_EQ(load(urdf.string()), first);  // The same import, not a copy.
  EXPECT_EQ(first->model->num_links(), 1);
  // An edit (other size, later time) is imported again.
  std::ofstream(urdf) << R"(<robot name="lid"><link name="base"/><link name="top"/>)"
                      << R"(<joint name="j" type="fixed"><parent link="base"/><child link="top"/></joint></robot>)";
  fs::last_write_time(urdf, fs::last_write_time(urdf) + std::chrono::seconds(2));
  const auto second = load(urdf.string());
  EXPECT_NE(second, first);
  EXPECT_EQ(second->model->num_links(), 2);
  // A file the importer rejects is reported by an exception, and not cached as a model.
  std::ofstream(urdf) << "<robot";
  EXPECT_THROW(load(urdf.string()), planner::UrdfError);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace uamp::proto
