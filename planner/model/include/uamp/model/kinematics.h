#pragma once

/// @file
/// Forward kinematics and Jacobians on a Model. Allocation-free after MakeKinematicsData():
/// the same data object can be reused for every query (one per thread).
///
/// Jacobian convention: 6 × num_positions, rows [v; ω] — the linear velocity of the point and the
/// angular velocity of its link, both in world axes — so that [v; ω] = J · q̇.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "uamp/model/model.h"

namespace uamp::planner {

/// Workspace and result of forward kinematics for one Model.
struct KinematicsData {
  std::vector<Eigen::Isometry3d> X_WL;  ///< Every link's pose in the world, by link index.
  std::vector<Eigen::Vector3d> axis_W;  ///< Every joint's axis in world axes, by joint index.
  std::vector<Eigen::Vector3d> p_WJ;    ///< Every joint frame's origin in world, by joint index.
  std::vector<double> joint_value;      ///< Every joint's value (mimic rule applied), by joint.
};

/// Allocates the workspace for `model` (which must be finalized).
KinematicsData MakeKinematicsData(const Model& model);

/// Values of every joint (mimic rule applied) from the configuration q (size num_positions).
/// Fixed joints get 0.
void CalcJointValues(const Model& model, const Eigen::Ref<const Eigen::VectorXd>& q,
                     std::vector<double>* joint_value);

/// Forward kinematics: the root link is placed at X_WR; q has size num_positions. Fills every
/// field of `data`. Does not allocate.
void CalcForwardKinematics(const Model& model, const Eigen::Isometry3d& X_WR,
                           const Eigen::Ref<const Eigen::VectorXd>& q, KinematicsData* data);

/// The joints on the path from the root to `link`, fixed ones included, root first.
std::vector<int> PathJoints(const Model& model, int link);

/// Forward kinematics of the joints in `path` only (PathJoints of a link): places the root at
/// X_WR and fills X_WL of the path's child links and axis_W, p_WJ, joint_value of its joints, as
/// CalcForwardKinematics would; the rest of `data` is left as it was. Enough for
/// CalcPoseResidual and the Jacobians of the path's last link. Does not allocate.
void CalcForwardKinematicsAlong(const Model& model, const Eigen::Isometry3d& X_WR,
                                const Eigen::Ref<const Eigen::VectorXd>& q,
                                const std::vector<int>& path, KinematicsData* data);

/// Geometric Jacobian of the point P fixed to `link` (p_LP in the link frame), after
/// CalcForwardKinematics. J must be 6 × num_positions; it is overwritten. Does not allocate.
void CalcPointJacobian(const Model& model, const KinematicsData& data, int link,
                       const Eigen::Vector3d& p_LP, Eigen::Ref<Eigen::MatrixXd> J);

/// As CalcPointJacobian, for a point given in world coordinates p_WP (fixed to `link`).
void CalcPointJacobianWorld(const Model& model, const KinematicsData& data, int link,
                            const Eigen::Vector3d& p_WP, Eigen::Ref<Eigen::MatrixXd> J);

/// Closed-chain (or pose-goal) residual of the frame of `link` (B) against a target pose:
///   h = W ⊙ PoseError(X_WB, X_WB_target)  ([Δp in world axes; log(R_tᵀ R) in target axes], math.h)
/// after CalcForwardKinematics. When `dh_dq` has 6 rows (and num_positions columns) it receives the
/// analytic Jacobian dh/dq; pass a 0 × 0 matrix to skip it. Does not allocate.
Eigen::Matrix<double, 6, 1> CalcPoseResidual(const Model& model, const KinematicsData& data,
                                             int link, const Eigen::Isometry3d& X_WB_target,
                                             const Eigen::Matrix<double, 6, 1>& weights,
                                             Eigen::Ref<Eigen::MatrixXd> dh_dq);

}  // namespace uamp::planner
