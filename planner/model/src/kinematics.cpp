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

// True when X is exactly the identity (the common X_JC of URDF joints, and X_PJ of the virtual
// base's joints).
bool IsIdentity(const Eigen::Isometry3d& X) {
  const double* a = X.data();
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 3; ++r) {
      if (a[4 * c + r] != (r == c ? 1.0 : 0.0)) return false;
    }
  }
  return true;
}

// X_AC = X_AB · X_BC, with the very expressions of Eigen's Isometry product (so the same
// arithmetic, coefficient for coefficient), written straight into the output.
void Compose(const Eigen::Isometry3d& X_AB, const Eigen::Isometry3d& X_BC,
             Eigen::Isometry3d* X_AC) {
  X_AC->linear() = X_AB.linear() * X_BC.linear();
  X_AC->translation() = X_AB.linear() * X_BC.translation() + X_AB.translation();
  X_AC->makeAffine();
}

// The pose of joint j's child link from its parent link's (already computed) pose and the joint's
// value; the joint's world axis and origin. X_WC = X_WP · X_PJ · M(q) · X_JC, evaluated left to
// right; a factor that is exactly the identity (or, for a rotation, a translation part that is
// exactly zero) is skipped: multiplying by it returns the other factor unchanged (up to the sign
// of a zero), so the poses are those of the full product at a fraction of its cost.
void UpdateJoint(const Joint& joint, int j, double value, KinematicsData* data) {
  Eigen::Isometry3d& X_WC = data->X_WL[joint.child_link];
  const Eigen::Isometry3d& X_WP = data->X_WL[joint.parent_link];
  const bool moves = joint.type != JointType::kFixed;
  const bool child_offset = !IsIdentity(joint.X_JC);
  // X_WM = X_WP · X_PJ · M(q), built in X_WC unless X_JC still follows.
  Eigen::Isometry3d scratch;
  Eigen::Isometry3d& X_WM = child_offset ? scratch : X_WC;
  Eigen::Isometry3d X_WJ0_storage;
  const Eigen::Isometry3d* X_WJ0 = &X_WP;
  if (!IsIdentity(joint.X_PJ)) {
    Compose(X_WP, joint.X_PJ, moves ? &X_WJ0_storage : &X_WM);
    X_WJ0 = moves ? &X_WJ0_storage : &X_WM;
  } else if (!moves) {
    X_WM = X_WP;
  }
  // The joint's axis and origin do not move with its own motion (rotation about the axis, or
  // translation along it).
  data->axis_W[j] = X_WJ0->linear() * joint.axis_J;
  data->p_WJ[j] = X_WJ0->translation();
  if (moves) {
    Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
    if (joint.type == JointType::kPrismatic) {
      motion.translation() = joint.axis_J * value;
      X_WM.linear() = X_WJ0->linear();
      X_WM.translation() = X_WJ0->linear() * motion.translation() + X_WJ0->translation();
    } else {  // revolute, continuous: M(q) has no translation
      motion.linear() = Eigen::AngleAxisd(value, joint.axis_J).toRotationMatrix();
      X_WM.linear() = X_WJ0->linear() * motion.linear();
      X_WM.translation() = X_WJ0->translation();
    }
    X_WM.makeAffine();
  }
  if (child_offset) Compose(X_WM, joint.X_JC, &X_WC);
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
