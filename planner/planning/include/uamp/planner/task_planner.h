#pragma once

/// @file
/// Sequential task planning: each step of a task (task.h) is planned on its virtual kinematic
/// chain — sampling stage (OMPL) then optimisation stage (NLopt) then time parameterisation — and
/// the world state is carried from one step to the next.
///
/// Steps and the segments they are made of (every segment starts where the previous ended; the
/// ee frame E has +z along the approach):
///  - goto:       one free segment to the base and/or end-effector pose.
///  - pick:       free segment to the pre-grasp pose (E backed off `kApproachDistance` along −z,
///                gripper open); straight approach to the grasp pose; gripper closes; attach.
///                A free object (no joint between the grasped link and its root) is then lifted
///                straight up by `kLiftHeight`.
///  - place:      free segment to the pre-place pose (`kPlaceClearance` above the target, or, with
///                `straight`, `kStraightDistance` along the target's +z: the object then moves
///                along its own −z into place, as a bulb goes screw-first into its socket),
///                straight segment to the target; then (release = true) as `release` into the
///                `into` container.
///  - move_joint: one free segment on the closed-chain manifold until the joint reaches its target.
///  - release:    gripper opens; detach (re-parent to the world or a container); straight retreat
///                of E along −z by `retreat`.
/// A free segment followed by a straight one (pick's approach, place's final segment) is planned
/// backwards: final configurations are sampled first, the straight line is traced from each back
/// to the pre-pose, and the free segment goes to exactly where the traced line starts. Straight
/// lines are traced by IK with the arm frozen first (the vehicle carries the rigid arm along the
/// line), then with the whole chain. A candidate whose traced line is blocked (checked densely), or
/// whose free segment or straight segment fails, is set aside (the world and the step as before it)
/// and the next final configuration is tried, up to kApproachBatches × kApproachBatchSize; the
/// step's metrics.approach_candidates counts those planned to.
///
/// Frames: nothing assumes where the scene is or which way it faces. The virtual base's bounds are
/// the task's workspace (uamp/model/workspace.h) and its roll and yaw ranges are centred on the
/// start's; the base angles run on continuously over the task (WorldState::base_angles), so no
/// segment or step starts a whole turn away from where the previous one ended, and a start yaw
/// written as π or as −π plans alike. A continuous object joint's move_joint target is reached the
/// short way.
/// Contacts by design are allowed during the segments that make them: the hand against the object
/// being grasped or released during the approach, closing, opening and retreat; the held object and
/// the hand against whatever the object touches at the start of a lift or the end of a placement.
///
/// Determinism: the same task with the same planner seed gives the same plan in a fresh process
/// (see sampling.h for OMPL's process-global RNG).

#include <atomic>
#include <functional>
#include <string>

#include "uamp/model/plan.h"
#include "uamp/model/task.h"
#include "uamp/model/world.h"

namespace uamp::planner {

inline constexpr double kApproachDistance = 0.08;  ///< [m] pre-grasp back-off along E's −z.
inline constexpr double kLiftHeight = 0.05;        ///< [m] lift after grasping a free object.
inline constexpr double kPlaceClearance = 0.03;    ///< [m] pre-place height above the target.
inline constexpr double kStraightDistance = 0.06;  ///< [m] straight final segment of `place`.
inline constexpr int kAttemptsPerSegment = 4;      ///< Sampling/optimisation attempts (seeds).
/// A pick's or place's approach: IK solutions of the final pose sampled per batch, and batches at
/// most, before the step fails (each candidate's straight line is traced and planned to in turn).
inline constexpr int kApproachBatchSize = 8;
inline constexpr int kApproachBatches = 2;
/// Wall-clock cap of one segment's optimisation stage [s] (within the task's time limit). Its
/// budget is NLopt's evaluation count; reaching this cap first keeps the segment's OMPL path (the
/// step goes on; its optimizer_outcome says "seed kept: …"), as a failed solve does. A solve that
/// always needs longer (a scene of many convex mesh pieces: ~0.3 s per evaluation) keeps its seed on
/// every machine; only one that ends near the cap can differ between machines. A sanitizer build
/// multiplies this cap and the sampling stage's by 50 (kWallCapScale, task_planner.cpp), since it
/// plans ~35x slower.
inline constexpr double kOptimizerWallCap = 10.0;

struct PlanningContext {
  /// Set to true from another thread to stop; the result is then "cancelled".
  const std::atomic<bool>* cancel = nullptr;
  /// Called after each step (index, total); may be empty.
  std::function<void(int step, int total, const StepPlan& plan)> on_step;
  /// Called before each planned step with the world state it starts from (index, state); may be
  /// empty. A copy of the state and the task replan that step alone (PlanTaskStep).
  std::function<void(int step, const WorldState& world)> on_step_start;
};

/// Plans every step of a validated task; a task with goals (Task::goals) is planned by PlanGoalTask
/// (goal_planner.h), which derives its steps. Never throws for planning outcomes; a task that
/// cannot be set up (a model that fails to load) gives status kInvalidTask with the reason.
PlanResult PlanTask(const Task& task, const PlanningContext& context = {});

/// Plans every step of a validated task with steps (its goals are ignored) from `world` instead of
/// the task's start: the state an execution measured (same objects, same order as the task's
/// start state; InstantiateScene). A measured state may touch what the robot just worked on (the
/// hand at a table after a grasp slipped): the first segment allows the contacts its start is in
/// (every chain link within the safety distance of a scene body there) and moves away from them;
/// a start outside the limits is kInvalidStart. Seeds and time limit as PlanTask. Never throws
/// for planning outcomes; a world that does not fit the task gives kInvalidTask with the reason.
PlanResult PlanTaskFrom(const Task& task, const WorldState& world,
                        const PlanningContext& context = {});

/// Plans step `step` of a validated task alone, from `world` (the state PlanTask reported for it
/// through PlanningContext::on_step_start, or one derived from it: same objects, same order).
/// Seeds are those PlanTask would use for that step; the task's time limit applies to this step.
/// Never throws for planning outcomes: a task that cannot be set up, or a `step` out of range,
/// gives status kInvalidTask with the reason.
StepPlan PlanTaskStep(const Task& task, const WorldState& world, int step,
                      const PlanningContext& context = {});

}  // namespace uamp::planner
