#pragma once

/// @file
/// Whole-chain inverse kinematics: damped Gauss–Newton (Levenberg–Marquardt) on a stack of weighted
/// pose residuals (kinematics.h), inside the joint limits, with some variables held fixed. Used for
/// goal sampling (end-effector pose, object pose, object joint value with the chain closed), for
/// projecting onto the closed-chain manifold, and by the decoupled baseline.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "uamp/model/kinematics.h"
#include "uamp/model/model.h"

namespace uamp::planner {

/// Drive the frame of `link` to X_W_target; `weights` per axis [x y z rx ry rz] (0 = free).
struct PoseTarget {
  int link = -1;
  Eigen::Isometry3d X_W_target = Eigen::Isometry3d::Identity();
  Eigen::Matrix<double, 6, 1> weights = Eigen::Matrix<double, 6, 1>::Ones();
};

struct IkOptions {
  int max_iterations = 100;
  /// Converged when every weighted residual component is below this [m or rad].
  double tolerance = 1e-7;
  /// Levenberg–Marquardt damping λ² added to JᵀJ (scaled by the residual norm).
  double damping = 1e-6;
  /// Largest step per iteration, ‖Δx‖∞ [m or rad].
  double max_step = 0.3;
};

struct IkResult {
  bool converged = false;
  int iterations = 0;
  double residual = 0.0;  ///< Final max-abs weighted residual.
};

/// Reusable workspace for one model (one per thread).
struct IkWorkspace {
  explicit IkWorkspace(const Model& model);
  KinematicsData kinematics;
  Eigen::MatrixXd J;        // stacked Jacobian
  Eigen::VectorXd r;        // stacked residual
  Eigen::MatrixXd J_block;  // 6 × n
};

/// Solves for x (in place, starting from *x) so that every target holds. Variables with
/// `fixed[i]` true (size n, or empty for none) keep their value. Joint limits are respected by
/// clamping each step.
IkResult SolveIk(const Model& model, const std::vector<PoseTarget>& targets,
                 const std::vector<bool>& fixed, const IkOptions& options, Eigen::VectorXd* x,
                 IkWorkspace* workspace);

}  // namespace uamp::planner
