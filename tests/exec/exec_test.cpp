// Closed-loop execution with monitoring and replanning on the bundled cabinet task, under the
// faults of simulation.faults: the toy moved before its pick (seeded directions and distances), the
// door pushed half-closed after its release, the grip halved as the toy is carried. Each fails
// without replanning (the plain simulation of the fixed plan, and the execution with replanning
// off) and completes with it, the replans recorded; a fault that makes the task impossible ends in
// a clear failure within the bounds; the same inputs give the same execution document.

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>

#include "proto/json_schema.h"
#include "uamp/exec/execute.h"
#include "uamp/planner/ompl_seeds.h"
#include "uamp/planner/task_planner.h"
#include "uamp/proto/exec_json.h"
#include "uamp/proto/sim_json.h"
#include "uamp/proto/task.h"
#include "uamp/sim/simulate.h"

namespace uamp {
namespace {

using json = nlohmann::json;

std::string CabinetPath(const std::string& name = "cabinet") {
  return std::string(UAMP_TEST_SOURCE_DIR) + "/examples/" + name + ".json";
}

json CabinetJson(const std::string& name = "cabinet") {
  std::ifstream file(CabinetPath(name));
  std::stringstream text;
  text << file.rdbuf();
  return json::parse(text.str());
}

// The cabinet task (examples/<name>.json: "cabinet", or "cabinet_goal" with goals) with `faults`
// in its simulation options.
planner::Task CabinetWith(const json& faults, const std::string& name = "cabinet") {
  json document = CabinetJson(name);
  document["simulation"]["faults"] = faults;
  const proto::TaskParseResult parsed =
      proto::ParseTask(document.dump(), proto::TaskFileContext(CabinetPath(name)));
  EXPECT_TRUE(parsed.ok()) << (parsed.problems.empty() ? ""
                                                       : proto::FormatProblem(parsed.problems[0]));
  return *parsed.task;
}

exec::ExecutionResult ExecuteTask(const planner::Task& task, int max_replans) {
  const planner::ThreadOmplSeeds seeds(task.planner.seed);
  exec::ExecutionOptions options;
  options.max_replans_per_step = max_replans;
  options.replan_budget_s = 60.0;
  return exec::Execute(task, options);
}

// The plain simulation of the fixed plan (what plan-and-simulate does).
sim::SimulationResult FixedPlan(const planner::Task& task) {
  const planner::ThreadOmplSeeds seeds(task.planner.seed);
  const planner::PlanResult plan = planner::PlanTask(task);
  EXPECT_EQ(plan.status, planner::PlanStatus::kSuccess) << plan.message;
  return sim::Simulate(task, plan);
}

std::string Describe(const exec::ExecutionResult& r) {
  std::string text = std::string(exec::ExecutionStatusName(r.status)) + ": " + r.message + "\n";
  for (const exec::Attempt& a : r.attempts) {
    text += "  attempt " + std::to_string(a.flown) + " step " + std::to_string(a.task_step) + " " +
            a.action + (a.success ? " ok" : " FAILED") + " [" + std::to_string(a.start_s) + ", " +
            std::to_string(a.end_s) + "] " + a.outcome +
            (a.cut_short ? " cut short: " + a.monitor : "") + " " + a.message + "\n";
  }
  for (const exec::Replan& p : r.replans) {
    text += "  replan " + std::to_string(p.index) + " " + p.trigger + " -> " + p.status + " " +
            p.message + "\n";
  }
  return text;
}

// Every task step ends done: its last attempt succeeded; no restart.
void ExpectCompletedWithReplans(const exec::ExecutionResult& r) {
  ASSERT_EQ(r.status, exec::ExecutionStatus::kSuccess) << Describe(r);
  EXPECT_GE(r.replans.size(), 1u) << Describe(r);
  for (const exec::Replan& p : r.replans) EXPECT_EQ(p.status, "success") << Describe(r);
  EXPECT_EQ(r.task_restarts, 0);
  std::map<int, bool> done;
  for (const exec::Attempt& a : r.attempts) done[a.task_step] = a.success;
  for (int k = 0; k < 8; ++k) EXPECT_TRUE(done[k]) << "task step " << k << "\n" << Describe(r);
  // The flight continued: attempts are back to back in simulated time, never from t = 0 again.
  for (std::size_t i = 1; i < r.attempts.size(); ++i) {
    EXPECT_GE(r.attempts[i].start_s, r.attempts[i - 1].start_s) << Describe(r);
  }
}

json ToyMovedFaults(std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), distance(0.05, 0.10);
  const double a = angle(rng), d = distance(rng);
  return json::array({{{"type", "object_pose_offset"},
                       {"before_step", 3},
                       {"object", "toy"},
                       {"translation_m", {d * std::cos(a), d * std::sin(a), 0.0}}}});
}

// A fault that sets `object`'s joint `joint` to `value` as task step 3 (the toy's pick) starts.
json JointPushedBeforeStep3(const std::string& object, const std::string& joint, double value) {
  return json::array({{{"type", "object_joint_value"},
                       {"before_step", 3},
                       {"object", object},
                       {"joint", joint},
                       {"value", value}}});
}

class ToyMoved : public ::testing::TestWithParam<std::uint32_t> {};

TEST_P(ToyMoved, FailsWithoutReplanningCompletesWithIt) {
  const planner::Task task = CabinetWith(ToyMovedFaults(GetParam()));
  const sim::SimulationResult fixed = FixedPlan(task);
  EXPECT_NE(fixed.status, sim::SimulationStatus::kSuccess) << fixed.message;
  ASSERT_EQ(fixed.faults.size(), 1u);
  EXPECT_TRUE(fixed.faults[0].applied) << fixed.faults[0].message;
  const exec::ExecutionResult off = ExecuteTask(task, 0);
  EXPECT_EQ(off.status, exec::ExecutionStatus::kFailed) << Describe(off);
  EXPECT_NE(off.message.find("replanning is off"), std::string::npos) << off.message;
  const exec::ExecutionResult on = ExecuteTask(task, 3);
  ExpectCompletedWithReplans(on);
  // The replan started from the toy where it is: the first replan is of the pick (step 3).
  EXPECT_EQ(on.replans[0].task_step, 3) << Describe(on);
}

INSTANTIATE_TEST_SUITE_P(Seeds, ToyMoved, ::testing::Values(1u, 2u, 3u));

TEST(Execute, DoorPushedHalfClosedAfterTheRelease) {
  const planner::Task task = CabinetWith(JointPushedBeforeStep3("cabinet", "door_hinge", 0.8));
  const sim::SimulationResult fixed = FixedPlan(task);
  EXPECT_NE(fixed.status, sim::SimulationStatus::kSuccess) << fixed.message;
  EXPECT_EQ(ExecuteTask(task, 0).status, exec::ExecutionStatus::kFailed);
  const exec::ExecutionResult on = ExecuteTask(task, 3);
  ExpectCompletedWithReplans(on);
  // The door's opening is made again: the replan has recovery steps (grasp, open, release).
  EXPECT_GE(on.replans[0].recovery_steps, 3) << Describe(on);
  // The flight waits for the first replanned step only (the rest is planned while it flies).
  for (const exec::Replan& p : on.replans) {
    EXPECT_EQ(p.mode, "steps");
    EXPECT_GT(p.latency_s, 0.0);
    EXPECT_LE(p.latency_s, p.planning_time_s + 1e-9) << Describe(on);
  }
  // The documents follow their schemas.
  const std::string schemas = std::string(UAMP_TEST_SOURCE_DIR) + "/proto/schema/";
  EXPECT_EQ(test::JsonSchema::FromFile(schemas + "exec.schema.json")
                .Validate(nlohmann::ordered_json::parse(proto::ExecutionToJson(on, task.name))),
            std::vector<std::string>{});
  proto::SimulationJsonOptions sim_options;
  sim_options.include_timeseries = false;
  EXPECT_EQ(test::JsonSchema::FromFile(schemas + "sim.schema.json")
                .Validate(nlohmann::ordered_json::parse(
                    proto::SimulationToJson(on.simulation, task.name, sim_options))),
            std::vector<std::string>{});
}

TEST(Execute, GripHalvedDuringACarry) {
  const planner::Task task = CabinetWith(json::array(
      {{{"type", "grip_force"}, {"before_step", 3}, {"scale", 0.5}, {"duration_s", 20}}}));
  const sim::SimulationResult fixed = FixedPlan(task);
  EXPECT_NE(fixed.status, sim::SimulationStatus::kSuccess) << fixed.message;
  const exec::ExecutionResult off = ExecuteTask(task, 0);
  EXPECT_EQ(off.status, exec::ExecutionStatus::kFailed) << Describe(off);
  const exec::ExecutionResult on = ExecuteTask(task, 3);
  ExpectCompletedWithReplans(on);
  bool slipped = false;
  for (const exec::Attempt& a : on.attempts)
    slipped = slipped || a.monitor.find("slipped") != std::string::npos;
  EXPECT_TRUE(slipped) << Describe(on);
}

// The toy moved below the floor: no pick can reach it. The execution ends failed after its
// bounded replans, saying why; it does not hang (the test's timeout would catch that).
TEST(Execute, ImpossibleFaultFailsClearlyWithinTheBudget) {
  const planner::Task task = CabinetWith(json::array({{{"type", "object_pose_offset"},
                                                       {"before_step", 3},
                                                       {"object", "toy"},
                                                       {"translation_m", {0.0, 0.0, -1.2}}}}));
  const exec::ExecutionResult r = ExecuteTask(task, 2);
  EXPECT_EQ(r.status, exec::ExecutionStatus::kFailed) << Describe(r);
  EXPECT_NE(r.message.find("could not be recovered"), std::string::npos) << r.message;
  ASSERT_GE(r.replans.size(), 1u);
  EXPECT_LE(r.replans.size(), 3u) << Describe(r);
  EXPECT_NE(r.replans.back().status, "success") << Describe(r);
  EXPECT_EQ(r.task_restarts, 0);
}

class SameInputs : public ::testing::TestWithParam<std::string> {};

// The same inputs give the same document, for a task with steps and one with goals.
TEST_P(SameInputs, GiveTheSameDocument) {
  const planner::Task task = CabinetWith(ToyMovedFaults(7), GetParam());
  proto::ExecJsonOptions options;
  options.include_timing = false;
  const exec::ExecutionResult first = ExecuteTask(task, 3);
  ASSERT_FALSE(first.replans.empty()) << Describe(first);
  const std::string a = proto::ExecutionToJson(first, task.name, options);
  const std::string b = proto::ExecutionToJson(ExecuteTask(task, 3), task.name, options);
  EXPECT_EQ(a, b);
}

INSTANTIATE_TEST_SUITE_P(Tasks, SameInputs, ::testing::Values("cabinet", "cabinet_goal"));

// The measured end of the execution meets the cabinet goal's facts: the toy inside the shelf
// (within its floor's footprint, resting on it) and the door shut.
void ExpectCabinetGoalMet(const exec::ExecutionResult& r) {
  ASSERT_FALSE(r.attempts.empty());
  const sim::WorldObservation& world = r.attempts.back().world;
  bool toy = false, door = false;
  for (std::size_t i = 0; i < world.object_names.size(); ++i) {
    if (world.object_names[i] != "toy") continue;
    toy = true;
    const Eigen::Vector3d p = world.X_WO[i].translation();
    EXPECT_NEAR(p.x(), 0.9, 0.12) << Describe(r);
    EXPECT_NEAR(p.y(), 0.0, 0.15) << Describe(r);
    EXPECT_NEAR(p.z(), 0.55, 0.05) << Describe(r);
  }
  for (std::size_t j = 0; j < world.object_joint_names.size(); ++j) {
    if (world.object_joint_names[j] != "cabinet/door_hinge") continue;
    door = true;
    EXPECT_NEAR(world.object_joint_values[static_cast<int>(j)], 0.0, 0.1) << Describe(r);
  }
  EXPECT_TRUE(toy && door);
}

// A task with goals is replanned from its goals: the symbolic plan is searched again from what
// holds in the measured world. The door pushed half shut before the toy's pick: the new steps open
// it again, put the toy in, close it.
TEST(ExecuteGoals, DoorPushedIsReopenedFromTheGoals) {
  const planner::Task task = CabinetWith(JointPushedBeforeStep3("cabinet", "door_hinge", 0.5),
                                         "cabinet_goal");
  ASSERT_FALSE(task.goals.empty());
  EXPECT_EQ(ExecuteTask(task, 0).status, exec::ExecutionStatus::kFailed);
  const exec::ExecutionResult on = ExecuteTask(task, 3);
  ASSERT_EQ(on.status, exec::ExecutionStatus::kSuccess) << Describe(on);
  ASSERT_GE(on.replans.size(), 1u);
  const exec::Replan& first = on.replans[0];
  EXPECT_EQ(first.mode, "goals");
  EXPECT_EQ(first.status, "success") << Describe(on);
  ASSERT_GE(first.steps.size(), 3u) << Describe(on);
  EXPECT_EQ(first.steps[0], "pick(cabinet/door_handle)") << Describe(on);
  EXPECT_EQ(first.steps[1], "move_joint(cabinet/door_hinge)") << Describe(on);
  // Derived steps are numbered after the first plan's 8.
  EXPECT_EQ(first.task_steps[0], 8);
  EXPECT_LE(first.latency_s, first.planning_time_s + 1e-9);
  EXPECT_EQ(on.task_restarts, 0);
  ExpectCabinetGoalMet(on);
  const std::string schemas = std::string(UAMP_TEST_SOURCE_DIR) + "/proto/schema/";
  EXPECT_EQ(test::JsonSchema::FromFile(schemas + "exec.schema.json")
                .Validate(nlohmann::ordered_json::parse(proto::ExecutionToJson(on, task.name))),
            std::vector<std::string>{});
}

// The toy moved 8 cm before its pick, in a task with goals: the goals replanned from where the toy
// is now (still on the table) pick it there.
TEST(ExecuteGoals, ToyMovedIsPickedWhereItIs) {
  const planner::Task task = CabinetWith(json::array({{{"type", "object_pose_offset"},
                                                       {"before_step", 3},
                                                       {"object", "toy"},
                                                       {"translation_m", {-0.05, 0.06, 0.0}}}}),
                                         "cabinet_goal");
  const exec::ExecutionResult on = ExecuteTask(task, 3);
  ASSERT_EQ(on.status, exec::ExecutionStatus::kSuccess) << Describe(on);
  ASSERT_GE(on.replans.size(), 1u);
  EXPECT_EQ(on.replans[0].mode, "goals");
  ASSERT_FALSE(on.replans[0].steps.empty());
  EXPECT_EQ(on.replans[0].steps[0], "pick(toy)") << Describe(on);
  ExpectCabinetGoalMet(on);
}

// The drawer task (steps) with its toy moved 7 cm before the pick: the pick is replanned where
// the toy is; closing the drawer with the toy inside is not taken for the toy moving.
TEST(ExecuteDrawer, ToyMovedBeforeItsPick) {
  const planner::Task task = CabinetWith(json::array({{{"type", "object_pose_offset"},
                                                       {"before_step", 3},
                                                       {"object", "toy"},
                                                       {"translation_m", {0.05, -0.05, 0.0}}}}),
                                         "drawer");
  EXPECT_EQ(ExecuteTask(task, 0).status, exec::ExecutionStatus::kFailed);
  const exec::ExecutionResult on = ExecuteTask(task, 3);
  ExpectCompletedWithReplans(on);
  EXPECT_EQ(on.replans[0].task_step, 3) << Describe(on);
}

// The drawer goal with the drawer pushed back to 0.12 m while the toy is picked: the goals planned
// from the hand holding the toy put it down, open the drawer again, and finish.
TEST(ExecuteDrawer, DrawerPushedWhileTheToyIsHeldIsReopenedFromTheGoals) {
  const planner::Task task = CabinetWith(JointPushedBeforeStep3("chest", "drawer_slider", 0.12),
                                         "drawer_goal");
  EXPECT_EQ(ExecuteTask(task, 0).status, exec::ExecutionStatus::kFailed);
  const exec::ExecutionResult on = ExecuteTask(task, 3);
  ASSERT_EQ(on.status, exec::ExecutionStatus::kSuccess) << Describe(on);
  ASSERT_GE(on.replans.size(), 1u);
  EXPECT_EQ(on.replans[0].mode, "goals");
  const sim::WorldObservation& world = on.attempts.back().world;
  for (std::size_t j = 0; j < world.object_joint_names.size(); ++j) {
    if (world.object_joint_names[j] == "chest/drawer_slider") {
      EXPECT_NEAR(world.object_joint_values[static_cast<int>(j)], 0.0, 0.02) << Describe(on);
    }
  }
  EXPECT_TRUE(world.held_object.empty()) << Describe(on);
}

TEST(Execute, OptionsOutOfRangeAreRefused) {
  exec::ExecutionOptions options;
  options.max_replans_per_step = -1;
  EXPECT_THROW(exec::ValidateExecutionOptions(options), std::invalid_argument);
  options.max_replans_per_step = 1;
  options.replan_budget_s = 0.0;
  EXPECT_THROW(exec::ValidateExecutionOptions(options), std::invalid_argument);
}

// Bad fault values: each a problem at its JSON Pointer.
TEST(Faults, BadValuesArePointedAt) {
  struct Case {
    json faults;
    std::string pointer;
  };
  const std::vector<Case> cases = {
      {json::object(), "/simulation/faults"},
      {json::array({{{"type", "earthquake"}, {"at_s", 1}}}), "/simulation/faults/0/type"},
      {json::array({{{"type", "grip_force"}, {"scale", 0.5}}}), "/simulation/faults/0"},
      {json::array({{{"type", "grip_force"}, {"scale", 1.5}, {"at_s", 1}}}),
       "/simulation/faults/0/scale"},
      {json::array({{{"type", "object_pose_offset"}, {"object", "unicorn"}, {"at_s", 1}}}),
       "/simulation/faults/0/object"},
      {json::array({{{"type", "object_pose_offset"}, {"object", "cabinet"}, {"at_s", 1}}}),
       "/simulation/faults/0/object"},
      {json::array({{{"type", "object_joint_value"},
                     {"object", "cabinet"},
                     {"joint", "door_hinge"},
                     {"value", 9.0},
                     {"before_step", 3}}}),
       "/simulation/faults/0/value"},
      {json::array({{{"type", "object_joint_value"},
                     {"object", "cabinet"},
                     {"joint", "lid"},
                     {"value", 0.1},
                     {"before_step", 3}}}),
       "/simulation/faults/0/joint"},
      {json::array({{{"type", "wind_gust"}, {"amplitude_m_s", 3}, {"before_step", 99}}}),
       "/simulation/faults/0/before_step"},
      {json::array(
           {{{"type", "wind_gust"}, {"amplitude_m_s", 3}, {"at_s", 1}, {"direction", {0, 0, 0}}}}),
       "/simulation/faults/0/direction"},
      {json::array({{{"type", "object_mass"}, {"object", "toy"}, {"scale", 0.0}, {"at_s", 1}}}),
       "/simulation/faults/0/scale"},
      {json::array({{{"type", "joint_friction"},
                     {"object", "cabinet"},
                     {"joint", "door_hinge"},
                     {"friction_scale", -1},
                     {"at_s", 1}}}),
       "/simulation/faults/0/friction_scale"},
      {json::array({{{"type", "grip_force"}, {"scale", 0.5}, {"at_s", 1}, {"colour", "red"}}}),
       "/simulation/faults/0/colour"},
  };
  for (const Case& c : cases) {
    json document = CabinetJson();
    document["simulation"]["faults"] = c.faults;
    const proto::TaskParseResult parsed =
        proto::ParseTask(document.dump(), proto::TaskFileContext(CabinetPath()));
    ASSERT_FALSE(parsed.ok()) << c.faults.dump();
    bool found = false;
    for (const proto::Problem& p : parsed.problems) found = found || p.pointer == c.pointer;
    EXPECT_TRUE(found) << c.faults.dump() << " -> " << proto::FormatProblem(parsed.problems[0]);
  }
}

// Every fault type parses, is written back by TaskToJson and acts in the simulation.
TEST(Faults, EveryTypeActs) {
  const planner::Task task = CabinetWith(json::array({
      {{"type", "object_pose_offset"},
       {"at_s", 0.5},
       {"object", "toy"},
       {"translation_m", {0.02, 0, 0}},
       {"yaw_rad", 0.3}},
      {{"type", "object_joint_value"},
       {"at_s", 0.6},
       {"object", "cabinet"},
       {"joint", "door_hinge"},
       {"value", 0.2}},
      {{"type", "joint_friction"},
       {"at_s", 0.7},
       {"object", "cabinet"},
       {"joint", "door_hinge"},
       {"friction_scale", 3},
       {"damping_scale", 2}},
      {{"type", "grip_force"}, {"at_s", 0.8}, {"scale", 0.9}, {"duration_s", 0.5}},
      {{"type", "wind_gust"},
       {"at_s", 0.9},
       {"amplitude_m_s", 2},
       {"duration_s", 0.5},
       {"direction", {0, 1, 0}}},
      {{"type", "object_mass"}, {"at_s", 1.0}, {"object", "toy"}, {"scale", 2}},
  }));
  ASSERT_EQ(task.simulation.faults.size(), 6u);
  const proto::TaskParseResult again =
      proto::ParseTask(proto::TaskToJson(task), proto::TaskFileContext(CabinetPath()));
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again.task->simulation.faults.size(), 6u);
  planner::PlanResult plan;
  {
    const planner::ThreadOmplSeeds seeds(task.planner.seed);
    planner::Task first = task;
    first.steps.resize(1);
    plan = planner::PlanTask(first);
    ASSERT_EQ(plan.status, planner::PlanStatus::kSuccess) << plan.message;
    planner::Task flown = first;
    const sim::SimulationResult result = sim::Simulate(flown, plan);
    ASSERT_EQ(result.faults.size(), 6u) << result.message;
    for (const sim::AppliedFault& f : result.faults)
      EXPECT_TRUE(f.applied) << f.type << ": " << f.message;
    // The toy was moved and turned; the door set to 0.2 rad (then resting, with its friction).
    const int door =
        static_cast<int>(std::find(result.timeseries.columns.begin(),
                                   result.timeseries.columns.end(), "cabinet/door_hinge") -
                         result.timeseries.columns.begin());
    ASSERT_LT(door, static_cast<int>(result.timeseries.columns.size()));
    const int row = static_cast<int>(0.65 * result.timeseries.rate_hz) + 1;
    EXPECT_NEAR(result.timeseries.at(row, door), 0.2, 0.02);
  }
}

}  // namespace
}  // namespace uamp
