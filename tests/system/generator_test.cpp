// The task generator (uamp/bench/generator.h) over seeds of every family: pure (the same seed gives
// the same document), valid documents that round-trip through the parser, layouts placed anywhere
// within ±1 km and turned, each rejected layout with its reason; and generated tasks planned and
// flown in closed loop.

#include "uamp/bench/generator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

#include "uamp/planner/ompl_seeds.h"
#include "uamp/planner/task_planner.h"
#include "uamp/proto/task.h"
#include "uamp/sim/simulate.h"

namespace uamp::planner {
namespace {

std::optional<Task> Load(const std::string& relative) {
  const proto::TaskParseResult parsed =
      proto::ParseTaskFile(std::string(UAMP_TEST_SOURCE_DIR) + "/" + relative);
  if (!parsed.ok()) {
    ADD_FAILURE() << relative << ": " << proto::FormatProblem(parsed.problems.front());
    return std::nullopt;
  }
  return *parsed.task;
}

const GeneratorTemplates& Templates() {
  static const GeneratorTemplates templates = [] {
    GeneratorTemplates t;
    t.cabinet = Load("examples/cabinet.json");
    t.drawer = Load("examples/drawer.json");
    t.partnet_door = Load("bench/generator/partnet_door.json");
    return t;
  }();
  return templates;
}

constexpr std::uint32_t kSeeds = 25;

TEST(Generator, TheSameSeedGivesTheSameTaskAndOthersDiffer) {
  for (const char* family : kGeneratedFamilies) {
    std::set<std::string> documents;
    for (std::uint32_t seed = 1; seed <= 5; ++seed) {
      const GeneratedTask a = GenerateTask(Templates(), family, seed);
      const GeneratedTask b = GenerateTask(Templates(), family, seed);
      ASSERT_TRUE(a.task && b.task) << family << " " << seed << ": " << a.error;
      const std::string text = proto::TaskToJson(*a.task);
      EXPECT_EQ(text, proto::TaskToJson(*b.task)) << family << " " << seed;
      EXPECT_EQ(a.description, b.description);
      EXPECT_EQ(a.rejections, b.rejections);
      documents.insert(text);
    }
    EXPECT_EQ(documents.size(), 5u) << family << ": two seeds gave the same task";
  }
}

TEST(Generator, EveryFamilyWritesValidDocumentsPlacedAnywhereAndTurned) {
  for (const char* family : kGeneratedFamilies) {
    double largest_offset_m = 0.0;
    std::set<int> heading_octants;
    int rejections = 0;
    for (std::uint32_t seed = 1; seed <= kSeeds; ++seed) {
      const GeneratedTask generated = GenerateTask(Templates(), family, seed);
      ASSERT_TRUE(generated.task) << family << " " << seed << ": " << generated.error;
      const Task& task = *generated.task;
      EXPECT_EQ(task.planner.seed, seed);
      EXPECT_FALSE(task.steps.empty());
      EXPECT_FALSE(generated.description.empty());
      // Each rejection names the rule: a clearance, or the planner's start check.
      for (const std::string& reason : generated.rejections) {
        EXPECT_TRUE(reason.find(" m from ") != std::string::npos ||
                    reason.rfind("the start is invalid: ", 0) == 0)
            << reason;
      }
      rejections += static_cast<int>(generated.rejections.size());
      // The document parses back to a valid task.
      const proto::TaskParseResult parsed =
          proto::ParseTask(proto::TaskToJson(task), proto::TaskContext{});
      ASSERT_TRUE(parsed.ok()) << family << " " << seed << ": "
                               << proto::FormatProblem(parsed.problems.front());
      const Eigen::Vector3d p = task.start.X_WB.translation();
      EXPECT_LE(p.head<2>().cwiseAbs().maxCoeff(), kGeneratedPlacementRange + 10.0);
      largest_offset_m = std::max(largest_offset_m, p.head<2>().norm());
      const Eigen::Matrix3d& R = task.start.X_WB.linear();
      const double heading = std::atan2(R(1, 0), R(0, 0));
      heading_octants.insert(static_cast<int>(std::floor((heading + M_PI) / (M_PI / 4))));
    }
    // Placed far from the origin and facing many ways (25 draws of uniform headings miss an
    // octant with a probability below 0.3 %; seeds are fixed, so this cannot flicker).
    EXPECT_GT(largest_offset_m, 300.0) << family;
    EXPECT_GE(heading_octants.size(), 6u) << family;
    std::cout << family << ": " << rejections << " layouts rejected over " << kSeeds << " tasks\n";
  }
}

TEST(Generator, SuiteTasksCycleThroughTheFamilies) {
  for (int k = 0; k < 12; ++k) {
    const GeneratedTask task = GenerateSuiteTask(Templates(), 7, k);
    EXPECT_EQ(task.family, kGeneratedFamilies[k % kNumGeneratedFamilies]);
    EXPECT_EQ(task.seed, 7u + static_cast<std::uint32_t>(k / kNumGeneratedFamilies));
  }
}

TEST(Generator, AnUnknownFamilyOrAMissingTemplateIsAnErrorNotAThrow) {
  EXPECT_NE(GenerateTask(Templates(), "kitchen", 1).error.find("unknown family"),
            std::string::npos);
  const GeneratorTemplates none;
  for (const char* family : kGeneratedFamilies) {
    const GeneratedTask task = GenerateTask(none, family, 1);
    EXPECT_FALSE(task.task);
    EXPECT_NE(task.error.find("template"), std::string::npos) << task.error;
  }
}

// Every generated start passes the planner's start check (a start drawn with a rotor in the
// PartNet door's frame is redrawn), and the check names what a bad start touches.
TEST(Generator, StartsPassThePlannersStartCheck) {
  for (const char* family : kGeneratedFamilies) {
    for (std::uint32_t seed = 1; seed <= 40; ++seed) {
      const GeneratedTask g = GenerateTask(Templates(), family, seed);
      ASSERT_TRUE(g.task) << family << " " << seed << ": " << g.error;
      EXPECT_EQ(StartProblem(*g.task), "") << family << " " << seed;
    }
  }
  std::optional<Task> door = Templates().partnet_door;
  ASSERT_TRUE(door);
  EXPECT_EQ(StartProblem(*door), "");
  // The start moved into the door's frame.
  door->start.X_WB.translation() = door->scene[1].X_WO.translation();
  const std::string problem = StartProblem(*door);
  EXPECT_NE(problem.find("collision"), std::string::npos) << problem;
  EXPECT_NE(problem.find("door/"), std::string::npos) << problem;
}

TEST(Generator, FailureGroupsReplaceNumbers) {
  EXPECT_EQ(FailureGroup("the end effector is 16.4 mm from -0.25 (tolerance 10 mm)"),
            "the end effector is # mm from # (tolerance # mm)");
}

// Generated tasks planned and flown: for each family, one of its first three tasks must plan and
// fly (the generator makes flyable problems; the per-family rates over 200 tasks are measured by
// `uamp bench --suite generated`, bench/RESULTS.md). The PartNet door is not among them: its
// flights fail (bench/RESULTS.md "Generated suite").
class GeneratedFlight : public ::testing::TestWithParam<const char*> {};

TEST_P(GeneratedFlight, OneOfTheFirstThreeTasksOfTheFamilyPlansAndFlies) {
  std::string failures;
  for (std::uint32_t seed = 1; seed <= 3; ++seed) {
    const GeneratedTask generated = GenerateTask(Templates(), GetParam(), seed);
    ASSERT_TRUE(generated.task) << generated.error;
    const Task& task = *generated.task;
    PlanResult plan;
    {
      const ThreadOmplSeeds seeds(task.planner.seed);
      plan = PlanTask(task);
    }
    if (plan.status != PlanStatus::kSuccess) {
      failures += "\nseed " + std::to_string(seed) + ", plan: " + plan.message;
      continue;
    }
    const sim::SimulationResult flight = sim::Simulate(task, plan);
    if (flight.status == sim::SimulationStatus::kSuccess) return;
    failures += "\nseed " + std::to_string(seed) + ", flight: " + flight.message;
  }
  ADD_FAILURE() << GetParam() << ": none of seeds 1-3 planned and flew:" << failures;
}

INSTANTIATE_TEST_SUITE_P(Families, GeneratedFlight,
                         ::testing::Values("cabinet", "drawer", "tables", "goto"));

// The PartNet door's links have no <inertial>: the simulator gives each such link group the mass of
// its collision box (sim/README.md), so the leaf does not spin up when the robot touches it (with
// 1 g it reached ~3,600 rad/s in generated PartNet tasks 3 and 4 and the simulation diverged).
// The flight itself may still fail (flyability, issue 21 item 5); the door must not diverge.
TEST(GeneratedPartnet, TheTouchedDoorDoesNotDiverge) {
  for (std::uint32_t seed : {3u, 4u}) {
    const GeneratedTask generated = GenerateTask(Templates(), "partnet", seed);
    ASSERT_TRUE(generated.task) << generated.error;
    const Task& task = *generated.task;
    PlanResult plan;
    {
      const ThreadOmplSeeds seeds(task.planner.seed);
      plan = PlanTask(task);
    }
    ASSERT_EQ(plan.status, PlanStatus::kSuccess) << plan.message;
    const sim::SimulationResult flight = sim::Simulate(task, plan);
    // (A runaway of the vehicle is also kDiverged; what must not happen is the door's own bodies
    // diverging.)
    const bool door_diverged = flight.status == sim::SimulationStatus::kDiverged &&
                               flight.message.find("'door/") != std::string::npos;
    EXPECT_FALSE(door_diverged) << "seed " << seed << ": " << flight.message;
  }
}

}  // namespace
}  // namespace uamp::planner
