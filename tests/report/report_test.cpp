// The report's replay of the planned world and the page it writes (without a browser; the page in
// Chromium is report_browser_test).

#include "uamp/report/report.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>

#include "report_fixture.h"
#include "sim_fixture.h"
#include "test_util.h"
#include "uamp/model/kinematics.h"
#include "uamp/model/math.h"
#include "uamp/model/vkc.h"
#include "uamp/proto/sim_json.h"

namespace uamp::report {
namespace {

using planner::Model;
using test::PlannedCabinet;

int ObjectIndex(const planner::Task& task, const std::string& name) {
  for (std::size_t i = 0; i < task.scene.size(); ++i) {
    if (task.scene[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

Eigen::Isometry3d RobotLinkPose(const planner::Task& task, const PlannedFrame& f,
                                const std::string& link) {
  const Model& robot = *task.robot.model;
  planner::KinematicsData data = planner::MakeKinematicsData(robot);
  planner::CalcForwardKinematics(robot, planner::PoseFromBaseConfiguration(f.base), f.robot_q,
                                 &data);
  return data.X_WL[*robot.FindLink(link)];
}

Eigen::Isometry3d ObjectLinkPose(const planner::Task& task, const PlannedFrame& f, int object,
                                 const std::string& link) {
  const Model& model = *task.scene[object].model;
  planner::KinematicsData data = planner::MakeKinematicsData(model);
  planner::CalcForwardKinematics(model, f.X_W_object[object], f.object_q[object], &data);
  return data.X_WL[*model.FindLink(link)];
}

double AngleBetween(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

class ReplayTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto& p = PlannedCabinet();
    ASSERT_EQ(p.plan.status, planner::PlanStatus::kSuccess) << p.plan.message;
  }
};

TEST_F(ReplayTest, FramesCoverThePlanAtTheRequestedRate) {
  const auto& p = PlannedCabinet();
  for (double rate : {5.0, 30.0, 100.0}) {
    const std::vector<PlannedFrame> frames = ReplayPlan(p.task, p.plan, rate);
    ASSERT_GT(frames.size(), 2u);
    EXPECT_NEAR(frames.front().time_s, 0.0, 1e-12);
    EXPECT_NEAR(frames.back().time_s, p.plan.duration_s, 1e-9) << "rate " << rate;
    EXPECT_EQ(frames.back().step, static_cast<int>(p.plan.steps.size()) - 1);
    for (std::size_t i = 1; i < frames.size(); ++i) {
      const double dt = frames[i].time_s - frames[i - 1].time_s;
      ASSERT_GE(dt, 0.0) << "frame " << i;
      ASSERT_LE(dt, 1.0 / rate + 1e-9) << "frame " << i << " at rate " << rate;
      ASSERT_GE(frames[i].step, frames[i - 1].step);
    }
  }
}

// The replayed robot is the plan's trajectory: at every frame of every step, the base and the
// joints equal the step's trajectory evaluated at the frame's time within the step.
TEST_F(ReplayTest, RobotFollowsTheTrajectories) {
  const auto& p = PlannedCabinet();
  const std::vector<PlannedFrame> frames = ReplayPlan(p.task, p.plan, 30.0);
  const Model& robot = *p.task.robot.model;
  std::vector<double> step_start(p.plan.steps.size(), 0.0);
  for (std::size_t s = 1; s < p.plan.steps.size(); ++s) {
    step_start[s] = step_start[s - 1] + p.plan.steps[s - 1].trajectory->duration();
  }
  for (const PlannedFrame& f : frames) {
    const planner::Trajectory& traj = *p.plan.steps[f.step].trajectory;
    Eigen::VectorXd x(traj.num_variables()), xd(traj.num_variables()), xdd(traj.num_variables());
    traj.Evaluate(f.time_s - step_start[f.step], x, xd, xdd);
    const std::vector<std::string>& names = traj.variable_names();
    for (std::size_t k = 0; k < names.size(); ++k) {
      double replayed = 0.0;
      if (k < 6) {
        replayed = f.base[static_cast<Eigen::Index>(k)];
      } else if (const auto j = robot.FindJoint(names[k])) {
        replayed = f.robot_q[robot.joint(*j).q_index];
      } else {
        const std::size_t slash = names[k].find('/');
        const int o = ObjectIndex(p.task, names[k].substr(0, slash));
        ASSERT_GE(o, 0) << names[k];
        const Model& m = *p.task.scene[o].model;
        replayed = f.object_q[o][m.joint(*m.FindJoint(names[k].substr(slash + 1))).q_index];
      }
      ASSERT_NEAR(replayed, x[static_cast<Eigen::Index>(k)], 1e-9)
          << names[k] << " at t = " << f.time_s << " (step " << f.step << ")";
    }
  }
}

// While the hand holds the door handle and turns the door, the handle's grasp frame stays on the
// end-effector frame (the door moves with the hand) and the cabinet itself does not move.
TEST_F(ReplayTest, DoorMovesWithTheHand) {
  const auto& p = PlannedCabinet();
  const std::vector<PlannedFrame> frames = ReplayPlan(p.task, p.plan, 30.0);
  const int cabinet = ObjectIndex(p.task, "cabinet");
  ASSERT_GE(cabinet, 0);
  int checked = 0;
  double door_min = 1e9, door_max = -1e9;
  for (const PlannedFrame& f : frames) {
    EXPECT_TRUE(test::MatricesNear(f.X_W_object[cabinet].matrix(),
                                   p.task.scene[cabinet].X_WO.matrix(), 1e-9))
        << "the cabinet moved at t = " << f.time_s;
    if (p.plan.steps[f.step].action != "move_joint") continue;
    const Eigen::Isometry3d X_WE = RobotLinkPose(p.task, f, "ee_link");
    const Eigen::Isometry3d X_WG = ObjectLinkPose(p.task, f, cabinet, "door_handle_grasp");
    const double dp = (X_WE.translation() - X_WG.translation()).norm();
    const double dr = AngleBetween(X_WE.linear(), X_WG.linear());
    ASSERT_LT(dp, 2e-3) << "grasp frame " << dp << " m from the hand at t = " << f.time_s;
    ASSERT_LT(dr, 2e-2) << "grasp frame " << dr << " rad from the hand at t = " << f.time_s;
    const double door = f.object_q[cabinet][0];
    door_min = std::min(door_min, door);
    door_max = std::max(door_max, door);
    ++checked;
  }
  EXPECT_GT(checked, 10);
  EXPECT_NEAR(door_min, 0.0, 0.05);
  EXPECT_NEAR(door_max, 1.6, 0.05);
}

// The toy stays where it is until picked, rides rigidly in the hand, ends at the place step's
// target, and then stays on the shelf while the door closes.
TEST_F(ReplayTest, ToyIsCarriedAndPlaced) {
  const auto& p = PlannedCabinet();
  const std::vector<PlannedFrame> frames = ReplayPlan(p.task, p.plan, 30.0);
  const int toy = ObjectIndex(p.task, "toy");
  ASSERT_GE(toy, 0);
  int place_step = -1;
  for (std::size_t s = 0; s < p.plan.steps.size(); ++s) {
    if (p.plan.steps[s].action == "place") place_step = static_cast<int>(s);
  }
  ASSERT_GE(place_step, 0);
  const Eigen::Isometry3d X_WO_target = *p.plan.steps[place_step].target_object_pose;
  std::optional<Eigen::Isometry3d> X_E_toy;
  int carried = 0;
  for (const PlannedFrame& f : frames) {
    const Eigen::Isometry3d X_WE = RobotLinkPose(p.task, f, "ee_link");
    if (f.held_rigidly[toy]) {
      const Eigen::Isometry3d X = X_WE.inverse() * f.X_W_object[toy];
      if (!X_E_toy) X_E_toy = X;
      ASSERT_TRUE(test::MatricesNear(X.matrix(), X_E_toy->matrix(), 1e-6))
          << "toy slipped at t = " << f.time_s;
      ++carried;
    } else if (f.step < place_step && !X_E_toy) {
      ASSERT_TRUE(
          test::MatricesNear(f.X_W_object[toy].matrix(), p.task.scene[toy].X_WO.matrix(), 1e-9))
          << "toy moved before it was picked, t = " << f.time_s;
    } else if (f.step > place_step || (f.step == place_step && !f.held_rigidly[toy] && X_E_toy)) {
      const double dp = (f.X_W_object[toy].translation() - X_WO_target.translation()).norm();
      ASSERT_LT(dp, 0.01) << "toy " << dp << " m from its target at t = " << f.time_s;
    }
  }
  EXPECT_GT(carried, 10);
}

TEST(ReplayErrors, BadRateAndMismatchedPlan) {
  const auto& p = PlannedCabinet();
  EXPECT_THROW(ReplayPlan(p.task, p.plan, 0.0), std::invalid_argument);
  EXPECT_THROW(ReplayPlan(p.task, p.plan, std::nan("")), std::invalid_argument);
  planner::PlanResult bad = p.plan;
  std::vector<std::string> names = bad.steps[0].trajectory->variable_names();
  names[7] = "no_such_joint";
  const planner::Trajectory t = *bad.steps[0].trajectory;  // a copy: emplace destroys the old one
  bad.steps[0].trajectory.emplace(t.knot_times(), t.knot_positions(), t.knot_velocities(), names);
  try {
    ReplayPlan(p.task, bad, 30.0);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'no_such_joint', which is no joint of the robot"),
              std::string::npos)
        << e.what();
  }
  names[7] = "nothing/door_hinge";
  bad.steps[0].trajectory.emplace(t.knot_times(), t.knot_positions(), t.knot_velocities(), names);
  EXPECT_THROW(ReplayPlan(p.task, bad, 30.0), std::invalid_argument);
  bad = p.plan;
  bad.steps.push_back(bad.steps.back());
  EXPECT_THROW(ReplayPlan(p.task, bad, 30.0), std::invalid_argument);
}

// A failed plan still replays: the steps that were planned, then the page.
TEST(ReplayErrors, FailedStepsTakeNoTime) {
  const auto& p = PlannedCabinet();
  planner::PlanResult partial = p.plan;
  for (std::size_t s = 3; s < partial.steps.size(); ++s) {
    partial.steps[s].status = planner::PlanStatus::kSkipped;
    partial.steps[s].trajectory.reset();
  }
  const std::vector<PlannedFrame> frames = ReplayPlan(p.task, partial, 30.0);
  double expected = 0.0;
  for (int s = 0; s < 3; ++s) expected += partial.steps[s].trajectory->duration();
  EXPECT_NEAR(frames.back().time_s, expected, 1e-9);
  EXPECT_EQ(frames.back().step, 2);
  EXPECT_NO_THROW(RenderReport(p.task, partial, nullptr));
}

// ------------------------------------------------------------------ the page

TEST(Page, EmbedsModelsReplayAndLibraries) {
  const auto& p = PlannedCabinet();
  const std::string page = RenderReport(p.task, p.plan, nullptr);
  const nlohmann::json d = test::EmbeddedData(page);
  EXPECT_EQ(d["format"], "uamp.report/1");
  EXPECT_EQ(d["task"], "cabinet");
  ASSERT_EQ(d["models"].size(), 1 + p.task.scene.size());
  EXPECT_EQ(d["models"][0]["links"].size(),
            static_cast<std::size_t>(p.task.robot.model->num_links()));
  EXPECT_EQ(d["steps"].size(), p.plan.steps.size());
  const auto& planned = d["planned"];
  const std::size_t width = planned["columns"].size();
  for (const auto& row : planned["data"]) ASSERT_EQ(row.size(), width);
  EXPECT_EQ(planned["data"].size(), ReplayPlan(p.task, p.plan, 30.0).size());
  EXPECT_TRUE(d["sim"].is_null());
  EXPECT_NE(d["sim_notice"].get<std::string>().find("No simulation result"), std::string::npos);
  // Libraries inlined, nothing fetched: no src= or href= to anything.
  EXPECT_NE(page.find("three.js r187"), std::string::npos);
  EXPECT_NE(page.find("uPlot (v1.6.32)"), std::string::npos);
  EXPECT_EQ(page.find("src=\""), std::string::npos);
  EXPECT_EQ(page.find("<link"), std::string::npos);
  EXPECT_EQ(page.find("url("), std::string::npos);
  // Seven scripts (three load-time marks, three.js, uPlot, the data, the page), each opened and
  // closed once: no inlined text closes its element early.
  const auto count = [&](const std::string& what) {
    std::size_t n = 0;
    for (std::size_t at = page.find(what); at != std::string::npos; at = page.find(what, at + 1)) ++n;
    return n;
  };
  EXPECT_EQ(count("<script"), 7u);
  EXPECT_EQ(count("</script"), 7u);
  EXPECT_EQ(count("<style"), 2u);
  EXPECT_EQ(count("</style"), 2u);
}

TEST(Page, NamesCannotBreakOutOfTheirElements) {
  planner::Task task = PlannedCabinet().task;
  task.name = "</script><script>alert(1)</script> & <b>";
  const std::string page = RenderReport(task, PlannedCabinet().plan, nullptr);
  EXPECT_EQ(page.find("<script>alert"), std::string::npos);
  EXPECT_NE(page.find("<title>uamp report: &lt;/script&gt;"), std::string::npos);
  EXPECT_EQ(test::EmbeddedData(page)["task"], task.name);
}

TEST(Page, SimulationNotices) {
  const auto& p = PlannedCabinet();
  const auto notice = [&](const sim::SimulationResult* simulation) {
    return test::EmbeddedData(RenderReport(p.task, p.plan, simulation))["sim_notice"].get<std::string>();
  };
  EXPECT_NE(notice(nullptr).find("No simulation result"), std::string::npos);
  sim::SimulationResult simulation;
  EXPECT_NE(notice(&simulation).find("no time series"), std::string::npos);
  simulation.timeseries.columns = {"x", "t"};
  simulation.timeseries.data = {0, 1};
  EXPECT_NE(notice(&simulation).find("does not start with the time column"), std::string::npos);
  simulation.timeseries.columns = {"t", "x"};
  EXPECT_EQ(notice(&simulation), "");
}

// The page shows the simulator's per-step results as the simulation document has them, and its
// time series rounded to 10 µm / 10 µrad, non-finite values as null.
TEST(Page, SimulationAsTheDocumentHasIt) {
  const auto& p = PlannedCabinet();
  sim::SimulationResult simulation = test::SyntheticSimulation(p.task, p.plan, 10.0);
  simulation.status = sim::SimulationStatus::kStepFailed;
  simulation.message = "step 2 failed";
  simulation.steps[1].checked = "cabinet/door_hinge";
  simulation.steps[1].measured = 1.2345678;
  simulation.steps[1].target = 1.3;
  simulation.steps[1].error = 0.0654322;
  simulation.steps[1].tolerance = std::nan("");
  simulation.steps[2].max_contact_force_n = std::numeric_limits<double>::infinity();
  simulation.timeseries.data[3] = std::nan("");
  const nlohmann::json d = test::EmbeddedData(RenderReport(p.task, p.plan, &simulation));
  const nlohmann::json document = nlohmann::json::parse(proto::SimulationToJson(simulation, p.task.name));
  EXPECT_EQ(d["sim"]["status"], "step_failed");
  EXPECT_EQ(d["sim"]["message"], "step 2 failed");
  EXPECT_EQ(d["sim"]["steps"], document["steps"]);
  const auto& ts = d["sim"]["timeseries"];
  EXPECT_EQ(ts["columns"], document["timeseries"]["columns"]);
  EXPECT_EQ(ts["decimation"], 1);
  ASSERT_EQ(ts["data"].size(), document["timeseries"]["data"].size());
  EXPECT_TRUE(ts["data"][0][3].is_null());
  const double v = simulation.timeseries.at(5, 8);
  EXPECT_EQ(ts["data"][5][8].get<double>(), std::round(v * 1e5) / 1e5) << v;
}

TEST(Page, LongSimulationsAreDecimatedToTheBudget) {
  const auto& p = PlannedCabinet();
  const sim::SimulationResult simulation = test::SyntheticSimulation(p.task, p.plan, 100.0);
  const std::size_t rows = static_cast<std::size_t>(simulation.timeseries.num_rows());
  const std::size_t width = simulation.timeseries.columns.size();
  ReportOptions options;
  options.max_timeseries_values = 50000;
  const nlohmann::json d = test::EmbeddedData(RenderReport(p.task, p.plan, &simulation, options));
  const auto& ts = d["sim"]["timeseries"];
  const std::size_t stride = ts["decimation"].get<std::size_t>();
  EXPECT_EQ(stride, (rows * width + 49999) / 50000);
  EXPECT_LE(ts["data"].size() * width, 50000u);
  EXPECT_EQ(ts["data"].size(), (rows + stride - 1) / stride);
  EXPECT_NEAR(ts["rate_hz"].get<double>(), 100.0 / static_cast<double>(stride), 1e-12);
  EXPECT_EQ(ts["data"][1][0].get<double>(),
            std::round(simulation.timeseries.at(static_cast<int>(stride), 0) * 1e5) / 1e5);
  EXPECT_EQ(d["sim"]["steps"].size(), p.plan.steps.size());
}

// Target: the page of the bundled cabinet task with a full 100 Hz simulation stays under 5 MB.
TEST(Page, SizeWithASimulationUnderFiveMegabytes) {
  const auto& p = PlannedCabinet();
  const sim::SimulationResult simulation = test::SyntheticSimulation(p.task, p.plan, 100.0);
  const std::string page = RenderReport(p.task, p.plan, &simulation);
  std::cout << "report page: " << page.size() << " bytes with a simulation of "
            << proto::SimulationToJson(simulation).size() << " bytes; "
            << RenderReport(p.task, p.plan, nullptr).size() << " bytes without\n";
  EXPECT_LE(page.size(), 5u * 1024u * 1024u);
}

TEST(Page, RejectsBadOptions) {
  const auto& p = PlannedCabinet();
  ReportOptions options;
  options.max_timeseries_values = 10;
  EXPECT_THROW(RenderReport(p.task, p.plan, nullptr, options), std::invalid_argument);
  options = {};
  options.replay_rate_hz = 1000;
  EXPECT_THROW(RenderReport(p.task, p.plan, nullptr, options), std::invalid_argument);
}

}  // namespace
}  // namespace uamp::report
