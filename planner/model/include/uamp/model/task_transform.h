#pragma once

/// @file
/// A task moved rigidly: the same situation in another place and heading. Used to check that plans
/// and their outcomes do not depend on where a scene is or which way it faces (the invariance
/// tests and `uamp_invariance_bench`).

#include <Eigen/Geometry>

#include "uamp/model/task.h"

namespace uamp::planner {

/// `task` with its world re-expressed through X_NW (new world N from the old world W): the start
/// base pose, every scene object's pose, every goto goal and place target become X_NW · X; the
/// wind is turned with it; an explicit planner.workspace becomes the axis-aligned box around its
/// eight turned corners. Grasp frames (relative to a link), joint values and every option are kept.
/// Gravity is along −z in both worlds, so X_NW must keep z up: a rotation about z and any
/// translation. Throws std::invalid_argument when it does not (|R_NW(2,2) − 1| > 1e-9).
Task TransformTask(const Task& task, const Eigen::Isometry3d& X_NW);

/// X_NW of a translation by p_NW [m] after a turn by `yaw` [rad] about the old world's z axis.
Eigen::Isometry3d PlanarTransform(const Eigen::Vector3d& p_NW, double yaw);

}  // namespace uamp::planner
