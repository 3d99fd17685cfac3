#include "uamp/model/kinematics.h"

#include <algorithm>

#include "uamp/model/demand.h"
#include "uamp/model/math.h"

namespace uamp::planner {

KinematicsData MakeKinematicsData(const Model& model) {
  UAMP_DEMAND(model.finalized(), "model must be finalized before kinematics");
  KinematicsData data;
  data.X_WL.assign(model.num_links(), Eigen::Isometry3d::Identity());
  data.axis_W.assign(model.num_joints(), Eigen::Vector3d::Zero());
  data.p_WJ.assign(model.num_joints(), Eigen::Vector3d::Zero());
  data.joint_value.assign(model.num_joints(), 0.0);
  return data;
}

namespace {

// The value of `joint` in configuration q: its coordinate, its mimic rule, or 0 (fixed).
double JointValue(const Model& model, const Joint& joint, const Eigen::Ref<const Eigen::VectorXd>& q) {
  if (joint.q_index >= 0) return q[joint.q_index];
  if (joint.mimic) {
    const Mimic& m = *joint.mimic;
    return m.multiplier * q[model.joints()[m.source_joint].q_index] + m.offset;
  }
  return 0.0;
}

// The pose of joint j's child link from its parent link's (already computed) pose and the joint's
// value; the joint's world axis and origin.
void UpdateJoint(const Joint& joint, int j, double value, KinematicsData* data) {
  const Eigen::Isometry3d X_WJ0 = data->X_WL[joint.parent_link] * joint.X_PJ;
  // The joint's axis and origin do not move with its own motion (rotation about the axis, or
  // translation along it).
  data->axis_W[j] = X_WJ0.linear() * joint.axis_J;
  data->p_WJ[j] = X_WJ0.translation();
  Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
  switch (joint.type) {
    case JointType::kFixed:
      break;
    case JointType::kRevolute:
    case JointType::kContinuous:
      motion.linear() = Eigen::AngleAxisd(value, joint.axis_J).toRotationMatrix();
      break;
    case JointType::kPrismatic:
      motion.translation() = joint.axis_J * value;
      break;
  }
  data->X_WL[joint.child_link] = X_WJ0 * motion * joint.X_JC;
}

}  // namespace

void CalcJointValues(const Model& model, const Eigen::Ref<const Eigen::VectorXd>& q,
                     std::vector<double>* joint_value) {
  UAMP_DEMAND(q.size() == model.num_positions(), "configuration has the wrong size");
  UAMP_DEMAND(static_cast<int>(joint_value->size()) == model.num_joints(), "workspace size");
  const auto& joints = model.joints();
  for (int j = 0; j < model.num_joints(); ++j) (*joint_value)[j] = JointValue(model, joints[j], q);
}

void CalcForwardKinematics(const Model& model, const Eigen::Isometry3d& X_WR,
                           const Eigen::Ref<const Eigen::VectorXd>& q, KinematicsData* data) {
  CalcJointValues(model, q, &data->joint_value);
  data->X_WL[model.root_link()] = X_WR;
  const auto& joints = model.joints();
  for (int j : model.joint_order()) UpdateJoint(joints[j], j, data->joint_value[j], data);
}

std::vector<int> PathJoints(const Model& model, int link) {
  std::vector<int> path;
  for (int l = link; model.links().at(l).parent_joint >= 0;) {
    const int j = model.links()[l].parent_joint;
    path.push_back(j);
    l = model.joints()[j].parent_link;
  }
  std::reverse(path.begin(), path.end());
  return path;
}

void CalcForwardKinematicsAlong(const Model& model, const Eigen::Isometry3d& X_WR,
                                const Eigen::Ref<const Eigen::VectorXd>& q,
                                const std::vector<int>& path, KinematicsData* data) {
  UAMP_DEMAND(q.size() == model.num_positions(), "configuration has the wrong size");
  data->X_WL[model.root_link()] = X_WR;
  const auto& joints = model.joints();
  for (int j : path) {
    const double value = JointValue(model, joints[j], q);
    data->joint_value[j] = value;
    UpdateJoint(joints[j], j, value, data);
  }
}

void CalcPointJacobianWorld(const Model& model, const KinematicsData& data, int link,
                            const Eigen::Vector3d& p_WP, Eigen::Ref<Eigen::MatrixXd> J) {
  UAMP_DEMAND(J.rows() == 6 && J.cols() == model.num_positions(), "Jacobian has the wrong size");
  J.setZero();
  const auto& joints = model.joints();
  for (int j : model.supporting_joints(link)) {
    const Joint& joint = joints[j];
    int column = joint.q_index;
    double scale = 1.0;
    if (joint.mimic) {
      column = joints[joint.mimic->source_joint].q_index;
      scale = joint.mimic->multiplier;
    }
    const Eigen::Vector3d& a = data.axis_W[j];
    if (joint.type == JointType::kPrismatic) {
      J.block<3, 1>(0, column) += scale * a;
    } else {
      J.block<3, 1>(0, column) += scale * a.cross(p_WP - data.p_WJ[j]);
      J.block<3, 1>(3, column) += scale * a;
    }
  }
}

void CalcPointJacobian(const Model& model, const KinematicsData& data, int link,
                       const Eigen::Vector3d& p_LP, Eigen::Ref<Eigen::MatrixXd> J) {
  CalcPointJacobianWorld(model, data, link, data.X_WL[link] * p_LP, J);
}

Eigen::Matrix<double, 6, 1> CalcPoseResidual(const Model& model, const KinematicsData& data,
                                             int link, const Eigen::Isometry3d& X_WB_target,
                                             const Eigen::Matrix<double, 6, 1>& weights,
                                             Eigen::Ref<Eigen::MatrixXd> dh_dq) {
  const Eigen::Isometry3d& X_WB = data.X_WL[link];
  const Eigen::Matrix<double, 6, 1> error = PoseError(X_WB, X_WB_target);
  const Eigen::Matrix<double, 6, 1> h = weights.cwiseProduct(error);
  if (dh_dq.rows() == 0) return h;
  CalcPointJacobianWorld(model, data, link, X_WB.translation(), dh_dq);
  // A world-frame rotation δθ of B changes log(R_tᵀ R) by J_l⁻¹(e) R_tᵀ δθ.
  const Eigen::Matrix3d D = LeftJacobianInverseSO3(error.tail<3>()) *
                            X_WB_target.linear().transpose();
  for (Eigen::Index c = 0; c < dh_dq.cols(); ++c) {
    const Eigen::Vector3d w = dh_dq.block<3, 1>(3, c);
    dh_dq.block<3, 1>(3, c) = weights.tail<3>().cwiseProduct(D * w);
    dh_dq.block<3, 1>(0, c) = weights.head<3>().cwiseProduct(dh_dq.block<3, 1>(0, c));
  }
  return h;
}

}  // namespace uamp::planner
