#pragma once

/// @file
/// Closed-loop execution of a task with monitoring and replanning: plan, fly step by step in the
/// closed-loop simulation (uamp/sim/simulate.h), compare what the simulation measures with what the
/// plan expects, and, when a step fails or the next step's expected start state no longer holds,
/// replan the remaining steps from the simulated world state and fly on. The task is never
/// started over: the flight continues from where the robot is, and only the steps still to do
/// (with the recovery steps a lost effect needs) are planned again.
///
/// Monitoring:
///   - during a step (sim's monitor, SimulatorOptions::monitor_*): the grasp failed or slipped, the
///     base ran off its reference, an object or object joint the step does not manipulate moved;
///     the step is cut short at once;
///   - after a step: its physical check (StepSimulation::success);
///   - before the next step: its expected start state (the planner's world state for that step)
///     against the measured one: each object's root within kStartPositionTolerance /
///     kStartAngleTolerance, each object joint within kStartJointTolerance (a prismatic one:
///     kStartSlideTolerance), the same object held.
/// Replanning starts from the measured world: the base pose and arm joints as the robot's sensors
/// give them, the objects where they are, the object joints' values, what is held. A task with
/// goals (Task::goals) is replanned from its goals (planner::PlanGoalTaskFrom: the symbolic plan is
/// searched again from the facts that now hold, e.g. a door pushed shut must be opened again, a
/// dropped toy is picked from where it fell), deriving new steps. A task with steps is replanned
/// by planner::PlanTaskFrom; the steps planned:
///   - the remaining task steps, from the failed step (or from the step whose start state was
///     violated);
///   - before them, for every completed move_joint whose joint is no longer within its tolerance
///     of the value it set (a door pushed back), the task's steps from the pick that grasped its
///     handle through the release after it (the effect is made again);
///   - a pick of the object a remaining place or move_joint needs when the hand no longer holds it
///     (a slipped grasp), and no release when nothing is held; when the hand holds an object it
///     must let go of first (to grasp a handle again), the object is put back where it was picked
///     from (a place step), not dropped where the hand is.
/// Latency: the planner hands a replan's steps over one by one, so the flight resumes once the
/// first is planned; Replan::latency_s is that wait plus any stall of a later step (see there).
/// Bounds: at most ExecutionOptions::max_replans_per_step replans for any one task step (for a
/// task with goals: for any one action, e.g. pick(toy), since its steps are derived anew), and the
/// replans' planning time within ExecutionOptions::replan_budget_s (each replan's planner time
/// limit is what is left of it). When a bound is reached, or a replan fails, the flight stops and
/// the execution fails with the reason.
///
/// Determinism: the same task, options and seeds give the same result in a fresh process (the
/// simulation is paused while a replan runs, so the planner's wall time does not reach it).
/// Thread safety: as PlanTask and Simulate.

#include <atomic>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "uamp/model/plan.h"
#include "uamp/model/task.h"
#include "uamp/sim/simulate.h"

namespace uamp::exec {

inline constexpr double kStartPositionTolerance = 0.02;  ///< [m]
inline constexpr double kStartAngleTolerance = 0.2;      ///< [rad]
inline constexpr double kStartJointTolerance = 0.1;      ///< [rad] a revolute object joint
inline constexpr double kStartSlideTolerance = 0.02;     ///< [m] a prismatic object joint
inline constexpr int kMaxReplansPerStep = 100;
inline constexpr double kMaxReplanBudget = 86400.0;  ///< [s]

struct ExecutionOptions {
  /// Replans allowed for any one task step, in [0, kMaxReplansPerStep]; 0: no replanning (a
  /// failed step ends the execution).
  int max_replans_per_step = 3;
  /// Planning time [s] all replans together may use, in (0, kMaxReplanBudget].
  double replan_budget_s = 30.0;
};

/// Throws std::invalid_argument naming the option when one is out of range.
void ValidateExecutionOptions(const ExecutionOptions& options);

/// One flown step (an attempt of a task step).
struct Attempt {
  int flown = 0;         ///< Index into the simulation's steps.
  int task_step = 0;     ///< The task step it flew.
  std::string action;    ///< "pick", "place", ...
  int plan = 0;          ///< 0: the initial plan; r > 0: replan r's.
  double start_s = 0.0;  ///< Simulated time.
  double end_s = 0.0;
  bool success = false;
  std::string message;  ///< The step's physical check.
  bool cut_short = false;
  std::string monitor;  ///< Why the monitor cut it short.
  /// What was observed at its end: "ok", "step_failed", "start_state_violated" (of the next
  /// step), with the differences found in `observation`.
  std::string outcome;
  std::string observation;
  sim::WorldObservation world;  ///< The measured world at its end.
};

/// One replan.
struct Replan {
  int index = 1;                 ///< 1, 2, ...
  int after_flown = 0;           ///< The attempt it follows.
  int task_step = 0;             ///< The first task step it replans.
  std::string trigger;           ///< "step_failed" or "start_state_violated".
  std::string reason;            ///< What was seen.
  double time_s = 0.0;           ///< Simulated time.
  double planning_time_s = 0.0;  ///< Wall time of the planner (a timing field).
  /// The time [s] the robot waits for this replan before it flies on (a timing field): the
  /// planning time of its first step, plus any stall where a later step was planned after the
  /// flight of the one before it would have ended (the planner hands over each step as soon as it
  /// is planned). Equal to planning_time_s when the replan failed.
  double latency_s = 0.0;
  /// "steps": the remaining steps were planned again (a task with steps); "goals": the task's
  /// goals were planned again from the measured world, deriving new steps (a task with goals).
  std::string mode = "steps";
  std::string status;            ///< The plan's status ("success", ...) or "refused" (a bound).
  std::string message;
  std::vector<std::string> steps;  ///< The planned steps, e.g. "pick(toy)".
  std::vector<int> task_steps;     ///< The task step each stands for.
  int recovery_steps = 0;          ///< Steps planned beyond the remaining task steps.
};

enum class ExecutionStatus {
  kSuccess,     ///< Every task step ended done (its last attempt succeeded).
  kFailed,      ///< A step failed and could not be recovered within the bounds.
  kPlanFailed,  ///< The initial plan failed (nothing was flown).
  kCancelled,
  kInvalidTask,
};
/// "success", "failed", "plan_failed", "cancelled", "invalid_task".
const char* ExecutionStatusName(ExecutionStatus status);

struct ExecutionResult {
  ExecutionStatus status = ExecutionStatus::kSuccess;
  std::string message;
  ExecutionOptions options;
  planner::PlanResult plan;          ///< The initial plan.
  sim::SimulationResult simulation;  ///< The whole flight (every attempt is one of its steps).
  std::vector<Attempt> attempts;
  std::vector<Replan> replans;
  /// What was flown, one per simulation step: the step and its plan (the initial plan's or a
  /// replan's). FlownTask and FlownPlan make a task and plan of them (the report shows those).
  std::vector<planner::Step> flown_steps;
  std::vector<planner::StepPlan> flown_plans;
  double replan_time_s = 0.0;  ///< Σ planning_time_s (a timing field).
  int task_restarts = 0;       ///< Always 0: the task is never flown from its start again.
};

/// A progress event (the server's notifications): "step_started", "step_finished",
/// "replanning", "replanned".
struct ExecutionEvent {
  std::string kind;
  int flown = -1;
  int task_step = -1;
  std::string action;
  double time_s = 0.0;   ///< Simulated.
  bool success = false;  ///< step_finished; replanned: the replan succeeded.
  std::string message;
};

struct ExecutionContext {
  /// Set to true from another thread to stop (between two physics steps, or between two planned
  /// steps of a replan); the result is then kCancelled.
  const std::atomic<bool>* cancel = nullptr;
  std::function<void(const ExecutionEvent&)> on_event;  ///< May be empty.
  sim::SimulatorOptions simulator;
};

/// `task` with the flown steps in place of its steps (and no goals).
planner::Task FlownTask(const planner::Task& task, const ExecutionResult& result);
/// A plan of the flown steps: the flown plans in flight order, the initial plan's totals.
planner::PlanResult FlownPlan(const ExecutionResult& result);

/// The replans as timeline markers: (simulated time, "R<index>", a sentence, succeeded).
struct ReplanMark {
  double time_s = 0.0;
  std::string label;
  std::string detail;
  bool ok = true;
};
std::vector<ReplanMark> ReplanMarks(const ExecutionResult& result);

/// Plans `task` (steps or goals), flies it with monitoring and replanning. Never throws for
/// planning or simulation outcomes (values of the result); std::invalid_argument for bad options.
ExecutionResult Execute(const planner::Task& task, const ExecutionOptions& options = {},
                        const ExecutionContext& context = {});

}  // namespace uamp::exec
