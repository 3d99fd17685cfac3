#pragma once

// A simulation result in the layout the simulator writes (sim/simulate.h; the columns the report
// reads) made from a plan's replay: the reference is the plan, the "measured" values are the
// reference plus a deterministic error. It exercises the page's handling of the result (sizes,
// columns, per-step results); the real simulator's output is used where it is available.

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "uamp/model/task.h"
#include "uamp/report/report.h"
#include "uamp/sim/simulate.h"

namespace uamp::test {

inline sim::SimulationResult SyntheticSimulation(const planner::Task& task,
                                                 const planner::PlanResult& plan,
                                                 double rate_hz = 100.0) {
  const std::vector<report::PlannedFrame> frames = report::ReplayPlan(task, plan, rate_hz);
  sim::SimulationResult result;
  result.status = sim::SimulationStatus::kSuccess;
  sim::TimeSeries& series = result.timeseries;
  series.rate_hz = rate_hz;
  series.columns = {"t",         "step",      "ref_x",     "ref_y", "ref_z", "ref_roll", "ref_pitch",
                    "ref_yaw",   "x",         "y",         "z",     "roll",  "pitch",    "yaw",
                    "ref_arm_1", "ref_arm_2", "ref_arm_3", "arm_1", "arm_2", "arm_3"};
  for (const char* prefix : {"T_", "alpha_", "beta_"}) {
    for (int i = 1; i <= 4; ++i) series.columns.push_back(prefix + std::to_string(i));
  }
  const planner::Model& robot = *task.robot.model;
  std::vector<std::pair<int, int>> object_joints;  // (object, q index)
  for (std::size_t o = 0; o < task.scene.size(); ++o) {
    if (!task.scene[o].model) continue;
    const std::vector<std::string> names = task.scene[o].model->PositionNames();
    for (std::size_t k = 0; k < names.size(); ++k) {
      series.columns.push_back(task.scene[o].name + "/" + names[k]);
      object_joints.emplace_back(static_cast<int>(o), static_cast<int>(k));
    }
  }
  const auto q_of = [&](const report::PlannedFrame& f, const std::string& joint) {
    return f.robot_q[robot.joint(*robot.FindJoint(joint)).q_index];
  };
  std::vector<double>& data = series.data;
  for (const report::PlannedFrame& f : frames) {
    const double t = f.time_s;
    data.push_back(t);
    data.push_back(f.step);
    for (int k = 0; k < 6; ++k) data.push_back(f.base[k]);
    for (int k = 0; k < 6; ++k)
      data.push_back(f.base[k] + (k < 3 ? 0.004 : 0.01) * std::sin(1.3 * t + k));
    for (const char* arm : {"arm_1", "arm_2", "arm_3"}) data.push_back(q_of(f, arm));
    for (const char* arm : {"arm_1", "arm_2", "arm_3"})
      data.push_back(q_of(f, arm) + 0.01 * std::sin(2.0 * t));
    for (int i = 0; i < 4; ++i) data.push_back(4.9 + 0.3 * std::sin(0.7 * t + i));
    for (int i = 0; i < 4; ++i) data.push_back(0.2 * std::sin(0.5 * t + i));
    for (int i = 0; i < 4; ++i) data.push_back(0.1 * std::cos(0.4 * t + i));
    for (const auto& [o, k] : object_joints) data.push_back(f.object_q[o][k]);
  }
  for (std::size_t s = 0; s < plan.steps.size(); ++s) {
    sim::StepSimulation step;
    step.index = static_cast<int>(s);
    step.action = plan.steps[s].action;
    step.success = plan.steps[s].status == planner::PlanStatus::kSuccess;
    step.tracking.position_rmse_m = 0.0028;
    step.tracking.attitude_rmse_rad = 0.007;
    step.tracking.arm_rmse_rad = 0.004;
    result.steps.push_back(step);
  }
  return result;
}

}  // namespace uamp::test
