// The sampling stage solves the reference scenes with seeds: through a window, through a grove of
// pillars, and opening the cabinet door on the closed-chain manifold. Its budget is work, not
// time: the same seed gives the same search on a loaded machine, and the wall-clock cap is a
// timeout.

#include "uamp/planner/sampling.h"

#include <gtest/gtest.h>

#include <iostream>
#include <vector>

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
    options.max_work = SamplingWork(10.0);
    options.time_limit_s = 600.0;  // a correctness test: the work count ends the search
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
    options.max_work = SamplingWork(10.0);
    options.time_limit_s = 600.0;  // a correctness test: the work count ends the search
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

// A flight into a closed cage: goal configurations exist inside it, no path does, so a search
// runs until its budget (or its cap) ends it.
test::FreeFlight CageFlight() {
  std::vector<StaticBody> cage = {
      test::Floor(),
      test::Box("cage_bottom", {1.6, 1.6, 0.05}, {2.5, 0, 0.2}),
      test::Box("cage_top", {1.6, 1.6, 0.05}, {2.5, 0, 1.8}),
      test::Box("cage_left", {1.6, 0.05, 1.6}, {2.5, 0.8, 1.0}),
      test::Box("cage_right", {1.6, 0.05, 1.6}, {2.5, -0.8, 1.0}),
      test::Box("cage_front", {0.05, 1.6, 1.6}, {1.7, 0, 1.0}),
      test::Box("cage_back", {0.05, 1.6, 1.6}, {3.3, 0, 1.0})};
  return MakeFreeFlight(std::move(cage), {0.0, 0.0, 1.0});
}

void ExpectSameSearch(const SamplingResult& a, const SamplingResult& b, const std::string& label) {
  EXPECT_EQ(SamplingStatusName(a.status), std::string(SamplingStatusName(b.status))) << label;
  EXPECT_EQ(a.message, b.message) << label;
  EXPECT_EQ(a.work, b.work) << label;
  EXPECT_EQ(a.valid_motions, b.valid_motions) << label;
  EXPECT_EQ(a.invalid_motions, b.invalid_motions) << label;
  ASSERT_EQ(a.path.size(), b.path.size()) << label;
  for (std::size_t i = 0; i < a.path.size(); ++i) {
    // Bit for bit: the same search, not a similar one.
    EXPECT_TRUE(a.path[i] == b.path[i]) << label << ": waypoint " << i << " differs:\n"
                                        << a.path[i].transpose() << "\n" << b.path[i].transpose();
  }
}

// The same seed and budget give the same search whether the machine is idle or every core is
// busy, and whatever the wall-clock cap (as long as it is not reached): the path through the
// window bit for bit, and in the cage (no path) the same count of work and motions. With a
// wall-clock budget the cage search's motion counts differ between any two runs.
TEST(Sampling, SameSeedSameSearchWhateverTheLoad) {
  for (const bool cage : {false, true}) {
    const std::string label = cage ? "cage" : "window";
    SamplingResult runs[2];
    for (int run = 0; run < 2; ++run) {
      test::FreeFlight f = cage ? CageFlight() : MakeFreeFlight(test::WindowScene(), {-1.5, -0.5, 1.0});
      const StepGoal goal = BaseGoal(*f.vkc, cage ? Eigen::Vector3d(2.5, 0.0, 1.0)
                                                  : Eigen::Vector3d(1.5, -0.5, 1.0));
      SamplingOptions options;
      options.seed = 17;
      options.simplify = true;
      options.max_work = cage ? 30000 : SamplingWork(10.0);
      options.time_limit_s = run == 0 ? 600.0 : 1e6;
      ReseedOmpl(options.seed);
      if (run == 0) {
        runs[run] = PlanSeedPath(*f.checker, f.start, goal, options);
      } else {
        const uamp::test::CpuLoad load;
        runs[run] = PlanSeedPath(*f.checker, f.start, goal, options);
      }
    }
    EXPECT_EQ(runs[0].status, cage ? SamplingStatus::kNoPath : SamplingStatus::kSuccess)
        << label << ": " << runs[0].message;
    if (cage) {
      EXPECT_GE(runs[0].work, 30000) << "the search ended before its budget";
      EXPECT_NE(runs[0].message.find("within 30000 work units"), std::string::npos) << runs[0].message;
    }
    std::printf("%s: %lld work units, %.3f s idle, %.3f s loaded\n", label.c_str(),
                static_cast<long long>(runs[0].work), runs[0].planner_time_s, runs[1].planner_time_s);
    ExpectSameSearch(runs[0], runs[1], label);
  }
}

// A wall-clock cap that runs out before the work budget is a timeout with a reason, not a
// "no path" of a shorter search (which would depend on the machine's speed).
TEST(Sampling, TheWallClockCapIsATimeoutNotAShorterSearch) {
  test::FreeFlight f = CageFlight();
  SamplingOptions options;
  options.max_work = std::int64_t{1} << 40;
  options.time_limit_s = 0.2;
  const SamplingResult r = PlanSeedPath(*f.checker, f.start, BaseGoal(*f.vkc, {2.5, 0.0, 1.0}), options);
  EXPECT_EQ(r.status, SamplingStatus::kTimeout) << SamplingStatusName(r.status) << ": " << r.message;
  EXPECT_TRUE(r.path.empty());
  EXPECT_NE(r.message.find("wall-clock cap of 0.2 s ran out"), std::string::npos) << r.message;
  EXPECT_LT(r.work, options.max_work);
  EXPECT_EQ(std::string(SamplingStatusName(r.status)), "timeout");
}

}  // namespace
}  // namespace uamp::planner
