#pragma once

/// @file
/// Task-level goals: a task that states facts (Task::goals) instead of steps. The scene is read
/// into the symbolic domain (uamp/symbolic/domain.h), a symbolic plan is searched, each of its
/// actions becomes one step, and the steps are motion-planned by PlanTask. When a step fails, the
/// fact it was meant to make true is recorded with the value that failed (a place pose, a door's
/// opening value), and the next attempt uses the next value, or, when none is left, a symbolic plan
/// without that action; up to PlannerOptions::goal_attempts attempts within the task's time limit.
///
/// How the facts are known (proto/README.md, "Goals"):
///  - free objects: movable scene objects without joints. Each starts in the container whose region
///    holds its root (the container link's collision bounding box in the link frame, up to
///    ContainerSpec::height above its top), else on the object whose top (world bounding box) is
///    within [−0.03, +0.1] m below its root and whose footprint holds it, else at a start place of
///    its own.
///  - places: the declared containers (SceneObject::containers), the containers and surfaces the
///    goals name, and the surfaces the objects start on.
///  - joints: a container's closing joint has the levels "closed" (ContainerSpec::closed ± the
///    default joint tolerance), "open" (the value the motion planner accepts, tried from the
///    candidates: ContainerSpec::open if declared, then 0.8, 1.0, 0.6 of the range from `closed` to
///    the far limit, those that count as open) and, for a joint goal that is neither, the goal's
///    value.
///  - the goal: the task's facts, and hand_empty unless a fact is `held` (the robot lets go at the
///    end).
///  - place poses: the PlaceHint's pose; else samples in its region; else samples on the target
///    link's top surface (its centre first), the object resting on it, in its start orientation.
///
/// Thread safety: as PlanTask.

#include <string>
#include <vector>

#include "uamp/model/plan.h"
#include "uamp/model/task.h"
#include "uamp/planner/task_planner.h"
#include "uamp/symbolic/domain.h"

namespace uamp::planner {

inline constexpr int kPlaceSamples = 4;  ///< Sampled place poses tried per place action.
/// Fractions of a joint's range (from closed to the far limit) tried as its opening value, in
/// order.
inline constexpr double kOpeningFractions[] = {0.8, 1.0, 0.6};

/// The symbolic view of a goal task's scene and goals.
struct GoalDomain {
  symbolic::DomainSpec spec;
  std::vector<symbolic::GoalFact> goal;
  std::vector<std::string> goal_names;  ///< The goal facts as written in messages.
};

/// The symbolic domain of `task` (which has goals) in its start state. Throws std::invalid_argument
/// with a sentence naming the goal or object when the scene cannot express a goal (e.g. a joint
/// goal on a joint without a handle).
GoalDomain DeriveGoalDomain(const Task& task);

/// Plans a validated task with goals (Task::goals non-empty, Task::steps empty): PlanResult::steps
/// are the derived steps' plans, PlanResult::goal_planning says how they were found. A goal the
/// symbolic planner cannot reach gives status kInfeasible, a message naming the unmet facts and no
/// steps. Never throws for planning outcomes. PlanTask calls this for a task with goals.
PlanResult PlanGoalTask(const Task& task, const PlanningContext& context = {});

/// PlanGoalTask from `world` instead of the task's start (an execution's measured state; same
/// objects, same order as the task's start state): the facts are read from `world` (where the
/// objects are now, the joints' values, what the hand holds: a free object is `held`, an
/// articulated object's handle `holding` its joint), and the derived steps are planned by
/// PlanTaskFrom. Place poses keep each object's orientation at the task's start. A world whose
/// hand holds an articulated object none of whose joints a container or goal names gives
/// kInvalidTask.
PlanResult PlanGoalTaskFrom(const Task& task, const WorldState& world,
                            const PlanningContext& context = {});

}  // namespace uamp::planner
