#pragma once

/// @file
/// Where a task's vehicle may fly: the box its base frame stays in (the translation bounds of the
/// VKC's virtual base) and the angle ranges of the base's roll and yaw. Both come from the task,
/// not from constants, so that a scene planned at the origin plans the same when it is moved by a
/// kilometre or turned about z.
///
/// The box is the task's planner.workspace when set; otherwise it is derived: the axis-aligned
/// bounding box of the start base position, every goal position (goto base and end-effector
/// goals, place targets) and every collision shape of every scene object at its start state
/// (each shape as its bounding sphere), grown by kWorkspaceMargin on every side, and kept within
/// ±kMaxWorkspaceCoordinate (a start 1e300 m away is then outside the base's limits).
///
/// Frames and units as in task.h: W the world (z up), metres and radians.

#include <Eigen/Core>
#include <vector>

#include "uamp/model/task.h"
#include "uamp/model/vkc.h"
#include "uamp/model/world.h"

namespace uamp::planner {

/// A position the workspace must contain, and where the task states it.
struct WorkspacePoint {
  enum class Source { kStart, kObject, kGotoBase, kGotoEndEffector, kPlaceTarget };
  Source source = Source::kStart;
  /// kObject: the index in Task::scene; the steps' sources: the index in Task::steps; kStart: -1.
  int index = -1;
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
};

/// The start base position, every scene object's origin and every goal position of `task`, in
/// that order (objects in scene order, goals in step order).
std::vector<WorkspacePoint> WorkspacePoints(const Task& task);

/// The workspace of `task` with its scene objects in `objects` (their models and start states,
/// e.g. InstantiateScene's): task.planner.workspace when set, else the derived box (see the file
/// comment). The derived box always has a positive extent on every axis.
WorkspaceBox TaskWorkspace(const Task& task, const std::vector<ObjectState>& objects);

/// The virtual base's limits for a vehicle flying in `box` that starts with the base angles
/// `start_angles` [roll, pitch, yaw]: x, y, z within the box; roll and yaw within ±2π of their
/// start values (a full turn either way before a bound, wherever the start points); pitch ±1.4 rad
/// as BaseLimits::Default.
BaseLimits TaskBaseLimits(const WorkspaceBox& box, const Eigen::Vector3d& start_angles);

/// The base angles [roll, pitch, yaw] of the pose X_WB (BaseConfigurationFromPose's) with roll
/// and yaw in (−π, π]: one value per attitude, so that writing a start yaw as π or as −π gives the
/// same configuration.
Eigen::Vector3d CanonicalBaseAngles(const Eigen::Isometry3d& X_WB);

}  // namespace uamp::planner
