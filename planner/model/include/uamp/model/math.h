#pragma once

/// @file
/// Rotation and rigid-transform helpers shared by the planner, the controller and the simulator.
/// Angles in radians. Roll-pitch-yaw is URDF's fixed-axis convention: R = Rz(yaw) Ry(pitch) Rx(roll).

#include <Eigen/Geometry>

namespace uamp::planner {

/// The skew-symmetric matrix [v]× such that [v]× w = v × w.
Eigen::Matrix3d Skew(const Eigen::Vector3d& v);

/// Inverse of Skew for a skew-symmetric input (the "vee" map).
Eigen::Vector3d Vee(const Eigen::Matrix3d& S);

/// Rotation from fixed-axis roll-pitch-yaw (URDF convention): Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Matrix3d RotationFromRpy(const Eigen::Vector3d& rpy);

/// Roll-pitch-yaw of a rotation; pitch in [-π/2, π/2]. At pitch ±π/2 roll is set to 0.
Eigen::Vector3d RpyFromRotation(const Eigen::Matrix3d& R);

/// Exponential map so(3) → SO(3) (Rodrigues), exact for every angle.
Eigen::Matrix3d ExpSO3(const Eigen::Vector3d& omega);

/// Logarithm SO(3) → so(3): the rotation vector, angle in [0, π]. Numerically safe near 0 and π.
Eigen::Vector3d LogSO3(const Eigen::Matrix3d& R);

/// Inverse of SO(3)'s left Jacobian at rotation vector `omega`: d log(exp([δ]×) exp([ω]×)) / dδ at δ=0.
Eigen::Matrix3d LeftJacobianInverseSO3(const Eigen::Vector3d& omega);

/// Pose from a position and roll-pitch-yaw.
Eigen::Isometry3d PoseFromXyzRpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy);

/// 6-vector pose error of `X_actual` relative to `X_target`: [p_actual − p_target (world axes);
/// log(R_targetᵀ R_actual) (target axes)]. Zero iff the poses are equal.
Eigen::Matrix<double, 6, 1> PoseError(const Eigen::Isometry3d& X_actual,
                                      const Eigen::Isometry3d& X_target);

}  // namespace uamp::planner
