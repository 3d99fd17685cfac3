#pragma once

/// @file
/// The scene of a task: the robot as the chain needs it, every object's model and the world state
/// before the first step. The planner, the simulator and the report build their worlds with this
/// one function, so they start from the same models and the same state.
///
/// Frames and units as in task.h: W the world, B the robot's base (body) frame, O an object's root.

#include <string>
#include <vector>

#include "uamp/model/plan_variables.h"
#include "uamp/model/task.h"
#include "uamp/model/vkc.h"
#include "uamp/model/world.h"

namespace uamp::planner {

/// A task's robot, models and start state.
struct SceneInstance {
  /// The robot model with its end-effector link (never empty), gripper joint and arm joints.
  ChainRobot robot;
  /// The state before the first step: X_W_base = the start base pose X_WB; robot_q = the model's
  /// home values overridden by the start joints; one ObjectState per scene object, in Task::scene
  /// order (model, q = home overridden by the object's joints, parent the world, X_P_root = X_WO,
  /// movable); nothing held; base_angles = CanonicalBaseAngles(X_WB); base_limits =
  /// TaskBaseLimits(TaskWorkspace(task, objects), base_angles) (workspace.h).
  WorldState start;
  /// What the plan result reports before anything else, in this order: the robot URDF's import
  /// warnings (when the task did not carry the model), the task's own warnings, then each URDF
  /// object's import warnings prefixed "<object>: " (when the task did not carry its model).
  std::vector<std::string> warnings;

  /// The map of a trajectory's variables `names` onto `robot` and `start.objects`. The object
  /// models do not change from step to step, so it holds for every step of the task.
  PlanVariableMap MapPlanVariables(std::vector<std::string> names) const;
};

/// The scene of `task`. Models the task carries (RobotSpec::model, SceneObject::model, a mesh
/// object's mesh) are shared, not copied; a missing one is imported from its URDF or mesh file.
/// The declared end-effector link, gripper joint and arm joints are the task's, each falling back
/// to the robot URDF's `<uamp .../>` declaration when empty and the model is imported here.
/// Start joints of a scene object that the object's model lacks are ignored (the task parser has
/// checked them).
/// Throws std::invalid_argument when the robot declares no end-effector link or a start joint is
/// no non-fixed, non-mimic joint of the robot; UrdfError or MeshError (model_io) when a model must be
/// imported and cannot be. Thread-safe.
SceneInstance InstantiateScene(const Task& task);

}  // namespace uamp::planner
