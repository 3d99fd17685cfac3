// The benchmark engine: randomised variants stay within their documented ranges and depend only
// on the seed, statistics agree with sorting, a step replanned alone from its captured start
// state reproduces the task planner's result, and a run is reproducible for a fixed seed.

#include "uamp/bench/benchmark.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "planning_scenes.h"
#include "uamp/planner/sampling.h"
#include "uamp/planner/task_planner.h"

namespace uamp::planner {
namespace {

RobotSpec BundledRobotSpec() {
  const ChainRobot robot = test::BundledRobot();
  RobotSpec spec;
  spec.builtin_name = "uam";
  spec.urdf_path = uamp::test::SourceDir() + "/models/uam.urdf";
  spec.model = robot.model;
  spec.end_effector = robot.end_effector_link;
  spec.gripper_joint = robot.gripper_joint;
  spec.arm_joints = robot.arm_joints;
  return spec;
}

// A small task with a scene of several objects and world-frame goals, for the perturbations.
Task ToyTask() {
  Task task = FreeFlightTask(BundledRobotSpec(), GroveScene(), {-1.5, 0.0, 1.0}, {1.5, 0.0, 1.0},
                             "grove");
  SceneObject toy;
  toy.name = "toy";
  toy.kind = ObjectKind::kBox;
  toy.box_size = {0.05, 0.05, 0.05};
  toy.movable = true;
  toy.X_WO.translation() << 1.0, 1.0, 0.025;
  task.scene.push_back(toy);
  PlaceStep place;
  place.object = "toy";
  place.X_WO.translation() << -1.0, 1.0, 0.025;
  task.steps.push_back(place);
  return task;
}

double Yaw(const Eigen::Isometry3d& X) { return std::atan2(X.linear()(1, 0), X.linear()(0, 0)); }

TEST(Benchmark, VariantsDependOnlyOnTheSeedAndStayWithinTheirRanges) {
  const Task task = ToyTask();
  const PerturbationRanges ranges;
  // A pillar's displacement: the scene's shift plus its yaw about the pivot (pillars are within
  // 1.2 m of the centroid of the scene's objects, which is within 1 m of the origin).
  const double pillar_bound = std::hypot(ranges.scene_translation_m, ranges.scene_translation_m) +
                              2.5 * ranges.scene_yaw_rad;
  for (std::uint32_t seed = 1; seed <= 50; ++seed) {
    std::string a_text, b_text, c_text;
    const Task a = PerturbTask(task, seed, ranges, &a_text);
    const Task b = PerturbTask(task, seed, ranges, &b_text);
    const Task c = PerturbTask(task, seed + 1000, ranges, &c_text);
    EXPECT_EQ(a_text, b_text);
    EXPECT_NE(a_text, c_text);
    ASSERT_EQ(a.scene.size(), b.scene.size());
    for (std::size_t i = 0; i < a.scene.size(); ++i) {
      EXPECT_TRUE(a.scene[i].X_WO.isApprox(b.scene[i].X_WO, 0.0)) << a.scene[i].name;
    }
    EXPECT_GE(a.scene.size(), task.scene.size());
    EXPECT_LE(a.scene.size(), task.scene.size() + ranges.extra_obstacles);
    // The floor stays; pillars move rigidly with the scene, within the bound.
    EXPECT_TRUE(a.scene[0].X_WO.isApprox(task.scene[0].X_WO)) << a.scene[0].name;
    for (std::size_t i = 1; i + 1 < task.scene.size(); ++i) {
      const double moved = (a.scene[i].X_WO.translation() - task.scene[i].X_WO.translation()).norm();
      EXPECT_LE(moved, pillar_bound) << task.scene[i].name << " seed " << seed;
      EXPECT_LE(std::abs(Yaw(a.scene[i].X_WO)), ranges.scene_yaw_rad + 1e-12);
    }
    const Eigen::Vector3d start_moved = a.start.X_WB.translation() - task.start.X_WB.translation();
    EXPECT_LE(std::abs(start_moved.x()), ranges.start_translation_m + 1e-12) << seed;
    EXPECT_LE(std::abs(start_moved.y()), ranges.start_translation_m + 1e-12) << seed;
    EXPECT_LE(std::abs(start_moved.z()), 0.5 * ranges.start_translation_m + 1e-12) << seed;
    EXPECT_LE(std::abs(Yaw(a.start.X_WB)), ranges.start_yaw_rad + 1e-12) << seed;
    // Goals move with the scene: the place target keeps its pose relative to pillar0.
    const auto& place0 = std::get<PlaceStep>(task.steps[1]);
    const auto& place1 = std::get<PlaceStep>(a.steps[1]);
    EXPECT_TRUE((a.scene[1].X_WO.inverse() * place1.X_WO)
                    .isApprox(task.scene[1].X_WO.inverse() * place0.X_WO, 1e-9));
    // Extra obstacles stand on the floor, away from every object and goal.
    for (std::size_t i = task.scene.size(); i < a.scene.size(); ++i) {
      const SceneObject& box = a.scene[i];
      EXPECT_NEAR(box.X_WO.translation().z(), 0.5 * box.box_size.z(), 1e-12);
      for (std::size_t j = 1; j < task.scene.size(); ++j) {
        const double d = (box.X_WO.translation() - a.scene[j].X_WO.translation()).head<2>().norm();
        EXPECT_GE(d, 0.6) << box.name << " vs " << a.scene[j].name;
      }
      EXPECT_GE((box.X_WO.translation() - place1.X_WO.translation()).head<2>().norm(), 0.6);
    }
  }
}

TEST(Benchmark, QuantilesAgreeWithSorting) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 100; ++trial) {
    const int n = 1 + trial % 17;
    std::vector<double> v(n);
    for (double& x : v) x = std::uniform_real_distribution<double>(-5, 5)(rng);
    std::vector<double> sorted = v;
    std::sort(sorted.begin(), sorted.end());
    const double median =
        n % 2 == 1 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
    EXPECT_NEAR(Median(v), median, 1e-12);
    EXPECT_DOUBLE_EQ(Quantile(v, 0.0), sorted.front());
    EXPECT_DOUBLE_EQ(Quantile(v, 1.0), sorted.back());
    const double p90 = Quantile(v, 0.9);
    EXPECT_GE(p90, median);
    EXPECT_LE(p90, sorted.back());
    // Non-finite values are ignored.
    v.push_back(std::nan(""));
    EXPECT_NEAR(Median(v), median, 1e-12);
  }
  EXPECT_TRUE(std::isnan(Median({})));
}

TEST(Benchmark, PairedRatiosUseRunsThatBothSolved) {
  std::vector<BenchmarkRun> a(3), b(3);
  for (int i = 0; i < 3; ++i) {
    a[i].numbers.solved = b[i].numbers.solved = true;
    a[i].numbers.length = 2.0 * (i + 1);
    b[i].numbers.length = 1.0 * (i + 1);
  }
  b[2].numbers.solved = false;
  a[2].numbers.length = 100.0;
  std::vector<const BenchmarkRun*> pa, pb;
  for (int i = 0; i < 3; ++i) {
    pa.push_back(&a[i]);
    pb.push_back(&b[i]);
  }
  const PairedRatio r = PairedMedianRatio(pa, pb, BenchmarkMetric::kLength);
  EXPECT_EQ(r.pairs, 2);
  EXPECT_DOUBLE_EQ(r.median, 2.0);
  const BenchmarkStatistics s = Summarize(pb);
  EXPECT_EQ(s.runs, 3);
  EXPECT_EQ(s.solved, 2);
  EXPECT_NEAR(s.success_rate, 2.0 / 3.0, 1e-12);
  EXPECT_DOUBLE_EQ(s.median_length, 1.5);
}

TEST(Benchmark, AStepAloneFromItsCapturedStartReproducesThePlan) {
  Task task = FreeFlightTask(BundledRobotSpec(), GroveScene(), {-1.5, 0.0, 1.0}, {1.5, 0.0, 1.0},
                             "grove");
  task.steps.push_back(GotoStep{Eigen::Isometry3d(Eigen::Translation3d(-1.5, 0.5, 1.2)), {}, {}});
  // Without NLopt (its wall-clock limit could make two solves differ on a loaded machine).
  task.planner.optimizer = "none";
  std::vector<WorldState> starts;
  PlanningContext context;
  context.on_step_start = [&](int, const WorldState& w) { starts.push_back(w); };
  ReseedOmpl(11);
  const PlanResult plan = PlanTask(task, context);
  ASSERT_EQ(plan.status, PlanStatus::kSuccess) << plan.message;
  ASSERT_EQ(starts.size(), 2u);
  // The second step's start is where the first ended.
  EXPECT_TRUE(starts[1].X_W_base.translation().isApprox(Eigen::Vector3d(1.5, 0.0, 1.0), 0.01))
      << starts[1].X_W_base.translation().transpose();
  // Replaying the first step (same OMPL seed) gives the same path.
  ReseedOmpl(11);
  const StepPlan alone = PlanTaskStep(task, starts[0], 0);
  ASSERT_EQ(alone.status, PlanStatus::kSuccess) << alone.message;
  EXPECT_DOUBLE_EQ(alone.metrics.path_length, plan.steps[0].metrics.path_length);
  EXPECT_DOUBLE_EQ(alone.metrics.seed_path_length, plan.steps[0].metrics.seed_path_length);
  // Between the pillars the clearance to the scene varies along the path.
  EXPECT_GT(alone.metrics.mean_obstacle_clearance_m, alone.metrics.min_obstacle_clearance_m);
  EXPECT_GT(alone.metrics.min_obstacle_clearance_m, 0.0);
  EXPECT_LE(alone.metrics.mean_obstacle_clearance_m, kObstacleClearanceCap);
  EXPECT_GE(alone.metrics.sampled_segments, 1);
  EXPECT_GT(alone.metrics.valid_motions, 0);

  const StepPlan out_of_range = PlanTaskStep(task, starts[0], 5);
  EXPECT_EQ(out_of_range.status, PlanStatus::kInvalidTask);
  EXPECT_NE(out_of_range.message.find("no step 5"), std::string::npos) << out_of_range.message;
}

TEST(Benchmark, RunsAreReproducibleAndFailuresCarryThePlannersMessage) {
  const Task task = FreeFlightTask(BundledRobotSpec(), WindowScene(), {-1.5, -0.5, 1.0},
                                   {1.5, -0.5, 1.0}, "window");
  std::string note;
  const std::vector<BenchmarkProblem> problems = StepProblems(task, "clutter", "clutter", &note);
  ASSERT_EQ(problems.size(), 1u) << note;
  EXPECT_EQ(problems[0].name, "clutter/00_goto");
  for (const std::string refinement : {"simplifier", "nlopt"}) {
    const BenchmarkConfiguration configuration{"RRTConnect", refinement, "vkc"};
    const BenchmarkRun a = RunBenchmark(problems[0], configuration, RunSeed(5, 0, 0), 1.0);
    const BenchmarkRun b = RunBenchmark(problems[0], configuration, RunSeed(5, 0, 0), 1.0);
    ASSERT_TRUE(a.numbers.solved) << a.plan_status << ": " << a.message;
    ASSERT_TRUE(b.numbers.solved) << b.plan_status << ": " << b.message;
    EXPECT_EQ(a.numbers.status, BenchmarkStatus::kExact);
    // The sampling stage is reproducible; NLopt too unless it hits its wall-clock limit.
    EXPECT_DOUBLE_EQ(a.numbers.seed_length, b.numbers.seed_length) << refinement;
    if (refinement == "simplifier") {
      EXPECT_DOUBLE_EQ(a.numbers.length, b.numbers.length);
      EXPECT_DOUBLE_EQ(a.numbers.smoothness, b.numbers.smoothness);
      EXPECT_DOUBLE_EQ(a.numbers.length, a.numbers.seed_length);
      EXPECT_EQ(a.numbers.optimization_time_s, 0.0);
    } else {
      EXPECT_GT(a.numbers.optimization_time_s, 0.0);
    }
    // The straight line is blocked by the wall: any path is longer than 3 m of base travel.
    EXPECT_GT(a.numbers.base_length_m, 3.0);
    EXPECT_GE(a.numbers.min_clearance_m, 0.0);
    EXPECT_GE(a.numbers.mean_clearance_m, a.numbers.min_clearance_m);
    EXPECT_LE(a.numbers.goal_error, 0.02);
  }
  // A configuration the planner cannot run is a failed run with its reason, not a fake result.
  const BenchmarkRun decoupled =
      RunBenchmark(problems[0], {"RRTConnect", "nlopt", "decoupled"}, RunSeed(5, 0, 0), 1.0);
  if (!decoupled.numbers.solved) {
    EXPECT_FALSE(decoupled.message.empty());
    EXPECT_NE(decoupled.plan_status, "success");
  }
  // A different run seed draws differently.
  const BenchmarkRun other =
      RunBenchmark(problems[0], {"RRTConnect", "simplifier", "vkc"}, RunSeed(5, 0, 1), 1.0);
  const BenchmarkRun first =
      RunBenchmark(problems[0], {"RRTConnect", "simplifier", "vkc"}, RunSeed(5, 0, 0), 1.0);
  ASSERT_TRUE(other.numbers.solved) << other.message;
  EXPECT_NE(other.numbers.seed_length, first.numbers.seed_length);
}

}  // namespace
}  // namespace uamp::planner
