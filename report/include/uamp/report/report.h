#pragma once

/// @file
/// The report page of a planned (and possibly simulated) task: one self-contained HTML file with a
/// 3-D replay of the scene and the vehicle (play/pause/scrub, step markers) and plots of the
/// simulated tracking (reference vs measured position and attitude, tracking error, and each
/// generator's thrust T_i, tilt α_i and twist β_i). Its JavaScript (three.js, uPlot; report/vendor)
/// is inlined, so the page needs no network when it is viewed. Layout of the embedded data:
/// report/README.md.
///
/// Kinematics are computed in C++ only where the page cannot: the planned world state (every
/// object's root pose, what is held, where a placed object sits in its container) is replayed here
/// from the plan's trajectories and events; the page itself computes link poses by forward
/// kinematics of the embedded models from joint values (planned at `replay_rate_hz`, measured at
/// the simulator's rate), so one model serves both the planned and the measured vehicle.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "uamp/model/plan.h"
#include "uamp/model/task.h"
#include "uamp/sim/simulate.h"

namespace uamp::report {

/// A moment marked on the report's timeline beside the step markers (an execution's replans).
struct TimelineEvent {
  double time_s = 0.0;  ///< On the simulation's clock [s].
  std::string label;    ///< Short, shown on the marker ("R1").
  std::string detail;   ///< The marker's tooltip.
  bool ok = true;       ///< false: drawn as a failure.
};

struct ReportOptions {
  /// Rate [Hz] at which the planned trajectories are sampled for the replay, in [1, 240].
  double replay_rate_hz = 30.0;
  /// Upper bound on the numbers of the simulation time series embedded in the page (rows ×
  /// columns); a longer series is decimated by a whole factor to fit. Keeps the page small.
  int max_timeseries_values = 400000;
  /// Meshes with more triangles than this are drawn by their convex pieces instead.
  int max_mesh_triangles = 20000;
  /// Extra timeline markers (data key "events", only when not empty: the page of a plain
  /// simulation is unchanged).
  std::vector<TimelineEvent> events;
};

/// The replayed state of the planned world at one instant.
struct PlannedFrame {
  double time_s = 0.0;  ///< From the start of the task (steps back to back).
  int step = 0;         ///< Index of the step this instant belongs to.
  /// Virtual-base configuration [x y z roll pitch yaw] (intrinsic x-y-z Euler angles, vkc.h).
  Eigen::Matrix<double, 6, 1> base = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::VectorXd robot_q;                    ///< The robot model's q order.
  std::vector<Eigen::VectorXd> object_q;      ///< Per scene object, its model's q order.
  std::vector<Eigen::Isometry3d> X_W_object;  ///< Per scene object, its root pose in the world.
  std::vector<bool> held_rigidly;  ///< Per object: held and carried by the hand (a free object).
};

/// The planned world over time: the start state, then every step's trajectory sampled at `rate_hz`
/// (each step's last instant included), with grasps and releases applied at their event times.
/// Steps without a trajectory (failed, skipped) take no time. Throws std::invalid_argument when
/// the plan does not fit the task (a step's variable that names no joint of the robot or of an
/// object, more steps than the task has).
std::vector<PlannedFrame> ReplayPlan(const planner::Task& task, const planner::PlanResult& plan,
                                     double rate_hz);

/// The report page (HTML text). `simulation` is the closed-loop simulation of `plan`
/// (sim::Simulate), or null when there is none; no simulation, or one without a time series (or
/// whose first column is not the time "t"), still gives a page, with the planned replay and a
/// notice saying why the simulation is not shown. Throws std::invalid_argument when the plan does
/// not fit the task (as ReplayPlan) or an option is out of range.
std::string RenderReport(const planner::Task& task, const planner::PlanResult& plan,
                         const sim::SimulationResult* simulation, const ReportOptions& options = {});

}  // namespace uamp::report
