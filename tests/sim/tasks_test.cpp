// The bundled tasks in closed loop with noise and delay on: physical success with the default seed and
// over ten seeds, tracking within 2 cm / 2° per step, and a deliberately wrong plan that the physics
// refuses.

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <map>
#include <memory>

#include "test_util.h"
#include "uamp/planner/task_planner.h"
#include "uamp/proto/task.h"
#include "uamp/sim/simulate.h"

namespace uamp::sim {
namespace {

constexpr double kMaxPositionRmse = 0.02;                 // [m], per step (issue 7)
constexpr double kMaxAttitudeRmse = 2.0 * M_PI / 180.0;  // [rad], per step

struct Planned {
  planner::Task task;
  planner::PlanResult plan;
};

// Each bundled task planned once for the whole test program.
const Planned& PlannedTask(const std::string& name) {
  static std::map<std::string, std::unique_ptr<Planned>> cache;
  auto& entry = cache[name];
  if (!entry) {
    proto::TaskParseResult parsed = proto::ParseTaskFile(test::SourceDir() + "/examples/" + name + ".json");
    EXPECT_TRUE(parsed.ok());
    entry = std::make_unique<Planned>();
    entry->task = *parsed.task;
    entry->plan = planner::PlanTask(entry->task);
  }
  return *entry;
}

void ExpectTrackingWithinBounds(const SimulationResult& result, const std::string& label) {
  for (const StepSimulation& s : result.steps) {
    EXPECT_LE(s.tracking.position_rmse_m, kMaxPositionRmse)
        << label << " step " << s.index << " (" << s.action << ") position RMSE " << s.tracking.position_rmse_m;
    EXPECT_LE(s.tracking.attitude_rmse_rad, kMaxAttitudeRmse)
        << label << " step " << s.index << " (" << s.action << ") attitude RMSE "
        << s.tracking.attitude_rmse_rad;
  }
}

void Report(const SimulationResult& r, const std::string& label) {
  std::cout << label << ": " << SimulationStatusName(r.status) << " (" << r.message << "), RTF "
            << r.real_time_factor << "\n";
  for (const StepSimulation& s : r.steps) {
    std::cout << "  step " << s.index << " " << s.action << " " << (s.success ? "ok" : "FAILED")
              << " pos rmse " << 1000 * s.tracking.position_rmse_m << " mm (max "
              << 1000 * s.tracking.position_max_m << ") att rmse "
              << s.tracking.attitude_rmse_rad * 180 / M_PI << " deg (max "
              << s.tracking.attitude_max_rad * 180 / M_PI << ") arm rmse " << s.tracking.arm_rmse_rad
              << " rad, contact " << s.max_contact_force_n << " N, grasp " << s.max_grasp_force_n
              << " N: " << s.message << "\n";
  }
}

class BundledTask : public ::testing::TestWithParam<std::string> {};

TEST_P(BundledTask, SucceedsInClosedLoopWithNoiseAndDelay) {
  const Planned& p = PlannedTask(GetParam());
  ASSERT_TRUE(p.task.simulation.noise);
  ASSERT_DOUBLE_EQ(p.task.simulation.delay_s, 0.02);
  const SimulationResult r = Simulate(p.task, p.plan);
  Report(r, GetParam() + " seed " + std::to_string(p.task.simulation.seed));
  if (p.plan.status == planner::PlanStatus::kSuccess) {
    EXPECT_EQ(r.status, SimulationStatus::kSuccess) << r.message;
  } else {
    // The planned prefix must succeed; the rest cannot be simulated.
    EXPECT_EQ(r.status, SimulationStatus::kIncompletePlan) << r.message;
    EXPECT_EQ(r.failed_step, p.plan.failed_step);
  }
  ExpectTrackingWithinBounds(r, GetParam());
}

TEST_P(BundledTask, SucceedsForAtLeastNineOfTenSeeds) {
  const Planned& p = PlannedTask(GetParam());
  int succeeded = 0;
  for (std::uint32_t seed = 1; seed <= 10; ++seed) {
    planner::Task task = p.task;
    task.simulation.seed = seed;
    const SimulationResult r = Simulate(task, p.plan);
    const bool ok = r.status == SimulationStatus::kSuccess ||
                    (p.plan.status != planner::PlanStatus::kSuccess &&
                     r.status == SimulationStatus::kIncompletePlan);
    if (!ok) Report(r, GetParam() + " seed " + std::to_string(seed));
    succeeded += ok ? 1 : 0;
    ExpectTrackingWithinBounds(r, GetParam() + " seed " + std::to_string(seed));
  }
  std::cout << GetParam() << ": " << succeeded << "/10 seeds succeeded\n";
  EXPECT_GE(succeeded, 9);
}

INSTANTIATE_TEST_SUITE_P(Examples, BundledTask, ::testing::Values("cabinet", "drawer", "bulb"));

// The door-opening step with the base shifted 5 cm off the closed chain: the hand can only follow by
// dragging the door off its hinge, which the physics does not allow.
TEST(WrongPlan, DoorOpeningWithTheBaseOffTheChainFailsOrPushesHard) {
  const Planned& p = PlannedTask("cabinet");
  ASSERT_EQ(p.plan.status, planner::PlanStatus::kSuccess) << p.plan.message;
  ASSERT_EQ(p.plan.steps[1].action, "move_joint");
  const SimulationResult nominal = Simulate(p.task, p.plan);
  ASSERT_EQ(nominal.status, SimulationStatus::kSuccess) << nominal.message;

  planner::PlanResult wrong = p.plan;
  planner::StepPlan& step = wrong.steps[1];
  const planner::Trajectory& t = *step.trajectory;
  std::vector<Eigen::VectorXd> positions = t.knot_positions();
  const int base_x = 0;
  ASSERT_EQ(step.variable_names[base_x], "base_x");
  for (Eigen::VectorXd& q : positions) q[base_x] -= 0.05;
  step.trajectory = planner::Trajectory(t.knot_times(), positions, t.knot_velocities(), t.variable_names());
  const SimulationResult r = Simulate(p.task, wrong);
  Report(nominal, "nominal cabinet");
  Report(r, "cabinet, door opening 5 cm off the chain");
  ASSERT_GE(r.steps.size(), 2u);
  const double nominal_force = nominal.steps[1].max_grasp_force_n;
  const double wrong_force = r.steps[1].max_grasp_force_n;
  std::cout << "grasp force during the door opening: nominal " << nominal_force << " N, shifted "
            << wrong_force << " N\n";
  EXPECT_TRUE(!r.steps[1].success || wrong_force > 5.0 * nominal_force)
      << "the shifted plan succeeded with a grasp force of " << wrong_force << " N (nominal "
      << nominal_force << " N)";
}

}  // namespace
}  // namespace uamp::sim
