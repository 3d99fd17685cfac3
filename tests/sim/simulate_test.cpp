// The closed loop on hand-made plans: hover with the arm moving, determinism and seeds, divergence as a
// result, plans that do not fit the task.

#include "uamp/sim/simulate.h"

#include <gtest/gtest.h>

#include <cmath>

#include "sim_test_util.h"
#include "uamp/model/trajectory.h"
#include "uamp/model/vkc.h"

namespace uamp::sim {
namespace {

const std::vector<std::string> kVariables = {"base_x", "base_y",     "base_z", "base_roll",
                                             "base_pitch", "base_yaw", "arm_1",  "arm_2",
                                             "arm_3",  "gripper"};

// A goto step through `waypoints` (kVariables order), time-parameterised with moderate limits.
planner::StepPlan GotoStep(const std::vector<Eigen::VectorXd>& waypoints) {
  planner::TimingLimits limits;
  limits.max_velocity = Eigen::VectorXd::Constant(10, 0.5);
  limits.max_acceleration = Eigen::VectorXd::Constant(10, 1.0);
  limits.max_velocity.segment(6, 3).setConstant(1.5);
  limits.max_acceleration.segment(6, 3).setConstant(3.0);
  limits.variable_names = kVariables;
  planner::StepPlan step;
  step.action = "goto";
  step.status = planner::PlanStatus::kSuccess;
  step.trajectory = planner::TimeParameterize(waypoints, limits);
  return step;
}

Eigen::VectorXd Configuration(const Eigen::Vector3d& p, const Eigen::Vector3d& arm, double yaw = 0.0) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(10);
  x.head<3>() = p;
  x[5] = yaw;
  x.segment<3>(6) = arm;
  x[9] = 0.0175;
  return x;
}

// A task with one goto step ending at `end` (so the goto check has its tolerance) and its plan.
std::pair<planner::Task, planner::PlanResult> HoverWithArmMoving() {
  const Eigen::Vector3d p(0.0, 0.0, 1.2);
  planner::Task task = test::RobotOverFloorTask(p);
  planner::GotoStep go;
  go.X_WB = task.start.X_WB;
  task.steps.push_back(go);
  planner::PlanResult plan;
  plan.steps.push_back(GotoStep({Configuration(p, Eigen::Vector3d::Zero()),
                                 Configuration(p, Eigen::Vector3d(0.9, -1.2, 0.8)),
                                 Configuration(p, Eigen::Vector3d(-0.9, 1.0, -0.6)),
                                 Configuration(p, Eigen::Vector3d(0.6, 0.4, 0.0)),
                                 Configuration(p, Eigen::Vector3d::Zero())}));
  plan.duration_s = plan.steps[0].trajectory->duration();
  task.simulation.duration_margin_s = 1.0;
  return {task, plan};
}

TEST(Simulate, HoverHoldsPositionWhileTheArmMoves) {
  auto [task, plan] = HoverWithArmMoving();
  const SimulationResult result = Simulate(task, plan);
  ASSERT_EQ(result.status, SimulationStatus::kSuccess) << result.message;
  ASSERT_EQ(result.steps.size(), 1u);
  const TrackingErrors& t = result.steps[0].tracking;
  // The arm (0.15 kg at up to 0.3 m) swings through ±1.2 rad: its reaction must not move the base by more
  // than a centimetre.
  EXPECT_LT(t.position_rmse_m, 0.005) << "position RMSE " << t.position_rmse_m;
  EXPECT_LT(t.position_max_m, 0.015) << "position max " << t.position_max_m;
  EXPECT_LT(t.attitude_rmse_rad, 1.0 * M_PI / 180.0) << "attitude RMSE " << t.attitude_rmse_rad;
  EXPECT_LT(t.arm_rmse_rad, 0.05) << "arm RMSE " << t.arm_rmse_rad;
  EXPECT_GT(t.samples, 100);
  // The time series: 100 Hz, the named columns, finite.
  const TimeSeries& ts = result.timeseries;
  EXPECT_DOUBLE_EQ(ts.rate_hz, 100.0);
  ASSERT_EQ(ts.columns.size(), 32u);  // no object joints in this scene
  EXPECT_EQ(ts.columns[8], "x");
  EXPECT_EQ(ts.columns[14], "ref_arm_1");
  EXPECT_EQ(ts.columns[20], "T_1");
  EXPECT_EQ(ts.columns[31], "beta_4");
  EXPECT_NEAR(ts.num_rows(), (plan.duration_s + 1.0) * 100.0, 2.0);
  for (double v : ts.data) ASSERT_TRUE(std::isfinite(v));
  // Hover: the four thrusts carry the weight (≈ 11.9 N) with the gimbals near zero.
  const int last = ts.num_rows() - 1;
  double total = 0.0;
  for (int i = 0; i < 4; ++i) total += ts.at(last, 20 + i);
  EXPECT_NEAR(total, 1.21 * 9.81, 0.5);
}

// The same attitude written +π-ish at one knot and 2π lower at the next (a planner's wrap of an Euler
// angle): the reference takes the short way (no motion at all here), the vehicle does not turn round.
TEST(Simulate, BaseAnglesWrappedBetweenKnotsAreTheSameAttitude) {
  const Eigen::Vector3d p(0.0, 0.0, 1.2);
  planner::Task task = test::RobotOverFloorTask(p);
  task.start.X_WB.linear() = Eigen::AngleAxisd(3.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  planner::GotoStep go;
  go.X_WB = task.start.X_WB;
  task.steps.push_back(go);
  task.simulation.duration_margin_s = 0.5;
  const Eigen::VectorXd a = Configuration(p, Eigen::Vector3d::Zero(), 3.0);
  const Eigen::VectorXd b = Configuration(p, Eigen::Vector3d::Zero(), 3.0 - 2.0 * M_PI);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(10);
  planner::PlanResult plan;
  planner::StepPlan step;
  step.action = "goto";
  step.status = planner::PlanStatus::kSuccess;
  step.trajectory = planner::Trajectory({0.0, 1.0, 2.0}, {a, b, b}, {zero, zero, zero}, kVariables);
  plan.steps.push_back(step);
  plan.duration_s = 2.0;
  const SimulationResult result = Simulate(task, plan);
  ASSERT_EQ(result.status, SimulationStatus::kSuccess) << result.message;
  const TrackingErrors& t = result.steps[0].tracking;
  EXPECT_LT(t.attitude_max_rad, 2.0 * M_PI / 180.0) << "attitude max " << t.attitude_max_rad;
  EXPECT_LT(t.position_max_m, 0.02) << "position max " << t.position_max_m;
}

TEST(Simulate, SameSeedSameResultOtherSeedOtherNoise) {
  auto [task, plan] = HoverWithArmMoving();
  task.simulation.duration_margin_s = 0.0;
  const SimulationResult a = Simulate(task, plan);
  const SimulationResult b = Simulate(task, plan);
  ASSERT_EQ(a.timeseries.data.size(), b.timeseries.data.size());
  EXPECT_EQ(a.timeseries.data, b.timeseries.data);
  task.simulation.seed = 5;
  const SimulationResult c = Simulate(task, plan);
  ASSERT_EQ(a.timeseries.data.size(), c.timeseries.data.size());
  EXPECT_NE(a.timeseries.data, c.timeseries.data);
  // Without noise, the seed does not matter.
  task.simulation.noise = false;
  const SimulationResult d = Simulate(task, plan);
  task.simulation.seed = 9;
  const SimulationResult e = Simulate(task, plan);
  EXPECT_EQ(d.timeseries.data, e.timeseries.data);
}

TEST(Simulate, AnImpossibleReferenceIsReportedAsDivergenceNotACrash) {
  const Eigen::Vector3d p(0.0, 0.0, 1.2);
  planner::Task task = test::RobotOverFloorTask(p);
  task.steps.push_back(planner::GotoStep{});
  planner::PlanResult plan;
  // 20 m in 0.2 s: far beyond the thrust; the base falls behind by more than the runaway bound.
  std::vector<double> times = {0.0, 0.2};
  std::vector<Eigen::VectorXd> q = {Configuration(p, Eigen::Vector3d::Zero()),
                                    Configuration(p + Eigen::Vector3d(20, 0, 0), Eigen::Vector3d::Zero())};
  std::vector<Eigen::VectorXd> v = {Eigen::VectorXd::Zero(10), Eigen::VectorXd::Zero(10)};
  planner::StepPlan step;
  step.action = "goto";
  step.status = planner::PlanStatus::kSuccess;
  step.trajectory = planner::Trajectory(times, q, v, kVariables);
  plan.steps.push_back(step);
  const SimulationResult result = Simulate(task, plan);
  EXPECT_EQ(result.status, SimulationStatus::kDiverged) << result.message;
  EXPECT_NE(result.message.find("from its reference"), std::string::npos) << result.message;
  EXPECT_EQ(result.failed_step, 0);
  ASSERT_EQ(result.steps.size(), 1u);
  EXPECT_FALSE(result.steps[0].success);
  EXPECT_LT(result.simulated_time_s, 3.0);
}

TEST(Simulate, PlansThatDoNotFitTheTaskAreInvalid) {
  auto [task, plan] = HoverWithArmMoving();
  {
    planner::PlanResult two = plan;
    two.steps.push_back(plan.steps[0]);
    const SimulationResult r = Simulate(task, two);
    EXPECT_EQ(r.status, SimulationStatus::kInvalidPlan);
    EXPECT_EQ(r.message, "the plan has 2 steps, the task 1");
  }
  {
    planner::PlanResult renamed = plan;
    std::vector<std::string> names = kVariables;
    names[2] = "base_zz";
    const planner::Trajectory& t = *plan.steps[0].trajectory;
    renamed.steps[0].trajectory.emplace(t.knot_times(), t.knot_positions(), t.knot_velocities(), names);
    const SimulationResult r = Simulate(task, renamed);
    EXPECT_EQ(r.status, SimulationStatus::kInvalidPlan);
    EXPECT_EQ(r.message, "step 0 has no variable 'base_z'");
  }
  {
    planner::Task bad = task;
    bad.simulation.physics_step_s = -1.0;
    const SimulationResult r = Simulate(bad, plan);
    EXPECT_EQ(r.status, SimulationStatus::kInvalidTask);
    EXPECT_NE(r.message.find("out of range"), std::string::npos) << r.message;
  }
}

TEST(Simulate, CancelStopsTheLoop) {
  auto [task, plan] = HoverWithArmMoving();
  std::atomic<bool> cancel{true};
  SimulationContext context;
  context.cancel = &cancel;
  const SimulationResult r = Simulate(task, plan, context);
  EXPECT_EQ(r.status, SimulationStatus::kCancelled);
  EXPECT_LT(r.simulated_time_s, 0.2);
}

}  // namespace
}  // namespace uamp::sim
