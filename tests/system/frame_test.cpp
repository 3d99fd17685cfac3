// Plans do not depend on where a scene is or which way it faces: the virtual base's bounds come
// from the task (planner.workspace or the scene's extent), angles wrap (a start yaw of π and of −π
// plan alike, no step turns the long way round), and a task moved and turned rigidly
// (TransformTask) is the same task.

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "test_util.h"
#include "uamp/model/task_transform.h"
#include "uamp/model/workspace.h"
#include "uamp/model_io/scene.h"
#include "uamp/planner/ompl_seeds.h"
#include "uamp/planner/task_planner.h"
#include "uamp/proto/plan.h"
#include "uamp/proto/task.h"

namespace uamp::planner {
namespace {

std::string Example(const std::string& name) {
  return test::SourceDir() + "/examples/" + name + ".json";
}

proto::TaskParseResult ParseInline(const std::string& text) {
  return proto::ParseTask(text, proto::TaskFileContext(Example("cabinet")));
}

Task MustParse(const std::string& text) {
  proto::TaskParseResult parsed = ParseInline(text);
  EXPECT_TRUE(parsed.ok()) << proto::FormatProblems(parsed.problems);
  return parsed.ok() ? *parsed.task : Task{};
}

PlanResult Plan(const Task& task) {
  const ThreadOmplSeeds seeds(task.planner.seed);
  return PlanTask(task);
}

// A free flight past a pillar to a base goal whose yaw is `goal_yaw`, from a start whose yaw is
// `start_yaw` (written as given).
std::string GotoTask(double start_yaw, double goal_yaw, const std::string& planner = "") {
  char text[2048];
  std::snprintf(text, sizeof text, R"({
    "format": "uamp.task/1", "robot": "uam",
    "start": {"base": {"xyz": [0, 0, 1.0], "rpy": [0, 0, %.17g]}},
    "scene": [
      {"name": "floor", "box": {"size": [4, 4, 0.02]}, "pose": {"xyz": [0, 0, -0.01]}},
      {"name": "pillar", "cylinder": {"radius": 0.15, "length": 2.0}, "pose": {"xyz": [0.8, 0.05, 1.0]}}
    ],
    "steps": [{"action": "goto", "base": {"xyz": [1.6, 0, 1.0], "rpy": [0, 0, %.17g]}}],
    "planner": {"seed": 3%s}
  })",
                start_yaw, goal_yaw, planner.c_str());
  return text;
}

int YawVariable(const StepPlan& step) {
  const std::vector<std::string>& names = step.trajectory->variable_names();
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == "base_yaw") return static_cast<int>(i);
  }
  return -1;
}

// Σ |Δyaw| over the step's knots and the largest single change [rad].
std::pair<double, double> YawTravel(const StepPlan& step) {
  const int v = YawVariable(step);
  double total = 0.0, largest = 0.0;
  const std::vector<Eigen::VectorXd>& knots = step.trajectory->knot_positions();
  for (std::size_t k = 1; k < knots.size(); ++k) {
    const double d = std::abs(knots[k][v] - knots[k - 1][v]);
    total += d;
    largest = std::max(largest, d);
  }
  return {total, largest};
}

TEST(Workspace, ExplicitBoxIsParsedWrittenAndBoundsTheBase) {
  const Task task =
      MustParse(GotoTask(0.0, 0.0, R"(, "workspace": {"min": [-1, -1, -0.1], "max": [2, 1, 2]})"));
  ASSERT_TRUE(task.planner.workspace.has_value());
  EXPECT_EQ(task.planner.workspace->min_W, Eigen::Vector3d(-1, -1, -0.1));
  EXPECT_EQ(task.planner.workspace->max_W, Eigen::Vector3d(2, 1, 2));
  const SceneInstance scene = InstantiateScene(task);
  EXPECT_EQ(scene.start.base_limits.lower.head<3>(), Eigen::Vector3d(-1, -1, -0.1));
  EXPECT_EQ(scene.start.base_limits.upper.head<3>(), Eigen::Vector3d(2, 1, 2));
  // The canonical document carries it and reads back the same.
  const Task again = MustParse(proto::TaskToJson(task));
  ASSERT_TRUE(again.planner.workspace.has_value());
  EXPECT_EQ(again.planner.workspace->max_W, task.planner.workspace->max_W);
}

TEST(Workspace, ABoxMissingTheStartAnObjectOrAGoalIsAProblemAtItsPointer) {
  const auto problems = [](const std::string& workspace) {
    return ParseInline(GotoTask(0.0, 0.0, ", \"workspace\": " + workspace)).problems;
  };
  // The goal (x = 1.6) and the pillar (x = 0.8) are outside.
  std::vector<proto::Problem> p = problems(R"({"min": [-1, -1, -0.1], "max": [0.5, 1, 2]})");
  ASSERT_EQ(p.size(), 2u) << proto::FormatProblems(p);
  EXPECT_EQ(p[0].pointer, "/scene/1/pose");
  EXPECT_NE(p[0].message.find("object \"pillar\" at [0.8, 0.05, 1] is outside planner.workspace"),
            std::string::npos)
      << p[0].message;
  EXPECT_EQ(p[1].pointer, "/steps/0/base");
  // The start (z = 1) is above it.
  p = problems(R"({"min": [-1, -1, -1], "max": [2, 1, 0.5]})");
  ASSERT_FALSE(p.empty());
  EXPECT_EQ(p[0].pointer, "/start/base");
  // Malformed boxes.
  p = problems(R"({"min": [0, 0, 0], "max": [2, 0, 2]})");
  ASSERT_EQ(p.size(), 1u) << proto::FormatProblems(p);
  EXPECT_EQ(p[0].pointer, "/planner/workspace/max/1");
  p = problems(R"({"min": [-1e6, 0, 0], "max": [2, 1, 2]})");
  ASSERT_EQ(p.size(), 1u) << proto::FormatProblems(p);
  EXPECT_EQ(p[0].pointer, "/planner/workspace/min/0");
  p = problems(R"({"max": [2, 1, 2], "size": 3})");
  ASSERT_EQ(p.size(), 2u) << proto::FormatProblems(p);
}

TEST(Workspace, DerivedFromTheSceneFollowsTheScene) {
  const Task task = MustParse(GotoTask(0.0, 0.0));
  const Task far = TransformTask(task, PlanarTransform({9000.0, -9500.0, 0.0}, 0.0));
  const WorkspaceBox near_box = TaskWorkspace(task, InstantiateScene(task).start.objects);
  const WorkspaceBox far_box = TaskWorkspace(far, InstantiateScene(far).start.objects);
  const Eigen::Vector3d shift(9000.0, -9500.0, 0.0);
  EXPECT_LT((far_box.min_W - near_box.min_W - shift).norm(), 1e-9);
  EXPECT_LT((far_box.max_W - near_box.max_W - shift).norm(), 1e-9);
  // The floor's half diagonal (2.83 m) plus the margin, around the origin.
  EXPECT_NEAR(near_box.max_W.x(), std::hypot(2.0, 2.0) + 1e-4 + kWorkspaceMargin, 0.01);
}

TEST(Workspace, TheCabinetTaskMovedFarAwayStillPlansItsFirstStep) {
  // Issue 21: moved 12 m along x, the base's constant ±10 m bounds made the start invalid.
  const proto::TaskParseResult parsed = proto::ParseTaskFile(Example("cabinet"));
  ASSERT_TRUE(parsed.ok());
  Task task = *parsed.task;
  task.steps.resize(1);
  const PlanResult here = Plan(task);
  ASSERT_EQ(here.status, PlanStatus::kSuccess) << here.message;
  for (const Eigen::Vector3d& p :
       {Eigen::Vector3d(12.0, 0.0, 0.0), Eigen::Vector3d(9000.0, -9000.0, 0.0)}) {
    const PlanResult there = Plan(TransformTask(task, PlanarTransform(p, 0.0)));
    EXPECT_EQ(there.status, PlanStatus::kSuccess)
        << "moved by " << p.transpose() << ": " << there.message;
  }
}

TEST(AnglesWrap, StartYawOfPiAndMinusPiGiveTheSamePlan) {
  const PlanResult plus = Plan(MustParse(GotoTask(M_PI, -M_PI + 0.4)));
  const PlanResult minus = Plan(MustParse(GotoTask(-M_PI, -M_PI + 0.4)));
  ASSERT_EQ(plus.status, PlanStatus::kSuccess) << plus.message;
  proto::PlanJsonOptions options;
  options.include_timing = false;
  EXPECT_EQ(proto::PlanToJson(plus, "t", options), proto::PlanToJson(minus, "t", options));
}

TEST(AnglesWrap, StartYawsAcrossPiPlanAlikeAndTurnTheShortWay) {
  // Goals 0.4 rad past ±π from starts at ±π and 1e-6 rad either side of it: the short turn is
  // ±0.4 rad, the long one 5.9 rad the other way.
  for (const double goal : {-M_PI + 0.4, M_PI - 0.4}) {
    std::vector<PlanResult> plans;
    for (const double start : {M_PI - 1e-6, -M_PI + 1e-6, M_PI, -M_PI}) {
      plans.push_back(Plan(MustParse(GotoTask(start, goal))));
      const PlanResult& plan = plans.back();
      ASSERT_EQ(plan.status, PlanStatus::kSuccess) << "start " << start << ": " << plan.message;
      const StepPlan& step = plan.steps[0];
      const int v = YawVariable(step);
      const double net = step.trajectory->knot_positions().back()[v] -
                         step.trajectory->knot_positions().front()[v];
      const double short_way = std::remainder(goal - start, 2.0 * M_PI);
      EXPECT_NEAR(net, short_way, kDefaultOrientationTolerance + 1e-6)
          << "start yaw " << start << ", goal " << goal << ": the yaw changed by " << net;
      EXPECT_LT(YawTravel(step).first, 2.0 * M_PI - 0.4)
          << "start yaw " << start << ", goal " << goal;
    }
    // The same motion, up to whole turns of the yaw: final base poses within the goal tolerance
    // of each other.
    for (std::size_t i = 1; i < plans.size(); ++i) {
      const auto& a = plans[0].steps[0].trajectory->knot_positions().back();
      const auto& b = plans[i].steps[0].trajectory->knot_positions().back();
      const Eigen::Isometry3d X_a = PoseFromBaseConfiguration(a.head<6>());
      const Eigen::Isometry3d X_b = PoseFromBaseConfiguration(b.head<6>());
      EXPECT_LT((X_a.translation() - X_b.translation()).norm(), kDefaultPositionTolerance)
          << "plan " << i;
      EXPECT_LT(Eigen::AngleAxisd(X_a.linear().transpose() * X_b.linear()).angle(),
                kDefaultOrientationTolerance)
          << "plan " << i;
    }
  }
}

TEST(TransformTask, MovesEveryPoseAndKeepsZUp) {
  const Task task =
      MustParse(GotoTask(0.3, 0.0, R"(, "workspace": {"min": [-1, -1, -0.1], "max": [2, 1, 2]})"));
  const Eigen::Isometry3d X = PlanarTransform({1000.0, -1000.0, 0.0}, M_PI / 2);
  const Task moved = TransformTask(task, X);
  EXPECT_LT((moved.start.X_WB.matrix() - (X * task.start.X_WB).matrix()).norm(), 1e-12);
  EXPECT_LT((moved.scene[1].X_WO.translation() - X * task.scene[1].X_WO.translation()).norm(),
            1e-9);
  const auto& goal = std::get<GotoStep>(moved.steps[0]);
  EXPECT_LT((goal.X_WB->translation() - Eigen::Vector3d(1000.0, -1000.0 + 1.6, 1.0)).norm(), 1e-9);
  // The box turned by 90°: x ∈ [−1, 2], y ∈ [−1, 1] → x ∈ [999, 1001], y ∈ [−1001, −998].
  EXPECT_LT((moved.planner.workspace->min_W - Eigen::Vector3d(999, -1001, -0.1)).norm(), 1e-9);
  EXPECT_LT((moved.planner.workspace->max_W - Eigen::Vector3d(1001, -998, 2)).norm(), 1e-9);
  const Task back = TransformTask(moved, X.inverse());
  EXPECT_LT((back.start.X_WB.matrix() - task.start.X_WB.matrix()).norm(), 1e-9);
  Eigen::Isometry3d tilt = Eigen::Isometry3d::Identity();
  tilt.linear() = Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()).toRotationMatrix();
  EXPECT_THROW(TransformTask(task, tilt), std::invalid_argument);
}

TEST(AnglesWrap, CanonicalBaseAnglesMapMinusPiToPi) {
  for (const double yaw : {M_PI, -M_PI}) {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    EXPECT_EQ(CanonicalBaseAngles(X)[2], M_PI) << "written as " << yaw;
  }
}

}  // namespace
}  // namespace uamp::planner
