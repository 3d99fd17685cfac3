#include "uamp/control/reference.h"

#include <stdexcept>
#include <string>
#include <utility>

#include "uamp/model/demand.h"
#include "uamp/model/plan_variables.h"
#include "uamp/model/vkc.h"

namespace uamp::control {

VehicleReference VehicleReferenceFromVirtualJoints(const Vector6d& q, const Vector6d& qd,
                                             const Vector6d& qdd) {
  VehicleReference r;
  r.p_WB = q.head<3>();
  r.v_WB = qd.head<3>();
  r.a_WB = qdd.head<3>();
  const Eigen::Matrix3d R1 = Eigen::AngleAxisd(q[3], Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Matrix3d R2 = Eigen::AngleAxisd(q[4], Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Matrix3d R3 = Eigen::AngleAxisd(q[5], Eigen::Vector3d::UnitZ()).toRotationMatrix();
  r.R_WB = R1 * R2 * R3;
  // The three revolute joints' axes in world: a1 = x, a2 = R1 y, a3 = R1 R2 z. ω_W = Σ a_k q̇_k and
  // ω̇_W = Σ a_k q̈_k + Σ ȧ_k q̇_k with ȧ_2 = ω_1 × a_2, ȧ_3 = (ω_1 + ω_2) × a_3.
  const Eigen::Vector3d a1 = Eigen::Vector3d::UnitX();
  const Eigen::Vector3d a2 = R1 * Eigen::Vector3d::UnitY();
  const Eigen::Vector3d a3 = R1 * R2 * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d w1 = a1 * qd[3], w2 = a2 * qd[4], w3 = a3 * qd[5];
  const Eigen::Vector3d w_W = w1 + w2 + w3;
  const Eigen::Vector3d dw_W = a1 * qdd[3] + a2 * qdd[4] + a3 * qdd[5] + w1.cross(w2) +
                               (w1 + w2).cross(w3);
  // d/dt(R_WBᵀ ω_W) = R_WBᵀ ω̇_W (the ω × ω term vanishes).
  r.w_BB = r.R_WB.transpose() * w_W;
  r.dw_BB = r.R_WB.transpose() * dw_W;
  return r;
}

TrajectoryReference::TrajectoryReference(std::shared_ptr<const planner::Trajectory> trajectory,
                                         const PlatformModel& platform)
    : trajectory_(std::move(trajectory)) {
  if (!trajectory_) throw std::invalid_argument("no trajectory");
  const planner::PlanVariableMap variables(trajectory_->variable_names());
  std::string missing;
  for (int k = 0; k < 6; ++k) {
    base_index_[k] = variables.base_variables()[k];
    if (base_index_[k] < 0) missing += std::string(" ") + planner::kVirtualBaseJointNames[k];
  }
  for (const ArmBody& body : platform.arm()) {
    arm_index_.push_back(variables.Find(body.joint_name));
    if (arm_index_.back() < 0) missing += " " + body.joint_name;
  }
  if (!missing.empty()) {
    throw std::invalid_argument("the trajectory lacks the variables" + missing);
  }
}

TrajectoryReferenceWorkspace TrajectoryReference::MakeWorkspace() const {
  const int n = trajectory_->num_variables();
  return {Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n)};
}

void TrajectoryReference::Sample(double t, TrajectoryReferenceWorkspace* ws, VehicleReference* base,
                                 Eigen::Ref<Eigen::VectorXd> q_arm,
                                 Eigen::Ref<Eigen::VectorXd> v_arm,
                                 Eigen::Ref<Eigen::VectorXd> a_arm) const {
  const int n_arm = static_cast<int>(arm_index_.size());
  UAMP_DEMAND(q_arm.size() == n_arm && v_arm.size() == n_arm && a_arm.size() == n_arm,
              "arm reference sizes");
  trajectory_->Evaluate(t, ws->q, ws->qd, ws->qdd);
  Vector6d q, qd, qdd;
  for (int k = 0; k < 6; ++k) {
    q[k] = ws->q[base_index_[k]];
    qd[k] = ws->qd[base_index_[k]];
    qdd[k] = ws->qdd[base_index_[k]];
  }
  *base = VehicleReferenceFromVirtualJoints(q, qd, qdd);
  for (int i = 0; i < n_arm; ++i) {
    q_arm[i] = ws->q[arm_index_[i]];
    v_arm[i] = ws->qd[arm_index_[i]];
    a_arm[i] = ws->qdd[arm_index_[i]];
  }
}

}  // namespace uamp::control
