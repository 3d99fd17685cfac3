#include "uamp/control/dynamics.h"

#include <Eigen/LU>

#include "uamp/model/math.h"

namespace uamp::control {

const char* PlatformDynamicsModelName(PlatformDynamicsModel model) {
  switch (model) {
    case PlatformDynamicsModel::kSimplified:
      return "simplified";
    case PlatformDynamicsModel::kRigidBody:
      return "rigid_body";
  }
  return "unknown";
}

PlatformAcceleration CalcPlatformAcceleration(PlatformDynamicsModel model, double mass,
                                              const Eigen::Vector3d& p_BC,
                                              const Eigen::Matrix3d& I_BO,
                                              const Eigen::Matrix3d& R_WB,
                                              const Eigen::Vector3d& w_BB, const Vector6d& u_B) {
  const Eigen::Vector3d g_B = R_WB.transpose() * Eigen::Vector3d(0.0, 0.0, -kGravity);
  const Eigen::Vector3d& w = w_BB;
  PlatformAcceleration acc;
  if (model == PlatformDynamicsModel::kSimplified) {
    acc.a_WB = R_WB * u_B.head<3>() / mass + Eigen::Vector3d(0.0, 0.0, -kGravity);
    const Eigen::Vector3d tau_g = mass * p_BC.cross(g_B);
    acc.dw_BB = I_BO.ldlt().solve(u_B.tail<3>() + tau_g - w.cross(I_BO * w));
    return acc;
  }
  // [m I, −m[c]×; m[c]×, J] [a_O; ω̇] = [u_f + m g_B − m ω×(ω×c); u_τ + m c×g_B − ω×Jω].
  const Eigen::Matrix3d C = planner::Skew(p_BC);
  Eigen::Matrix<double, 6, 6> K;
  K << mass * Eigen::Matrix3d::Identity(), -mass * C, mass * C, I_BO;
  Vector6d rhs;
  rhs.head<3>() = u_B.head<3>() + mass * g_B - mass * w.cross(w.cross(p_BC));
  rhs.tail<3>() = u_B.tail<3>() + mass * p_BC.cross(g_B) - w.cross(I_BO * w);
  const Vector6d x = K.partialPivLu().solve(rhs);
  acc.a_WB = R_WB * x.head<3>();
  acc.dw_BB = x.tail<3>();
  return acc;
}

Vector6d CalcPlatformWrench(PlatformDynamicsModel model, double mass, const Eigen::Vector3d& p_BC,
                            const Eigen::Matrix3d& I_BO, const Eigen::Matrix3d& R_WB,
                            const Eigen::Vector3d& w_BB, const Eigen::Vector3d& a_WB,
                            const Eigen::Vector3d& dw_BB) {
  const Eigen::Vector3d& w = w_BB;
  // a_O − g_B = R_WBᵀ (p̈ + g ẑ): the specific force the generators must produce.
  const Eigen::Vector3d specific = R_WB.transpose() * (a_WB + Eigen::Vector3d(0.0, 0.0, kGravity));
  Vector6d u;
  u.head<3>() = mass * specific;
  u.tail<3>() = I_BO * dw_BB + w.cross(I_BO * w) + mass * p_BC.cross(specific);
  if (model == PlatformDynamicsModel::kSimplified) {
    // τ_g = m c × g_B is cancelled, the coupling m c × a_O is not modelled.
    const Eigen::Vector3d g_B = R_WB.transpose() * Eigen::Vector3d(0.0, 0.0, -kGravity);
    u.tail<3>() = I_BO * dw_BB + w.cross(I_BO * w) - mass * p_BC.cross(g_B);
    return u;
  }
  u.head<3>() += mass * (dw_BB.cross(p_BC) + w.cross(w.cross(p_BC)));
  return u;
}

}  // namespace uamp::control
