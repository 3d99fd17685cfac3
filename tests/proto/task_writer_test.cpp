// TaskToJson: the canonical document parses back to the same task, is accepted by the schema, and is a
// fixed point (writing the re-parsed task gives the same document, numbers up to rounding).

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "json_schema.h"
#include "task_rules.h"
#include "test_util.h"
#include "uamp/model/math.h"
#include "uamp/proto/task.h"

namespace uamp::proto {
namespace {

namespace fs = std::filesystem;
using test::Json;

// Structural equality with numbers compared to `tolerance`; returns the first difference.
std::string Difference(const Json& a, const Json& b, double tolerance, const std::string& pointer = "") {
  if (a.is_number() && b.is_number()) {
    const double d = std::abs(a.get<double>() - b.get<double>());
    return d <= tolerance ? "" : pointer + ": " + a.dump() + " vs " + b.dump();
  }
  if (a.type() != b.type()) return pointer + ": " + a.dump() + " vs " + b.dump();
  if (a.is_object()) {
    if (a.size() != b.size()) return pointer + ": different keys";
    for (const auto& [key, value] : a.items()) {
      if (!b.contains(key)) return pointer + "/" + key + ": missing";
      const std::string d = Difference(value, b.at(key), tolerance, pointer + "/" + key);
      if (!d.empty()) return d;
    }
    return "";
  }
  if (a.is_array()) {
    if (a.size() != b.size()) return pointer + ": different sizes";
    for (std::size_t i = 0; i < a.size(); ++i) {
      const std::string d = Difference(a[i], b[i], tolerance, pointer + "/" + std::to_string(i));
      if (!d.empty()) return d;
    }
    return "";
  }
  return a == b ? "" : pointer + ": " + a.dump() + " vs " + b.dump();
}

std::vector<std::pair<std::string, std::string>> Documents() {
  std::vector<std::pair<std::string, std::string>> documents = {{"base", test::BaseTask().dump()}};
  for (const auto& entry : fs::directory_iterator(fs::path(test::SourceDir()) / "proto" / "examples" / "valid")) {
    documents.emplace_back(entry.path().string(), test::ReadFile(entry.path()));
  }
  return documents;
}

TEST(TaskWriter, CanonicalDocumentParsesBackToTheSameTask) {
  const test::JsonSchema schema = test::JsonSchema::FromFile(test::SourceDir() + "/proto/schema/task.schema.json");
  const TaskContext context = TaskFileContext(test::SourceDir() + "/proto/examples/valid/task.json");
  for (const auto& [name, text] : Documents()) {
    SCOPED_TRACE(name);
    const TaskParseResult first = ParseTask(text, context);
    ASSERT_TRUE(first.ok()) << FormatProblems(first.problems);
    const std::string written = TaskToJson(*first.task);
    EXPECT_EQ(schema.Validate(Json::parse(written)), std::vector<std::string>{}) << written;
    const TaskParseResult second = ParseTask(written, context);
    ASSERT_TRUE(second.ok()) << FormatProblems(second.problems) << written;
    const planner::Task& a = *first.task;
    const planner::Task& b = *second.task;
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.robot.urdf_path, b.robot.urdf_path);
    EXPECT_EQ(a.robot.end_effector, b.robot.end_effector);
    EXPECT_TRUE(test::MatricesNear(a.start.X_WB.matrix(), b.start.X_WB.matrix(), 1e-15));
    EXPECT_EQ(a.start.joints, b.start.joints);
    ASSERT_EQ(a.scene.size(), b.scene.size());
    for (std::size_t i = 0; i < a.scene.size(); ++i) {
      EXPECT_EQ(a.scene[i].name, b.scene[i].name);
      EXPECT_EQ(a.scene[i].kind, b.scene[i].kind);
      EXPECT_EQ(a.scene[i].movable, b.scene[i].movable);
      EXPECT_EQ(a.scene[i].joints, b.scene[i].joints);
      EXPECT_TRUE(test::MatricesNear(a.scene[i].X_WO.matrix(), b.scene[i].X_WO.matrix(), 1e-15));
    }
    ASSERT_EQ(a.steps.size(), b.steps.size());
    for (std::size_t i = 0; i < a.steps.size(); ++i) {
      EXPECT_EQ(a.steps[i].index(), b.steps[i].index());
    }
    EXPECT_EQ(a.planner.sampler, b.planner.sampler);
    EXPECT_EQ(a.planner.seed, b.planner.seed);
    EXPECT_EQ(a.simulation.physics_step_s, b.simulation.physics_step_s);
    EXPECT_EQ(Json::parse(a.extensions_json), Json::parse(b.extensions_json));
    // A fixed point: the rewritten document equals the written one.
    EXPECT_EQ(Difference(Json::parse(written), Json::parse(TaskToJson(b)), 1e-15), "");
  }
}

TEST(TaskWriter, DisturbanceOptionsAreWrittenOnlyWhenSetAndParseBack) {
  const TaskContext context = TaskFileContext(test::SourceDir() + "/t.json");
  Json document{{"format", "uamp.task/1"}};
  {
    const TaskParseResult plain = ParseTask(document.dump(), context);
    ASSERT_TRUE(plain.ok()) << FormatProblems(plain.problems);
    const Json written = Json::parse(TaskToJson(*plain.task));
    for (const char* key : {"wind_velocity", "mismatch", "degraded_generator", "noise_scale"}) {
      EXPECT_FALSE(written["simulation"].contains(key)) << key;
    }
  }
  document["simulation"] = Json::parse(R"({
      "wind_velocity": {"mean_m_s": [0, 1, 0], "gust": {"amplitude_m_s": 2, "direction": [0, 0, -3]},
                        "turbulence": {"sigma_m_s": [1, 1, 1], "airspeed_m_s": 4, "seed": 2}},
      "mismatch": {"inertia_scale": 0.8, "gimbal_rate_scale": 2},
      "degraded_generator": {"index": 0, "thrust_scale": 0.5},
      "noise_scale": 0})");
  const TaskParseResult first = ParseTask(document.dump(), context);
  ASSERT_TRUE(first.ok()) << FormatProblems(first.problems);
  const std::string text = TaskToJson(*first.task);
  const test::JsonSchema schema =
      test::JsonSchema::FromFile(test::SourceDir() + "/proto/schema/task.schema.json");
  EXPECT_EQ(schema.Validate(Json::parse(text)), std::vector<std::string>{}) << text;
  const Json written = Json::parse(text);
  EXPECT_EQ(written["simulation"]["wind_velocity"]["gust"]["direction"],
            Json::parse("[0.0, 0.0, -1.0]"));
  EXPECT_EQ(written["simulation"]["mismatch"]["gimbal_rate_scale"], 2.0);
  EXPECT_EQ(written["simulation"]["noise_scale"], 0.0);
  const TaskParseResult second = ParseTask(text, context);
  ASSERT_TRUE(second.ok()) << FormatProblems(second.problems) << text;
  EXPECT_EQ(Difference(written, Json::parse(TaskToJson(*second.task)), 1e-15), "");
  EXPECT_TRUE(second.task->simulation.mismatch == first.task->simulation.mismatch);
  EXPECT_EQ(second.task->simulation.wind_velocity->turbulence->airspeed_m_s, 4.0);
}

TEST(TaskWriter, PosesAreWrittenAsXyzAndAPositiveScalarQuaternion) {
  Json document{{"format", "uamp.task/1"},
                {"start", {{"base", {{"xyz", {1, 2, 3}}, {"rpy", {0, 0, M_PI}}}}}}};
  const TaskParseResult result = ParseTask(document.dump(), TaskFileContext(test::SourceDir() + "/t.json"));
  ASSERT_TRUE(result.ok()) << FormatProblems(result.problems);
  const Json written = Json::parse(TaskToJson(*result.task));
  EXPECT_EQ(Difference(written["start"]["base"], Json::parse(R"({"xyz": [1, 2, 3], "quat": [0, 0, 1, 0]})"), 1e-15),
            "");
  EXPECT_EQ(written["robot"], "uam");
  EXPECT_EQ(written["planner"]["sampler"], "RRTConnect");
}

}  // namespace
}  // namespace uamp::proto
