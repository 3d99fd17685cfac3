#include "reference.h"

#include <Eigen/Geometry>
#include <cmath>

namespace uamp::sim {

void ReferenceFromVirtualJoints(const BaseColumn& q, const BaseColumn& qd, const BaseColumn& qdd,
                                control::VehicleReference* reference) {
  reference->p_WB = q.head<3>();
  reference->v_WB = qd.head<3>();
  reference->a_WB = qdd.head<3>();
  const double theta = q[4], psi = q[5];
  reference->R_WB = (Eigen::AngleAxisd(q[3], Eigen::Vector3d::UnitX()) *
                     Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitY()) *
                     Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()))
                        .toRotationMatrix();
  const double ct = std::cos(theta), st = std::sin(theta), cp = std::cos(psi), sp = std::sin(psi);
  const Eigen::Vector3d c1(ct * cp, -ct * sp, st);
  const Eigen::Vector3d c2(sp, cp, 0.0);
  const Eigen::Vector3d c3(0.0, 0.0, 1.0);
  const double d_roll = qd[3], d_pitch = qd[4], d_yaw = qd[5];
  reference->w_BB = d_roll * c1 + d_pitch * c2 + d_yaw * c3;
  const Eigen::Vector3d dc1 = d_pitch * Eigen::Vector3d(-st * cp, st * sp, ct) +
                              d_yaw * Eigen::Vector3d(-ct * sp, -ct * cp, 0.0);
  const Eigen::Vector3d dc2 = d_yaw * Eigen::Vector3d(cp, -sp, 0.0);
  reference->dw_BB = qdd[3] * c1 + qdd[4] * c2 + qdd[5] * c3 + d_roll * dc1 + d_pitch * dc2;
}

}  // namespace uamp::sim
