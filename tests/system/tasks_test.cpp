// End-to-end planning of the bundled tasks (examples/) and of a task on a PartNet-Mobility asset:
// success over many seeds, each step's constraints re-measured on the returned trajectory, and
// reproducibility.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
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
    EXPECT_EQ(s.trajectory->variable_names(), s.variable_names);
  }
}

struct SeedsCase {
  const char* task;
  int seeds;
  int required;
};

class BundledTask : public ::testing::TestWithParam<SeedsCase> {};

// The bar: the default seed and ≥ 19 of 20 seeds plan every step.
TEST_P(BundledTask, PlansWithTheDefaultSeedAndAcrossSeeds) {
  const SeedsCase c = GetParam();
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

// The transit of a place, or of a free object's pick, ends at a pre-pose, not at one
// configuration: once optimised to the traced configuration, its end may slide along the pose's IK
// manifold, so even a straight seed gets shorter. On the bulb's pick and place and the cabinet's
// place (their seeds are straight lines to the traced pre-pose configuration) the outcome says the
// pose-goal solve was taken and the step's optimised length is strictly below its seed's (the
// straight segments are the same in both); over seeds, every step that took it is no longer than
// its seed, and no grasp of an articulated object takes it.
TEST(BundledTask, TransitToThePrePoseSlidesAlongThePoseAndGetsShorter) {
  struct Case {
    const char* task;
    std::vector<int> slid_steps;  // with the task's own seed
  };
  int taken = 0;
  for (const Case& c : {Case{"bulb", {0, 1}}, Case{"cabinet", {4}}}) {
    Task task = LoadTask(Example(c.task));
    const std::uint32_t own_seed = task.planner.seed;
    for (std::uint32_t seed : {own_seed, own_seed + 1, own_seed + 2}) {
      task.planner.seed = seed;
      const PlanResult plan = PlanTask(task);
      const std::string label = std::string(c.task) + " seed " + std::to_string(seed);
      ASSERT_EQ(plan.status, PlanStatus::kSuccess) << label << ": " << plan.message;
      ExpectStepsKeepConstraints(plan, task, label);
      if (seed == own_seed) {
        for (int i : c.slid_steps) {
          const StepMetrics& m = plan.steps.at(i).metrics;
          EXPECT_NE(m.optimizer_outcome.find("towards the pose goal: optimized"),
                    std::string::npos)
              << label << " step " << i << ": " << m.optimizer_outcome;
          EXPECT_LT(m.path_length, m.seed_path_length)
              << label << " step " << i << ": optimised " << m.path_length << " vs seed "
              << m.seed_path_length << " (" << m.optimizer_outcome << ")";
        }
      }
      for (std::size_t i = 0; i < plan.steps.size(); ++i) {
        const StepPlan& s = plan.steps[i];
        if (s.metrics.optimizer_outcome.find("towards the pose goal: optimized") ==
            std::string::npos) {
          continue;
        }
        ++taken;
        EXPECT_TRUE(s.action == "place" || s.held_object != "cabinet")
            << label << " step " << i << " slid the grasp of an articulated object";
        EXPECT_LE(s.metrics.path_length, s.metrics.seed_path_length * (1.0 + 1e-9))
            << label << " step " << i << " (" << s.action << "): " << s.metrics.path_length
            << " vs seed " << s.metrics.seed_path_length;
      }
    }
  }
  EXPECT_GE(taken, 6);
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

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
      documents[run] = ReadFile(out);
      std::remove(out.c_str());
    }
    EXPECT_GT(documents[0].size(), 1000u);
    EXPECT_TRUE(documents[0] == documents[1]) << name << ": two runs gave different plans";
  }
}

// A PartNet-Mobility door (meshes, two missing; y-up, stood upright) opened by its knob: the chain
// inverts through the knob's joint and the hinge.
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
  for (const std::string& name : open.variable_names) door_variables += name.rfind("door/", 0) == 0;
  EXPECT_EQ(door_variables, 1) << "only the hinge moves; the knob joint is locked";
}

}  // namespace
}  // namespace uamp::planner
