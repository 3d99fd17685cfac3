#include "uamp/model/vkc.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "uamp/model/demand.h"

namespace uamp::planner {
namespace {

bool Contains(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

double Unwrap(double angle, double near) {
  return angle + 2.0 * M_PI * std::round((near - angle) / (2.0 * M_PI));
}

// Builder state: the VKC model under construction plus what each of its joints and links stands for.
struct Builder {
  std::shared_ptr<Model> model = std::make_shared<Model>("vkc");
  std::vector<VkcVariable> joint_source;  // by VKC joint index (meaningful for movable joints)
  std::vector<VkcLink> link_source;       // by VKC link index
  // Mimic rules to set before Finalize: (VKC joint, VKC source joint, multiplier, offset).
  struct PendingMimic {
    int joint;
    int source;
    double multiplier;
    double offset;
  };
  std::vector<PendingMimic> mimics;

  int AddLink(Link link, VkcLink source) {
    link.parent_joint = -1;
    link.child_joints.clear();
    const int index = model->AddLink(std::move(link));
    link_source.push_back(source);
    return index;
  }
  int AddJoint(Joint joint, VkcVariable source) {
    joint.mimic.reset();
    joint.q_index = -1;
    const int index = model->AddJoint(std::move(joint));
    joint_source.push_back(source);
    return index;
  }
  // A joint locked at `value`: a fixed joint carrying the whole transform.
  int AddLocked(const Joint& original, int parent, int child, double value,
                const std::string& name) {
    Joint fixed;
    fixed.name = name;
    fixed.type = JointType::kFixed;
    fixed.parent_link = parent;
    fixed.child_link = child;
    fixed.X_PJ = JointTransform(original, value);
    fixed.passive = original.passive;
    return AddJoint(std::move(fixed), VkcVariable{});
  }
};

}  // namespace

BaseLimits BaseLimits::Default() {
  BaseLimits limits;
  limits.lower << -10.0, -10.0, -10.0, -2.0 * M_PI, -1.4, -2.0 * M_PI;
  limits.upper << 10.0, 10.0, 10.0, 2.0 * M_PI, 1.4, 2.0 * M_PI;
  return limits;
}

Eigen::Matrix<double, 6, 1> BaseConfigurationFromPose(const Eigen::Isometry3d& X_WB,
                                                      const Eigen::Matrix<double, 6, 1>& near) {
  // R = Rx(a) Ry(b) Rz(c): R(0,2) = sin b, R(1,2) = −sin a cos b, R(2,2) = cos a cos b,
  // R(0,1) = −cos b sin c, R(0,0) = cos b cos c.
  const Eigen::Matrix3d& R = X_WB.linear();
  Eigen::Matrix<double, 6, 1> x;
  x.head<3>() = X_WB.translation();
  const double sin_b = std::clamp(R(0, 2), -1.0, 1.0);
  const double b = std::asin(sin_b);
  double a = 0.0;
  double c = 0.0;
  if (std::abs(sin_b) > 1.0 - 1e-12) {
    // Gimbal lock: only a ± c is defined (R(1,0) = sin(a ± c), R(1,1) = cos(a ± c)); keep c.
    const double sum = std::atan2(R(1, 0), R(1, 1));
    c = near[5];
    a = sin_b > 0.0 ? sum - c : sum + c;
  } else {
    a = std::atan2(-R(1, 2), R(2, 2));
    c = std::atan2(-R(0, 1), R(0, 0));
  }
  x[3] = Unwrap(a, near[3]);
  x[4] = b;
  x[5] = Unwrap(c, near[5]);
  return x;
}

Eigen::Isometry3d PoseFromBaseConfiguration(const Eigen::Ref<const Eigen::VectorXd>& base) {
  UAMP_DEMAND(base.size() >= 6, "a base configuration has six entries");
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = base.head<3>();
  X.linear() = (Eigen::AngleAxisd(base[3], Eigen::Vector3d::UnitX()) *
                Eigen::AngleAxisd(base[4], Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(base[5], Eigen::Vector3d::UnitZ()))
                   .toRotationMatrix();
  return X;
}

Vkc Vkc::Build(const ChainRobot& robot, const Eigen::Ref<const Eigen::VectorXd>& robot_q,
               const std::vector<Attachment>& attachments, const BaseLimits& base_limits,
               bool hold_gripper, const std::vector<std::string>& frozen_joints) {
  if (!robot.model || !robot.model->finalized()) {
    throw std::invalid_argument("the VKC needs a finalized robot model");
  }
  const Model& R = *robot.model;
  if (robot_q.size() != R.num_positions()) {
    throw std::invalid_argument("robot configuration has " + std::to_string(robot_q.size()) +
                                " values, the robot has " + std::to_string(R.num_positions()));
  }
  Builder b;
  Vkc vkc;

  // 1. Virtual base links.
  const char* kBaseLinkNames[] = {"world", "base_x_link", "base_y_link", "base_z_link",
                                  "base_roll_link", "base_pitch_link"};
  for (const char* name : kBaseLinkNames) b.AddLink(Link{.name = name}, VkcLink{});

  // 2. Robot links (names kept) and joints.
  std::vector<int> robot_link(R.num_links());
  for (int l = 0; l < R.num_links(); ++l) {
    robot_link[l] = b.AddLink(R.link(l), VkcLink{VkcLink::Source::kRobot, -1, l});
  }
  for (int i = 0; i < 6; ++i) {
    Joint joint;
    joint.name = kVirtualBaseJointNames[i];
    joint.type = i < 3 ? JointType::kPrismatic : JointType::kRevolute;
    joint.axis_J = Eigen::Vector3d::Unit(i % 3);
    joint.parent_link = i;
    joint.child_link = i < 5 ? i + 1 : robot_link[R.root_link()];
    joint.limits = {base_limits.lower[i], base_limits.upper[i], 0.0, 0.0};
    b.AddJoint(joint, VkcVariable{VkcVariable::Source::kBase, -1, i, i, 1.0});
  }

  for (const std::string& name : robot.arm_joints) {
    if (!R.FindJoint(name)) throw std::invalid_argument("robot has no arm joint '" + name + "'");
  }
  if (!robot.gripper_joint.empty() && !R.FindJoint(robot.gripper_joint)) {
    throw std::invalid_argument("robot has no gripper joint '" + robot.gripper_joint + "'");
  }
  std::vector<double> robot_values(R.num_joints());
  CalcJointValues(R, robot_q, &robot_values);
  auto robot_movable = [&](int j) {
    const Joint& joint = R.joint(j);
    if (joint.type == JointType::kFixed || joint.passive) return false;
    return joint.name == robot.gripper_joint || Contains(robot.arm_joints, joint.name);
  };
  std::vector<int> robot_joint_in_vkc(R.num_joints(), -1);
  for (int j = 0; j < R.num_joints(); ++j) {
    const Joint& joint = R.joint(j);
    const bool movable =
        joint.mimic ? robot_movable(joint.mimic->source_joint) : robot_movable(j);
    const int parent = robot_link[joint.parent_link];
    const int child = robot_link[joint.child_link];
    if (movable) {
      Joint copy = joint;
      copy.parent_link = parent;
      copy.child_link = child;
      const bool frozen = std::find(frozen_joints.begin(), frozen_joints.end(), joint.name) !=
                          frozen_joints.end();
      if ((hold_gripper && joint.name == robot.gripper_joint) || frozen) {
        copy.limits.lower = copy.limits.upper = robot_values[j];
      }
      robot_joint_in_vkc[j] = b.AddJoint(
          copy, VkcVariable{VkcVariable::Source::kRobot, -1, j, joint.q_index, 1.0});
    } else {
      robot_joint_in_vkc[j] = b.AddLocked(joint, parent, child, robot_values[j], joint.name);
    }
  }
  for (int j = 0; j < R.num_joints(); ++j) {
    const Joint& joint = R.joint(j);
    if (joint.mimic && b.model->joint(robot_joint_in_vkc[j]).type != JointType::kFixed) {
      b.mimics.push_back({robot_joint_in_vkc[j], robot_joint_in_vkc[joint.mimic->source_joint],
                          joint.mimic->multiplier, joint.mimic->offset});
    }
  }
  const auto ee = R.FindLink(robot.end_effector_link);
  if (!ee) {
    throw std::invalid_argument("robot has no end-effector link '" + robot.end_effector_link +
                                "'");
  }
  vkc.end_effector_link_ = robot_link[*ee];
  vkc.base_link_ = robot_link[R.root_link()];
  vkc.tip_link_ = vkc.end_effector_link_;

  // 3-5. Attachments.
  vkc.object_link_index_.resize(attachments.size());
  for (std::size_t k = 0; k < attachments.size(); ++k) {
    const Attachment& a = attachments[k];
    const int ak = static_cast<int>(k);
    if (!a.model || !a.model->finalized()) {
      throw std::invalid_argument("attachment '" + a.object_name + "' has no finalized model");
    }
    const Model& O = *a.model;
    if (a.grasped_link < 0 || a.grasped_link >= O.num_links()) {
      throw std::invalid_argument("attachment '" + a.object_name + "': grasped link out of range");
    }
    if (a.q.size() != O.num_positions()) {
      throw std::invalid_argument("attachment '" + a.object_name + "' has " +
                                  std::to_string(a.q.size()) + " joint values, its model has " +
                                  std::to_string(O.num_positions()));
    }
    if (a.X_WB_fixed && k + 1 != attachments.size()) {
      throw std::invalid_argument("attachment '" + a.object_name +
                                  "' closes a chain but is not the last one held");
    }
    int tip = vkc.tip_link_;
    if (!a.attach_to.empty()) {
      const auto found = b.model->FindLink(a.attach_to);
      if (!found) {
        throw std::invalid_argument("attachment '" + a.object_name + "': no link '" + a.attach_to +
                                    "' to attach to");
      }
      tip = *found;
    }
    for (const std::string& name : a.movable_joints) {
      if (!O.FindJoint(name)) {
        throw std::invalid_argument("object '" + a.object_name + "' has no joint '" + name + "'");
      }
    }

    std::vector<int>& object_link = vkc.object_link_index_[k];
    object_link.assign(O.num_links(), -1);
    for (int l = 0; l < O.num_links(); ++l) {
      Link link = O.link(l);
      link.name = a.object_name + "/" + link.name;
      object_link[l] = b.AddLink(std::move(link), VkcLink{VkcLink::Source::kObject, ak, l});
    }
    Joint attach;
    attach.name = "attach/" + a.object_name;
    attach.type = JointType::kFixed;
    attach.parent_link = tip;
    attach.child_link = object_link[a.grasped_link];
    attach.X_PJ = a.X_TL;
    b.AddJoint(attach, VkcVariable{});

    std::vector<double> object_values(O.num_joints());
    CalcJointValues(O, a.q, &object_values);
    // Joints on the path from L to the root are traversed child → parent: inverted.
    const std::vector<int> path = O.PathToAncestor(a.grasped_link, O.root_link());
    auto inverted = [&](int j) { return std::find(path.begin(), path.end(), j) != path.end(); };
    auto object_movable = [&](int j) {
      return O.joint(j).type != JointType::kFixed && Contains(a.movable_joints, O.joint(j).name);
    };
    for (int j = 0; j < O.num_joints(); ++j) {
      if (object_movable(j) && !inverted(j)) {
        throw std::invalid_argument("object '" + a.object_name + "': joint '" + O.joint(j).name +
                                    "' is not between the grasped link and the object's base, "
                                    "so holding the object cannot move it");
      }
    }
    std::vector<int> object_joint_in_vkc(O.num_joints(), -1);
    std::vector<double> object_sign(O.num_joints(), 1.0);
    for (int j = 0; j < O.num_joints(); ++j) {
      const Joint& joint = O.joint(j);
      const std::string name = a.object_name + "/" + joint.name;
      const bool flip = inverted(j);
      const int parent = object_link[flip ? joint.child_link : joint.parent_link];
      const int child = object_link[flip ? joint.parent_link : joint.child_link];
      const bool movable =
          joint.mimic ? object_movable(joint.mimic->source_joint) : object_movable(j);
      if (!movable) {
        if (flip) {
          // Locked and inverted: a fixed joint carrying X_CP = X_PC(q)⁻¹.
          Joint locked;
          locked.name = name;
          locked.type = JointType::kFixed;
          locked.parent_link = parent;
          locked.child_link = child;
          locked.X_PJ = JointTransform(joint, object_values[j]).inverse();
          object_joint_in_vkc[j] = b.AddJoint(std::move(locked), VkcVariable{});
        } else {
          object_joint_in_vkc[j] = b.AddLocked(joint, parent, child, object_values[j], name);
        }
        continue;
      }
      Joint copy = joint;
      copy.name = name;
      copy.parent_link = parent;
      copy.child_link = child;
      if (flip) {
        copy.X_PJ = joint.X_JC.inverse();
        copy.X_JC = joint.X_PJ.inverse();
        copy.limits.lower = -joint.limits.upper;
        copy.limits.upper = -joint.limits.lower;
        object_sign[j] = -1.0;
      }
      object_joint_in_vkc[j] = b.AddJoint(
          copy, VkcVariable{VkcVariable::Source::kObject, ak, j, joint.q_index, object_sign[j]});
    }
    for (int j = 0; j < O.num_joints(); ++j) {
      const Joint& joint = O.joint(j);
      if (!joint.mimic || b.model->joint(object_joint_in_vkc[j]).type == JointType::kFixed) {
        continue;
      }
      // q'_j = s_j (m q_src + o) with q_src = s_src x_src.
      const int src = joint.mimic->source_joint;
      b.mimics.push_back({object_joint_in_vkc[j], object_joint_in_vkc[src],
                          object_sign[j] * object_sign[src] * joint.mimic->multiplier,
                          object_sign[j] * joint.mimic->offset});
    }
    vkc.tip_link_ = object_link[a.grasped_link];
    if (a.X_WB_fixed) {
      vkc.closed_chain_ = ClosedChain{object_link[O.root_link()], *a.X_WB_fixed, a.chain_weights};
    }
  }

  for (const Builder::PendingMimic& m : b.mimics) {
    b.model->mutable_joint(m.joint).mimic = Mimic{m.source, m.multiplier, m.offset};
  }
  b.model->Finalize();
  vkc.model_ = b.model;
  vkc.links_ = b.link_source;
  for (int i = 0; i < b.model->num_positions(); ++i) {
    const VkcVariable& v = b.joint_source[b.model->position_joint(i)];
    vkc.variables_.push_back(v);
    switch (v.source) {
      case VkcVariable::Source::kBase:
        vkc.base_variables_.push_back(i);
        break;
      case VkcVariable::Source::kRobot:
        vkc.robot_variables_.push_back(i);
        break;
      case VkcVariable::Source::kObject:
        vkc.object_variables_.push_back(i);
        break;
    }
  }
  return vkc;
}

int Vkc::ObjectLink(int attachment, int object_link) const {
  return object_link_index_.at(attachment).at(object_link);
}

Eigen::VectorXd Vkc::ToConfiguration(const Eigen::Isometry3d& X_W_base,
                                     const Eigen::Ref<const Eigen::VectorXd>& robot_q,
                                     const std::vector<Eigen::VectorXd>& object_q,
                                     const Eigen::Vector3d& base_angles_near) const {
  UAMP_DEMAND(object_q.size() == object_link_index_.size(), "one joint vector per attachment");
  Eigen::VectorXd x(num_positions());
  Eigen::Matrix<double, 6, 1> near = Eigen::Matrix<double, 6, 1>::Zero();
  near.tail<3>() = base_angles_near;
  const Eigen::Matrix<double, 6, 1> base = BaseConfigurationFromPose(X_W_base, near);
  for (int i = 0; i < num_positions(); ++i) {
    const VkcVariable& v = variables_[i];
    switch (v.source) {
      case VkcVariable::Source::kBase:
        x[i] = base[v.source_q];
        break;
      case VkcVariable::Source::kRobot:
        x[i] = robot_q[v.source_q];
        break;
      case VkcVariable::Source::kObject:
        x[i] = v.sign * object_q[v.attachment][v.source_q];
        break;
    }
  }
  return x;
}

void Vkc::FromConfiguration(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::VectorXd* robot_q,
                            std::vector<Eigen::VectorXd>* object_q) const {
  UAMP_DEMAND(x.size() == num_positions(), "configuration has the wrong size");
  for (int i = 0; i < num_positions(); ++i) {
    const VkcVariable& v = variables_[i];
    if (v.source == VkcVariable::Source::kRobot && robot_q) {
      (*robot_q)[v.source_q] = x[i];
    } else if (v.source == VkcVariable::Source::kObject && object_q) {
      (*object_q)[v.attachment][v.source_q] = v.sign * x[i];
    }
  }
}

}  // namespace uamp::planner
