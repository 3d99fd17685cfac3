#pragma once

/// @file
/// The result of planning a task: per step, its status, the timed trajectory of every chain
/// variable and the measured quality. Planning outcomes (a step that cannot be planned) are values
/// here, never exceptions.
///
/// Trajectory variables of a step: the six virtual base joints (base_x … base_yaw: position of the
/// body frame and intrinsic x-y-z Euler angles, vkc.h), the robot's arm and gripper joints, and the
/// joints of the held object that the step moves, named "<object>/<joint>" and given in the
/// object's own convention (the door angle, not its inverted value). PlanVariableMap
/// (plan_variables.h) maps them to the base, robot and object joints.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "uamp/model/task.h"
#include "uamp/model/trajectory.h"

namespace uamp::planner {

enum class PlanStatus {
  kSuccess,
  kInvalidStart,  ///< The step's start configuration is in collision or outside limits.
  kInfeasible,    ///< No valid configuration reaches the step's goal.
  kNoPath,        ///< Goals exist but the sampler found no collision-free path.
  kCollision,     ///< Every trajectory found violated a constraint on re-validation.
  kTimeout,       ///< The task's time limit ran out.
  kCancelled,
  kSkipped,       ///< Not planned: an earlier step failed.
  kInvalidTask,   ///< The task cannot be set up (e.g. a model failed to load).
};

/// "success", "invalid_start", "infeasible", "no_path", "collision", "timeout", "cancelled",
/// "skipped", "invalid_task".
const char* PlanStatusName(PlanStatus status);

/// Something that happens at a time within a step's trajectory.
struct StepEvent {
  enum class Kind { kGripperClose, kAttach, kGripperOpen, kDetach };
  Kind kind = Kind::kAttach;
  double time_s = 0.0;   ///< From the step's start.
  std::string object;    ///< kAttach, kDetach.
  std::string link;      ///< kAttach: the grasped link; kDetach: the new parent "object/link" or "".
};
/// "gripper_close", "attach", "gripper_open", "detach".
const char* StepEventName(StepEvent::Kind kind);

inline constexpr double kObstacleClearanceCap = 2.0;  ///< [m]

struct StepMetrics {
  double sampling_time_s = 0.0;      ///< IK goals + OMPL, all segments and retries.
  double optimization_time_s = 0.0;  ///< NLopt, all segments and retries.
  double total_time_s = 0.0;         ///< Wall time of the step's planning.
  double duration_s = 0.0;           ///< Length of the timed trajectory.
  double path_length = 0.0;          ///< Σ‖Δx‖₂ over waypoints, chain variables [mixed m, rad].
  double base_path_length_m = 0.0;   ///< Σ (|Δx| + |Δy|) of the base.
  double arm_path_length_rad = 0.0;  ///< Σ‖Δq_arm‖₁ (arm joints, gripper excluded).
  double smoothness = 0.0;           ///< Σ‖Δ²x‖² over waypoints.
  double min_clearance_m = 0.0;      ///< Smallest signed distance along the densely checked path.
  double mean_clearance_m = 0.0;     ///< Mean of the above over the waypoints of every segment.
  /// The same over robot–scene pairs only (held objects count as the robot; self pairs, which
  /// dominate the above when the arm is folded, excluded), capped at kObstacleClearanceCap.
  double min_obstacle_clearance_m = 0.0;
  double mean_obstacle_clearance_m = 0.0;
  /// Length and smoothness (as above) of the path before the optimisation stage: the sampling
  /// stage's simplified path and the straight segments. Equal to the above without optimisation.
  double seed_path_length = 0.0;
  double seed_smoothness = 0.0;
  int sampled_segments = 0;          ///< Segments planned by the sampler (not straight lines).
  std::int64_t valid_motions = 0;    ///< OMPL motion-validator checks that passed, all attempts.
  std::int64_t invalid_motions = 0;  ///< And that failed.
  double max_chain_error = 0.0;      ///< Largest closed-chain residual at a waypoint [m or rad].
  double goal_error = 0.0;           ///< Largest goal error at the end [m or rad].
  int waypoints = 0;
  int retries = 0;                   ///< Attempts beyond the first.
  /// Pick and place: the final configurations of the approach (IK solutions of the grasp or
  /// placement pose) whose straight approach was traced and planned to, the one used included;
  /// 0 for a step without an approach (PlanApproach, task_planner.cpp).
  int approach_candidates = 0;
  std::string optimizer;             ///< The algorithm used, or "none".
  std::string optimizer_outcome;     ///< "optimized", "seed kept: …", or "".
};

struct StepPlan {
  std::string action;  ///< "goto", "pick", "place", "move_joint", "release".
  PlanStatus status = PlanStatus::kSkipped;
  std::string message;
  /// Set when status is success. Its variable_names() name the step's variables (see above).
  std::optional<Trajectory> trajectory;
  std::vector<StepEvent> events;
  StepMetrics metrics;
  /// What is held during the step (object name, grasped link), empty if nothing.
  std::string held_object;
  std::string held_link;
  /// The goal, for the simulator's success check: an object joint value, or an object pose.
  std::string target_joint;  ///< "<object>/<joint>" (move_joint).
  double target_joint_value = 0.0;
  double target_tolerance = 0.0;
  std::optional<Eigen::Isometry3d> target_object_pose;  ///< X_WO (place).
  std::string target_container;  ///< "object/link" the placed object must end inside, or "".
};

/// One symbolic plan of a goal task, turned into steps and motion-planned.
struct GoalAttempt {
  std::vector<std::string> actions;  ///< The symbolic plan, e.g. "place(toy, cabinet/shelf)".
  std::vector<Step> steps;           ///< The steps derived from it, one per action.
  bool accepted = false;             ///< Every step was motion-planned.
  int failed_step = -1;              ///< The step that failed, or -1.
  /// Why it was rejected: the step, its status and the planner's message; empty if accepted.
  std::string reason;
  /// The fact the failure is recorded against, which the next attempts avoid, e.g.
  /// "in(toy, cabinet/shelf) at [0.9, 0, 0.552]" or "cabinet/door_hinge open at 1.6".
  std::string failed_fact;
};

/// How a goal task's steps were found (goal_planner.h).
struct GoalPlanning {
  std::string search;                      ///< "greedy" or "breadth_first".
  std::vector<std::string> initial_facts;  ///< Derived from the scene.
  std::vector<std::string> goal_facts;
  std::vector<GoalAttempt> attempts;  ///< In the order tried.
  /// The derived steps of the accepted attempt, else of the last one tried; PlanResult::steps
  /// plans these.
  std::vector<Step> steps;
  double symbolic_time_s = 0.0;  ///< Spent in the symbolic search, all attempts.
  /// Set when no symbolic plan was found: the search's message naming the unmet facts.
  std::string unreachable;
};

struct PlanResult {
  PlanStatus status = PlanStatus::kSuccess;
  std::string message;
  int failed_step = -1;  ///< Index of the first step that did not succeed, or -1.
  std::vector<StepPlan> steps;
  std::vector<std::string> warnings;
  double planning_time_s = 0.0;
  double sampling_time_s = 0.0;
  double optimization_time_s = 0.0;
  double duration_s = 0.0;  ///< Sum of the steps' trajectory durations.
  /// Set for a task with goals: the derived steps (which `steps` above plan) and the attempts.
  std::optional<GoalPlanning> goal_planning;
};

/// `task` with the steps a goal task's plan derived (GoalPlanning::steps) in place of its goals;
/// `task` itself when the plan has none. The simulator and the report read steps from this.
inline Task WithDerivedSteps(const Task& task, const PlanResult& plan) {
  Task out = task;
  if (plan.goal_planning && task.steps.empty()) {
    out.steps = plan.goal_planning->steps;
    out.goals.clear();
  }
  return out;
}

}  // namespace uamp::planner
