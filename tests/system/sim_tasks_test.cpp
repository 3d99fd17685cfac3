// The bundled tasks in closed loop with noise and delay on: physical success with the default seed and
// over ten seeds, tracking within 2 cm / 2° per step, and a deliberately wrong plan that the physics
// refuses.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>
#include <vector>

#include "test_util.h"
#include "uamp/planner/task_planner.h"
#include "uamp/proto/sim_json.h"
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

bool PhysicallyOk(const Planned& p, const SimulationResult& r) {
  if (p.plan.status == planner::PlanStatus::kSuccess) return r.status == SimulationStatus::kSuccess;
  // The planned prefix must succeed; the rest cannot be simulated.
  return r.status == SimulationStatus::kIncompletePlan && r.failed_step == p.plan.failed_step;
}

class BundledTask : public ::testing::TestWithParam<std::string> {};

TEST_P(BundledTask, SucceedsPhysicallyWithNoiseAndDelay) {
  const Planned& p = PlannedTask(GetParam());
  ASSERT_TRUE(p.task.simulation.noise);
  ASSERT_DOUBLE_EQ(p.task.simulation.delay_s, 0.02);
  const SimulationResult r = Simulate(p.task, p.plan);
  Report(r, GetParam() + " seed " + std::to_string(p.task.simulation.seed));
  EXPECT_TRUE(PhysicallyOk(p, r)) << SimulationStatusName(r.status) << ": " << r.message;
}

TEST_P(BundledTask, SucceedsPhysicallyForAtLeastNineOfTenSeeds) {
  const Planned& p = PlannedTask(GetParam());
  int succeeded = 0;
  for (std::uint32_t seed = 1; seed <= 10; ++seed) {
    planner::Task task = p.task;
    task.simulation.seed = seed;
    const SimulationResult r = Simulate(task, p.plan);
    const bool ok = PhysicallyOk(p, r);
    if (!ok) Report(r, GetParam() + " seed " + std::to_string(seed));
    succeeded += ok ? 1 : 0;
  }
  std::cout << GetParam() << ": " << succeeded << "/10 seeds succeeded\n";
  EXPECT_GE(succeeded, 9);
}

// Issue 7's tracking bound, 2 cm and 2° RMSE per step, over the default seed and ten more. The worst
// steps used to be the releases after operating a joint (20–22 mm: the position integrator, holding the
// hinge's or slider's load, unwound after the release); the integrators now restore their free-flight
// values at the release. Prints the worst step of each task.
TEST_P(BundledTask, TracksWithinTwoCentimetresAndTwoDegreesPerStep) {
  const Planned& p = PlannedTask(GetParam());
  double worst_position = 0.0, worst_attitude = 0.0;
  for (std::uint32_t seed = 0; seed <= 10; ++seed) {
    planner::Task task = p.task;
    task.simulation.seed = seed;
    const SimulationResult r = Simulate(task, p.plan);
    ExpectTrackingWithinBounds(r, GetParam() + " seed " + std::to_string(seed));
    for (const StepSimulation& s : r.steps) {
      worst_position = std::max(worst_position, s.tracking.position_rmse_m);
      worst_attitude = std::max(worst_attitude, s.tracking.attitude_rmse_rad);
    }
  }
  std::cout << GetParam() << ": worst step over 11 seeds: position RMSE " << 1000 * worst_position
            << " mm, attitude RMSE " << worst_attitude * 180 / M_PI << " deg\n";
}

INSTANTIATE_TEST_SUITE_P(Examples, BundledTask, ::testing::Values("cabinet", "drawer", "bulb"));

// The drawer task planned in full: the re-grasp of the handle (step 5) used to miss it by 11.7 mm
// against the 10 mm grasp tolerance — the plan leaves the drawer at 0.24 (within the step's 0.02
// tolerance of 0.25) while the physical one ended ~4 mm further out (the grasp had closed ~4 mm off
// the grasp frame), plus the hand's tracking error. The reference now follows the measured grasp frame
// and grasp offset (sim/README.md): the re-grasp and the closing must succeed, the drawer closed.
TEST(DrawerTask, SucceedsPhysicallyWithNoiseAndDelay) {
  const Planned& p = PlannedTask("drawer");
  ASSERT_EQ(p.plan.status, planner::PlanStatus::kSuccess) << p.plan.message;
  const SimulationResult r = Simulate(p.task, p.plan);
  Report(r, "drawer");
  EXPECT_TRUE(PhysicallyOk(p, r)) << SimulationStatusName(r.status) << ": " << r.message;
  ASSERT_EQ(r.steps.size(), 8u);
  EXPECT_TRUE(r.steps[5].success) << r.steps[5].message;
  EXPECT_LE(r.steps[6].error, r.steps[6].tolerance) << "drawer at " << r.steps[6].measured;
}

// The light-bulb task: a roll to inverted flight, the bulb fed straight up into its ceiling socket
// (1.5 mm / 0.02 rad place tolerance), then the roll back. It used to fail three ways
// (sim/README.md "The light-bulb task"): mid-way through each roll, on its side, the vehicle's roll
// and pitch torque can only come from tilting the generators, through the gimbal loops, and the
// library's attitude poles then oscillated at ~3 Hz and diverged (worse with the stiff arm loop the
// drawer needs) — the attitude gains are now scheduled by the thrust direction; and the bulb, ~6 mm
// off the axis, jammed on the old socket's flat rim 20 mm short of its seat — the socket now has a
// square bore that fits the screw, its contact at the seat, and a chamfered mouth, and the
// reference is carried 4 mm past the seat before the release (pressing the bulb onto the contact).
// Checked: seated (within the tolerance, on the simulated state), the roll back holds, every step
// within 2 cm / 2° RMSE. An operated object marked fixed (proto/README.md: it cannot be carried,
// but its joints can be operated) keeps its joints in the simulator: the cabinet task with "fixed":
// true on the cabinet flies as the unmarked one does.
TEST(FixedOperatedObject, KeepsItsJointsAndFlies) {
  nlohmann::json document =
      nlohmann::json::parse(test::ReadFile(test::SourceDir() + "/examples/cabinet.json"));
  for (nlohmann::json& object : document["scene"]) {
    if (object["name"] == "cabinet") object["fixed"] = true;
  }
  const proto::TaskParseResult parsed = proto::ParseTask(
      document.dump(), proto::TaskFileContext(test::SourceDir() + "/examples/cabinet.json"));
  ASSERT_TRUE(parsed.ok()) << proto::FormatProblems(parsed.problems);
  const planner::PlanResult plan = planner::PlanTask(*parsed.task);
  ASSERT_EQ(plan.status, planner::PlanStatus::kSuccess) << plan.message;
  const SimulationResult r = Simulate(*parsed.task, plan);
  Report(r, "cabinet fixed");
  EXPECT_EQ(r.status, SimulationStatus::kSuccess) << r.message;
}

TEST(BulbTask, SucceedsPhysicallyWithNoiseAndDelay) {
  const Planned& p = PlannedTask("bulb");
  ASSERT_EQ(p.plan.status, planner::PlanStatus::kSuccess) << p.plan.message;
  const SimulationResult r = Simulate(p.task, p.plan);
  Report(r, "bulb");
  EXPECT_TRUE(PhysicallyOk(p, r)) << SimulationStatusName(r.status) << ": " << r.message;
  ExpectTrackingWithinBounds(r, "bulb");
  ASSERT_EQ(r.steps.size(), 3u);
  EXPECT_TRUE(r.steps[1].success) << r.steps[1].message;
  EXPECT_LE(r.steps[1].error, r.steps[1].tolerance) << r.steps[1].message;
  EXPECT_THAT(r.steps[1].message, ::testing::HasSubstr("; seated in 'socket/socket'"));
}

// The downwash physics against the allocation: in the bulb's flip the pseudo-inverse tilts a
// generator's thrust so that another flies in its wake, and that generator measurably loses thrust;
// with the downwash physics off nothing does, and in the pick before the flip (near hover, every
// wake going down past the others) nothing is in a wake either way.
TEST(DownwashPhysics, ThePseudoInverseFlipPutsAGeneratorInAWakeWhereItLosesThrust) {
  const Planned& p = PlannedTask("bulb");
  ASSERT_EQ(p.plan.status, planner::PlanStatus::kSuccess) << p.plan.message;
  planner::Task task = p.task;
  task.simulation.allocation = "pseudo_inverse";
  task.simulation.downwash = true;
  const SimulationResult with = Simulate(task, p.plan);
  Report(with, "bulb, pseudo-inverse, downwash physics");
  ASSERT_GE(with.steps.size(), 2u);
  std::printf("flip: exposure %.3f generator s, lowest thrust factor %.3f\n",
              with.steps[1].wake_exposure_s, with.steps[1].min_wake_thrust_factor);
  EXPECT_LT(with.steps[1].min_wake_thrust_factor, 0.9);
  EXPECT_GT(with.steps[1].wake_exposure_s, 0.1);
  EXPECT_EQ(with.steps[0].wake_exposure_s, 0.0);
  EXPECT_EQ(with.steps[0].min_wake_thrust_factor, 1.0);

  task.simulation.downwash = false;
  const SimulationResult without = Simulate(task, p.plan);
  for (const StepSimulation& s : without.steps) {
    EXPECT_EQ(s.wake_exposure_s, 0.0) << s.index;
    EXPECT_EQ(s.min_wake_thrust_factor, 1.0) << s.index;
  }
}

// Simulations on several threads at once (the server's workers) give each the result it has alone:
// ODE's collision data is process-global in Debian's build (sim/src/ode_runtime.h, OdeMutex), and
// two worlds colliding at once used to crash or hang the process.
TEST(ParallelSimulation, TwoThreadsSimulatingAtOnceGetTheSerialResults) {
  const std::vector<std::string> names = {"cabinet", "drawer", "bulb", "cabinet"};
  std::vector<const Planned*> planned;
  for (const std::string& name : names) planned.push_back(&PlannedTask(name));
  proto::SimulationJsonOptions without_timing;
  without_timing.include_timing = false;
  std::vector<std::string> serial;
  for (const Planned* p : planned) {
    serial.push_back(proto::SimulationToJson(Simulate(p->task, p->plan), p->task.name, without_timing));
  }
  std::vector<std::string> parallel(names.size());
  std::vector<std::thread> threads;
  for (int t = 0; t < 2; ++t) {
    threads.emplace_back([&, t] {
      for (std::size_t i = static_cast<std::size_t>(t); i < names.size(); i += 2) {
        const Planned* p = planned[i];
        parallel[i] =
            proto::SimulationToJson(Simulate(p->task, p->plan), p->task.name, without_timing);
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  for (std::size_t i = 0; i < names.size(); ++i) {
    EXPECT_TRUE(parallel[i] == serial[i]) << names[i] << ": the parallel run's document differs";
  }
}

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
  ASSERT_EQ(t.variable_names()[base_x], "base_x");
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
