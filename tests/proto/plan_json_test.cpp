// The plan document: a real plan of the bundled cabinet task is valid under
// proto/schema/plan.schema.json and reads back (PlanFromJson) to the same document; the reader
// rejects, with a pointer, the malformed plans that the schema rejects.

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "json_schema.h"
#include "test_util.h"
#include "uamp/planner/task_planner.h"
#include "uamp/proto/plan.h"
#include "uamp/proto/task.h"

namespace uamp::proto {
namespace {

using Json = nlohmann::ordered_json;

const test::JsonSchema& Schema() {
  static const test::JsonSchema schema =
      test::JsonSchema::FromFile(test::SourceDir() + "/proto/schema/plan.schema.json");
  return schema;
}

// The cabinet task's plan document (every step kind but goto: pick, move_joint, release, place).
const std::string& CabinetPlan() {
  static const std::string text = [] {
    const TaskParseResult parsed = ParseTaskFile(test::SourceDir() + "/examples/cabinet.json");
    EXPECT_TRUE(parsed.ok()) << FormatProblems(parsed.problems);
    const planner::PlanResult plan = planner::PlanTask(*parsed.task);
    EXPECT_EQ(plan.status, planner::PlanStatus::kSuccess) << plan.message;
    return PlanToJson(plan, "cabinet");
  }();
  return text;
}

std::string Joined(const std::vector<std::string>& lines) {
  std::string all;
  for (const std::string& l : lines) all += l + "\n";
  return all;
}

TEST(PlanJson, ABundledPlanIsSchemaValidAndReadsBackToTheSameDocument) {
  const Json j = Json::parse(CabinetPlan());
  const std::vector<std::string> errors = Schema().Validate(j);
  EXPECT_TRUE(errors.empty()) << Joined(errors);
  ASSERT_EQ(j["steps"].size(), 8u);
  EXPECT_EQ(j["steps"][1]["action"], "move_joint");
  EXPECT_TRUE(j["steps"][1]["target"].contains("joint"));
  EXPECT_FALSE(j["steps"][0]["events"].empty());
  const planner::PlanResult back = PlanFromJson(CabinetPlan());
  // Without the wall-clock figures (not read back) the documents are the same, byte for byte.
  PlanJsonOptions no_timing;
  no_timing.include_timing = false;
  Json original = j;
  original.erase("timing");
  for (Json& s : original["steps"]) s.erase("timing");
  Json again = Json::parse(PlanToJson(back, "cabinet", no_timing));
  // Metrics are not part of what the reader keeps (the simulator needs none of them).
  for (Json* doc : {&original, &again}) {
    for (Json& s : (*doc)["steps"]) s.erase("metrics");
    doc->erase("totals");
  }
  EXPECT_EQ(original.dump(), again.dump());
}

// A goal task's plan (the bundled cabinet goal, planned: its record of the derived steps and the
// attempt) is schema-valid, and its derived steps read back to the same steps: a task with them as
// its steps writes the same document (TaskToJson), so `simulate` flies what was planned.
TEST(PlanJson, AGoalPlanRecordsItsDerivedStepsAndReadsThemBack) {
  const TaskParseResult parsed = ParseTaskFile(test::SourceDir() + "/examples/bulb_goal.json");
  ASSERT_TRUE(parsed.ok()) << FormatProblems(parsed.problems);
  const planner::PlanResult plan = planner::PlanTask(*parsed.task);
  ASSERT_EQ(plan.status, planner::PlanStatus::kSuccess) << plan.message;
  const std::string text = PlanToJson(plan, "bulb_goal");
  const Json j = Json::parse(text);
  const std::vector<std::string> errors = Schema().Validate(j);
  EXPECT_TRUE(errors.empty()) << Joined(errors);
  ASSERT_TRUE(j.contains("goal_planning"));
  EXPECT_EQ(j["goal_planning"]["attempts"].size(), 1u);
  EXPECT_EQ(j["goal_planning"]["attempts"][0]["accepted"], true);
  EXPECT_TRUE(j["timing"].contains("symbolic_s"));
  const planner::PlanResult back = PlanFromJson(text);
  ASSERT_TRUE(back.goal_planning);
  planner::Task a = *parsed.task, b = *parsed.task;
  a.goals.clear();
  b.goals.clear();
  a.steps = plan.goal_planning->steps;
  b.steps = back.goal_planning->steps;
  EXPECT_EQ(TaskToJson(a), TaskToJson(b));
  EXPECT_EQ(planner::WithDerivedSteps(*parsed.task, back).steps.size(), 3u);
  // A step task's plan has no such record.
  EXPECT_FALSE(Json::parse(CabinetPlan()).contains("goal_planning"));
}

TEST(PlanJson, TheReaderRejectsWhatTheSchemaRejects) {
  struct Case {
    std::string name;
    std::string pointer;  // where the reader's message points
    void (*mutate)(Json&);
  };
  const std::vector<Case> cases = {
      {"events an object", "/steps/0/events", [](Json& j) { j["steps"][0]["events"] = Json::object(); }},
      {"warnings an object", "/warnings", [](Json& j) { j["warnings"] = Json{{"a", 1}}; }},
      {"failed_step a string", "/failed_step", [](Json& j) { j["failed_step"] = "2"; }},
      {"failed_step negative", "/failed_step", [](Json& j) { j["failed_step"] = -1; }},
      {"failed_step fractional", "/failed_step", [](Json& j) { j["failed_step"] = 1.5; }},
      {"unknown event", "/steps/0/events/0/kind", [](Json& j) { j["steps"][0]["events"][0]["kind"] = "jump"; }},
      {"unknown status", "/status", [](Json& j) { j["status"] = "fine"; }},
      {"joints not an array", "/steps/0/joints", [](Json& j) { j["steps"][0]["joints"] = "base_x"; }},
      {"no steps", "/steps", [](Json& j) { j.erase("steps"); }},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    Json j = Json::parse(CabinetPlan());
    c.mutate(j);
    EXPECT_FALSE(Schema().Validate(j).empty()) << "the schema accepts it";
    try {
      PlanFromJson(j.dump());
      ADD_FAILURE() << "the reader accepts it";
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()).rfind(c.pointer, 0), 0u) << e.what();
    }
  }
}

}  // namespace
}  // namespace uamp::proto
