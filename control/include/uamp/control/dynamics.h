#pragma once

/// @file
/// Platform dynamics with the arm frozen at q_M, as the high-level controller models them. For the
/// controller's tests and as a reference for the simulator.
///   - kSimplified (seed paper, eq. 1–2): m p̈_O = R_WB u_f − m g ẑ,
///     J(q_M) ω̇ = u_τ + τ_g(q_M) − ω × J(q_M) ω, with J about O and τ_g = m c × R_WBᵀ(−g ẑ):
///     the coupling of a centre of mass c ≠ O between the two equations is neglected.
///   - kRigidBody: the exact Newton–Euler equations of the rigid platform about O,
///       m (a_O + ω̇ × c + ω × (ω × c)) = u_f + m g_B,
///       J_O ω̇ + ω × J_O ω + m c × a_O = u_τ + m c × g_B,
///     with a_O = R_WBᵀ p̈_O and g_B = R_WBᵀ(−g ẑ), all in B's axes.

#include <Eigen/Core>

#include "uamp/control/platform.h"

namespace uamp::control {

enum class PlatformDynamicsModel { kSimplified, kRigidBody };

/// "simplified", "rigid_body".
const char* PlatformDynamicsModelName(PlatformDynamicsModel model);

struct PlatformAcceleration {
  Eigen::Vector3d a_WB = Eigen::Vector3d::Zero();   ///< p̈_O in W [m/s²].
  Eigen::Vector3d dw_BB = Eigen::Vector3d::Zero();  ///< ω̇ of B in B's axes [rad/s²].
};

/// Accelerations under the body wrench u_B = [force; torque about O] (B's axes), for the mass
/// properties p_BC, I_BO (PlatformModel::CalcMassProperties) and mass m.
PlatformAcceleration CalcPlatformAcceleration(PlatformDynamicsModel model, double mass,
                                              const Eigen::Vector3d& p_BC,
                                              const Eigen::Matrix3d& I_BO,
                                              const Eigen::Matrix3d& R_WB,
                                              const Eigen::Vector3d& w_BB, const Vector6d& u_B);

/// The wrench that produces the accelerations a_WB, dw_BB (the inverse of the above).
Vector6d CalcPlatformWrench(PlatformDynamicsModel model, double mass, const Eigen::Vector3d& p_BC,
                            const Eigen::Matrix3d& I_BO, const Eigen::Matrix3d& R_WB,
                            const Eigen::Vector3d& w_BB, const Eigen::Vector3d& a_WB,
                            const Eigen::Vector3d& dw_BB);

}  // namespace uamp::control
