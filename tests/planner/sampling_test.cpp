// The sampling stage solves the reference scenes with seeds: through a window, through a grove of
// pillars, and opening the cabinet door on the closed-chain manifold.

#include "uamp/planner/sampling.h"

#include <gtest/gtest.h>

#include <iostream>

#include "planning_scenes.h"

namespace uamp::planner {
namespace {

using test::MakeDoorOpening;
using test::MakeFreeFlight;

StepGoal BaseGoal(const Vkc& vkc, const Eigen::Vector3d& p) {
  StepGoal goal;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = p;
  goal.pose_targets.push_back(PoseTarget{vkc.base_link(), X});
  return goal;
}

// Runs `runs` seeds and returns how many succeeded; every returned path is checked again here:
// start and goal, every waypoint valid, dense segments valid.
int SolveFreeFlight(std::vector<StaticBody> scene, const Eigen::Vector3d& from,
                    const Eigen::Vector3d& to, int runs) {
  test::FreeFlight f = MakeFreeFlight(std::move(scene), from);
  const StepGoal goal = BaseGoal(*f.vkc, to);
  // The straight line must be blocked, or the scene proves nothing.
  const Eigen::VectorXd straight_goal = [&] {
    Eigen::VectorXd g = f.start;
    g.head<3>() = to;
    return g;
  }();
  EXPECT_GE(FirstInvalidSegment(*f.checker, {f.start, straight_goal}, 0.01), 0)
      << "the straight line is not blocked";
  int solved = 0;
  for (int run = 0; run < runs; ++run) {
    SamplingOptions options;
    options.seed = 100 + run;
    options.time_s = 10.0;
    const SamplingResult r = PlanSeedPath(*f.checker, f.start, goal, options);
    if (r.status != SamplingStatus::kSuccess) {
      std::cout << "run " << run << ": " << SamplingStatusName(r.status) << ": " << r.message
                << "\n";
      continue;
    }
    EXPECT_EQ(FirstInvalidSegment(*f.checker, r.path, 0.0025), -1);
    EXPECT_TRUE(r.path.front().isApprox(f.start));
    EXPECT_TRUE(GoalReached(*f.vkc, goal, r.path.back()));
    ++solved;
  }
  return solved;
}

TEST(Sampling, FliesThroughAWindow) {
  const int solved =
      SolveFreeFlight(test::WindowScene(), {-1.5, -0.5, 1.0}, {1.5, -0.5, 1.0}, 20);
  EXPECT_GE(solved, 19);
}

TEST(Sampling, WeavesThroughAGroveOfPillars) {
  const int solved = SolveFreeFlight(test::GroveScene(), {-1.5, 0.0, 1.0}, {1.5, 0.0, 1.0}, 20);
  EXPECT_GE(solved, 19);
}

TEST(Sampling, OpensTheCabinetDoorOnTheChainManifold) {
  test::DoorOpening d = MakeDoorOpening();
  ASSERT_GE(d.hinge_variable, 0);
  ASSERT_TRUE(d.checker->IsValid(d.start)) << d.checker->Explain(d.start);
  StepGoal goal;
  // Inverted joint: the chain variable is minus the door angle.
  const double sign = d.vkc->variables()[d.hinge_variable].sign;
  goal.variable_targets = {{d.hinge_variable, sign * 1.2}};
  int solved = 0;
  double worst_chain = 0.0;
  for (int run = 0; run < 20; ++run) {
    SamplingOptions options;
    options.seed = 200 + run;
    options.time_s = 10.0;
    const SamplingResult r = PlanSeedPath(*d.checker, d.start, goal, options);
    if (r.status != SamplingStatus::kSuccess) {
      std::cout << "run " << run << ": " << SamplingStatusName(r.status) << ": " << r.message
                << "\n";
      continue;
    }
    for (const Eigen::VectorXd& x : r.path) {
      const double e = d.checker->ChainError(x);
      worst_chain = std::max(worst_chain, e);
      EXPECT_LE(e, 1e-4);
    }
    EXPECT_NEAR(sign * r.path.back()[d.hinge_variable], 1.2, goal.variable_tolerance);
    ++solved;
  }
  EXPECT_GE(solved, 19);
  RecordProperty("worst_chain_error", std::to_string(worst_chain));
}

TEST(Sampling, InvalidStartAndUnreachableGoalAreOutcomesWithReasons) {
  test::FreeFlight f = MakeFreeFlight(test::GroveScene(), {0.7, 0.0, 1.0});  // inside a pillar
  const SamplingResult r =
      PlanSeedPath(*f.checker, f.start, BaseGoal(*f.vkc, {1.5, 0, 1}), {});
  EXPECT_EQ(r.status, SamplingStatus::kInvalidStart);
  EXPECT_NE(r.message.find("collision"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("pillar"), std::string::npos) << r.message;

  test::FreeFlight g = MakeFreeFlight(test::GroveScene(), {-1.5, 0.0, 1.0});
  // A goal inside a pillar: IK reaches it, every solution collides.
  const SamplingResult s =
      PlanSeedPath(*g.checker, g.start, BaseGoal(*g.vkc, {0.0, 0.45, 1.0}), {});
  EXPECT_EQ(s.status, SamplingStatus::kNoGoal);
  EXPECT_NE(s.message.find("pillar"), std::string::npos) << s.message;
}

}  // namespace
}  // namespace uamp::planner
