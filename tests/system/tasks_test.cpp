// End-to-end planning of the bundled tasks (examples/) and of a task on a PartNet-Mobility asset:
// success over many seeds, each step's constraints re-measured on the returned trajectory, and
// reproducibility.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

#include "test_util.h"
#include "uamp/planner/task_planner.h"
#include "uamp/proto/plan.h"
#include "uamp/proto/task.h"

namespace uamp::planner {
namespace {

Task LoadTask(const std::string& path) {
  const proto::TaskParseResult parsed = proto::ParseTaskFile(path);
  EXPECT_TRUE(parsed.ok()) << proto::FormatProblems(parsed.problems);
  return *parsed.task;
}

std::string Example(const std::string& name) {
  return std::string(UAMP_TEST_SOURCE_DIR) + "/examples/" + name + ".json";
}

// Every step of a successful plan keeps its constraints, measured by the planner's own metrics of
// the returned trajectory: closed chain within 1e-4 (m or rad, the optimisation issue's bar), the
// goal within the largest of the default pose and joint tolerances, clearance at least the task's
// safety distance.
// `hull_distances`: the scene has concave meshes, whose signed distances come from the convex hulls
// of their pieces and can be negative next to a hollow that the exact (mesh) collision check,
// which the planner's validity uses, finds free; min clearance is then not a validity measure.
void ExpectStepsKeepConstraints(const PlanResult& plan, const Task& task, const std::string& label,
                                bool hull_distances = false) {
  for (std::size_t i = 0; i < plan.steps.size(); ++i) {
    const StepPlan& s = plan.steps[i];
    SCOPED_TRACE(label + " step " + std::to_string(i) + " (" + s.action + ")");
    ASSERT_EQ(s.status, PlanStatus::kSuccess) << s.message;
    ASSERT_TRUE(s.trajectory.has_value());
    EXPECT_LE(s.metrics.max_chain_error, 1e-4);
    EXPECT_LE(s.metrics.goal_error,
              std::max({kDefaultPositionTolerance, kDefaultOrientationTolerance,
                        kDefaultJointTolerance}));
    if (!hull_distances) {
      EXPECT_GE(s.metrics.min_clearance_m, task.planner.safety_distance);
    }
    EXPECT_EQ(static_cast<int>(s.trajectory->variable_names().size()), s.trajectory->num_variables());
  }
}

struct SeedsCase {
  const char* task;
  int seeds;
  int required;
};

// The task's name, so that CTest's test name does not carry the bytes of the struct (a pointer).
void PrintTo(const SeedsCase& c, std::ostream* out) { *out << c.task; }

// Seeds of the sweep in a sanitizer build. Its plans are the normal build's (the planner's budgets
// are counted in work), so the success rate over 20 seeds is measured by the normal build; at
// 35-50x the cost (the drawer's sweep alone took 996 s under ASan), the sanitizer build plans
// seeds 1..3 through the same code and keeps the same slack in failures.
constexpr int kSanitizerBuildSeeds = 3;

class BundledTask : public ::testing::TestWithParam<SeedsCase> {};

// The issue's bar: the default seed and ≥ 19 of 20 seeds plan every step.
TEST_P(BundledTask, PlansWithTheDefaultSeedAndAcrossSeeds) {
  SeedsCase c = GetParam();
  if (test::kSanitizerBuild) {
    c.required = kSanitizerBuildSeeds - (c.seeds - c.required);
    c.seeds = kSanitizerBuildSeeds;
  }
  Task task = LoadTask(Example(c.task));
  {
    const PlanResult plan = PlanTask(task);
    ASSERT_EQ(plan.status, PlanStatus::kSuccess) << plan.message;
    ExpectStepsKeepConstraints(plan, task, std::string(c.task) + " default seed");
  }
  int successes = 0;
  std::string failures;
  double planning_s = 0.0;
  for (int seed = 1; seed <= c.seeds; ++seed) {
    task.planner.seed = static_cast<std::uint32_t>(seed);
    const PlanResult plan = PlanTask(task);
    planning_s += plan.planning_time_s;
    if (plan.status == PlanStatus::kSuccess) {
      ++successes;
      ExpectStepsKeepConstraints(plan, task, std::string(c.task) + " seed " + std::to_string(seed));
    } else {
      failures += "\n  seed " + std::to_string(seed) + ": " + plan.message;
    }
  }
  std::printf("%s: %d/%d seeds planned, mean planning time %.3f s%s\n", c.task, successes, c.seeds,
              planning_s / c.seeds, failures.c_str());
  EXPECT_GE(successes, c.required) << failures;
}

INSTANTIATE_TEST_SUITE_P(Seeds, BundledTask,
                         ::testing::Values(SeedsCase{"cabinet", 20, 19}, SeedsCase{"drawer", 20, 19},
                                           SeedsCase{"bulb", 20, 19}),
                         [](const auto& param_info) { return std::string(param_info.param.task); });

// Same seed + same input = identical plan document (timing left out), from two runs of `uamp plan`
// (OMPL's random numbers are process-global: a fresh process per plan, as the CLI is used).
TEST(BundledTask, SameSeedGivesTheSamePlanDocument) {
  const std::string dir = ::testing::TempDir();
  for (const char* name : {"cabinet", "bulb"}) {
    std::string documents[2];
    for (int run = 0; run < 2; ++run) {
      const std::string out = dir + "/" + name + "_plan_" + std::to_string(run) + ".json";
      const std::string command = std::string(UAMP_EXECUTABLE) + " plan --no-timing " +
                                  Example(name) + " -o " + out + " > /dev/null";
      ASSERT_EQ(std::system(command.c_str()), 0) << command;
      documents[run] = test::ReadFile(out);
      std::remove(out.c_str());
    }
    EXPECT_GT(documents[0].size(), 1000u);
    EXPECT_TRUE(documents[0] == documents[1]) << name << ": two runs gave different plans";
  }
}

// A PartNet-Mobility door (meshes, two missing; y-up, stood upright) opened by its knob: the chain
// inverts through the knob's joint and the hinge.
// The optimisation stage is off in this task: near the door's many convex pieces an NLopt
// evaluation costs ~0.3 s (213 in 60 s, against ~1 ms in the bundled scenes), so the evaluation
// budget would take minutes and the stage's 60 s wall-clock cap ends it as a timeout.
TEST(PartNetDoor, OpensByItsKnob) {
  const std::string path = std::string(UAMP_TEST_SOURCE_DIR) + "/tests/system/partnet_door.json";
  const proto::TaskParseResult parsed = proto::ParseTaskFile(path);
  ASSERT_TRUE(parsed.ok()) << proto::FormatProblems(parsed.problems);
  bool warned = false;
  for (const proto::Problem& w : parsed.warnings) {
    warned = warned || w.message.find("new-1.obj") != std::string::npos;
  }
  EXPECT_TRUE(warned) << "the missing mesh textured_objs/new-1.obj is not warned about";
  const PlanResult plan = PlanTask(*parsed.task);
  ASSERT_EQ(plan.status, PlanStatus::kSuccess) << plan.message;
  ExpectStepsKeepConstraints(plan, *parsed.task, "partnet door", /*hull_distances=*/true);
  bool plan_warns = false;
  for (const std::string& w : plan.warnings) plan_warns = plan_warns || w.find("new-1.obj") != std::string::npos;
  EXPECT_TRUE(plan_warns) << "the plan result does not repeat the missing-mesh warning";
  const StepPlan& open = plan.steps.at(1);
  EXPECT_EQ(open.target_joint, "door/joint_1");
  // Both joints between the knob and the door's base are chain variables, inverted.
  int door_variables = 0;
  for (const std::string& name : open.trajectory->variable_names()) door_variables += name.rfind("door/", 0) == 0;
  EXPECT_EQ(door_variables, 1) << "only the hinge moves; the knob joint is locked";
}

// A mesh obstacle is planned at its task's scale. The wedge of tests/proto/data/wedge.stl is a
// tetrahedron of 0.1 m legs; at scale 10 its slanted face (x + y + z = 1 m in the wedge's frame)
// passes through the goal's base position, at scale 1 the wedge is 0.5 m from it.
TEST(MeshObstacle, IsPlannedAtItsScale) {
  const auto plan_with_scale = [](double scale) {
    const std::string mesh = std::string(UAMP_TEST_SOURCE_DIR) + "/tests/proto/data/wedge.stl";
    const std::string text = R"({
      "format": "uamp.task/1", "name": "wedge",
      "start": {"base": {"xyz": [-0.6, 0, 1.0]}},
      "scene": [{"name": "wedge", "mesh": {"file": ")" + mesh + R"(", "scale": [)" +
                             std::to_string(scale) + "," + std::to_string(scale) + "," +
                             std::to_string(scale) + R"(]},
                 "pose": {"xyz": [0.5, -0.3, 0.6]}}],
      "steps": [{"action": "goto", "base": {"xyz": [0.8, 0.0, 1.0]}}],
      "planner": {"waypoints": 12, "seed": 3, "optimizer": "none"}
    })";
    const std::string path = ::testing::TempDir() + "/mesh_obstacle_" + std::to_string(scale) + ".json";
    std::ofstream(path) << text;
    const Task task = LoadTask(path);
    std::remove(path.c_str());
    EXPECT_EQ(task.scene.at(0).mesh_scale, Eigen::Vector3d::Constant(scale));
    return PlanTask(task);
  };
  const PlanResult small = plan_with_scale(1.0);
  EXPECT_EQ(small.status, PlanStatus::kSuccess) << small.message;
  const PlanResult large = plan_with_scale(10.0);
  EXPECT_NE(large.status, PlanStatus::kSuccess);
  EXPECT_NE(large.message.find("wedge"), std::string::npos) << large.message;
}

}  // namespace
}  // namespace uamp::planner
