#include "uamp/model/model.h"

#include <algorithm>
#include <limits>
#include <stdexcept>

#include "uamp/model/demand.h"

namespace uamp::planner {

const char* JointTypeName(JointType type) {
  switch (type) {
    case JointType::kFixed:
      return "fixed";
    case JointType::kRevolute:
      return "revolute";
    case JointType::kContinuous:
      return "continuous";
    case JointType::kPrismatic:
      return "prismatic";
  }
  return "unknown";
}

Eigen::Isometry3d JointTransform(const Joint& joint, double q) {
  Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
  switch (joint.type) {
    case JointType::kFixed:
      break;
    case JointType::kRevolute:
    case JointType::kContinuous:
      motion.linear() = Eigen::AngleAxisd(q, joint.axis_J).toRotationMatrix();
      break;
    case JointType::kPrismatic:
      motion.translation() = joint.axis_J * q;
      break;
  }
  return joint.X_PJ * motion * joint.X_JC;
}

void Model::RequireMutable() const {
  if (finalized_) throw std::logic_error("model '" + name_ + "' is finalized and immutable");
}

int Model::AddLink(Link link) {
  RequireMutable();
  if (link.name.empty()) throw std::invalid_argument("a link needs a name");
  if (FindLink(link.name)) {
    throw std::invalid_argument("duplicate link name '" + link.name + "' in model '" + name_ + "'");
  }
  link.parent_joint = -1;
  link.child_joints.clear();
  links_.push_back(std::move(link));
  return static_cast<int>(links_.size()) - 1;
}

int Model::AddJoint(Joint joint) {
  RequireMutable();
  if (joint.name.empty()) throw std::invalid_argument("a joint needs a name");
  if (FindJoint(joint.name)) {
    throw std::invalid_argument("duplicate joint name '" + joint.name + "' in model '" + name_ +
                                "'");
  }
  const int n = num_links();
  if (joint.parent_link < 0 || joint.parent_link >= n || joint.child_link < 0 ||
      joint.child_link >= n) {
    throw std::invalid_argument("joint '" + joint.name + "' names a link that does not exist");
  }
  if (joint.parent_link == joint.child_link) {
    throw std::invalid_argument("joint '" + joint.name + "' joins link '" +
                                links_[joint.parent_link].name + "' to itself");
  }
  Link& child = links_[joint.child_link];
  if (child.parent_joint >= 0) {
    throw std::invalid_argument("link '" + child.name + "' has two parent joints ('" +
                                joints_[child.parent_joint].name + "' and '" + joint.name + "')");
  }
  // A cycle would arise if the child is an ancestor of the parent.
  for (int l = joint.parent_link; l >= 0;) {
    if (l == joint.child_link) {
      throw std::invalid_argument("joint '" + joint.name + "' closes a kinematic loop through '" +
                                  child.name + "'");
    }
    const int pj = links_[l].parent_joint;
    l = pj >= 0 ? joints_[pj].parent_link : -1;
  }
  if (joint.type != JointType::kFixed) {
    const double norm = joint.axis_J.norm();
    if (!(norm > 1e-12) || !std::isfinite(norm)) {
      throw std::invalid_argument("joint '" + joint.name + "' has a zero or non-finite axis");
    }
    joint.axis_J /= norm;
  }
  if (joint.type == JointType::kContinuous) {
    joint.limits.lower = -std::numeric_limits<double>::infinity();
    joint.limits.upper = std::numeric_limits<double>::infinity();
  } else if (joint.type != JointType::kFixed && joint.limits.lower > joint.limits.upper) {
    throw std::invalid_argument("joint '" + joint.name + "' has lower limit above upper limit");
  }
  const int index = static_cast<int>(joints_.size());
  child.parent_joint = index;
  links_[joint.parent_link].child_joints.push_back(index);
  joints_.push_back(std::move(joint));
  return index;
}

void Model::Finalize() {
  RequireMutable();
  if (links_.empty()) throw std::invalid_argument("model '" + name_ + "' has no links");
  root_link_ = -1;
  for (int i = 0; i < num_links(); ++i) {
    if (links_[i].parent_joint < 0) {
      if (root_link_ >= 0) {
        throw std::invalid_argument("model '" + name_ + "' has more than one root link ('" +
                                    links_[root_link_].name + "' and '" + links_[i].name + "')");
      }
      root_link_ = i;
    }
  }
  if (root_link_ < 0) throw std::invalid_argument("model '" + name_ + "' has no root link");

  // Breadth-first from the root: parents before children.
  joint_order_.clear();
  depth_.assign(links_.size(), -1);
  std::vector<int> queue{root_link_};
  depth_[root_link_] = 0;
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const int l = queue[head];
    for (int j : links_[l].child_joints) {
      joint_order_.push_back(j);
      const int c = joints_[j].child_link;
      depth_[c] = depth_[l] + 1;
      queue.push_back(c);
    }
  }
  if (queue.size() != links_.size()) {
    throw std::invalid_argument("model '" + name_ + "' has links not connected to the root");
  }

  for (const Joint& joint : joints_) {
    if (joint.mimic) {
      const int s = joint.mimic->source_joint;
      if (s < 0 || s >= num_joints() || joints_[s].mimic || joints_[s].type == JointType::kFixed) {
        throw std::invalid_argument("joint '" + joint.name +
                                    "' mimics a joint that is missing, fixed or itself a mimic");
      }
    }
  }

  num_positions_ = 0;
  position_joints_.clear();
  for (int j : joint_order_) {
    Joint& joint = joints_[j];
    if (joint.type == JointType::kFixed || joint.mimic) {
      joint.q_index = -1;
    } else {
      joint.q_index = num_positions_++;
      position_joints_.push_back(j);
    }
  }

  supporting_.assign(links_.size(), {});
  for (int j : joint_order_) {
    const Joint& joint = joints_[j];
    std::vector<int> s = supporting_[joint.parent_link];
    if (joint.type != JointType::kFixed) s.push_back(j);
    supporting_[joint.child_link] = std::move(s);
  }
  finalized_ = true;
}

std::vector<std::string> Model::PositionNames() const {
  std::vector<std::string> names;
  names.reserve(position_joints_.size());
  for (int j : position_joints_) names.push_back(joints_[j].name);
  return names;
}

Eigen::VectorXd Model::PositionLowerLimits() const {
  Eigen::VectorXd v(num_positions_);
  for (int i = 0; i < num_positions_; ++i) v[i] = joints_[position_joints_[i]].limits.lower;
  return v;
}

Eigen::VectorXd Model::PositionUpperLimits() const {
  Eigen::VectorXd v(num_positions_);
  for (int i = 0; i < num_positions_; ++i) v[i] = joints_[position_joints_[i]].limits.upper;
  return v;
}

Eigen::VectorXd Model::HomePositions() const {
  Eigen::VectorXd v(num_positions_);
  for (int i = 0; i < num_positions_; ++i) {
    const JointLimits& l = joints_[position_joints_[i]].limits;
    v[i] = std::clamp(0.0, l.lower, l.upper);
  }
  return v;
}

std::optional<int> Model::FindLink(const std::string& name) const {
  for (int i = 0; i < num_links(); ++i) {
    if (links_[i].name == name) return i;
  }
  return std::nullopt;
}

std::optional<int> Model::FindJoint(const std::string& name) const {
  for (int i = 0; i < num_joints(); ++i) {
    if (joints_[i].name == name) return i;
  }
  return std::nullopt;
}

bool Model::IsAncestorOrSelf(int ancestor, int link) const {
  UAMP_DEMAND(finalized_, "model must be finalized");
  while (link >= 0) {
    if (link == ancestor) return true;
    const int pj = links_[link].parent_joint;
    link = pj >= 0 ? joints_[pj].parent_link : -1;
  }
  return false;
}

std::vector<int> Model::PathToAncestor(int from, int to) const {
  std::vector<int> path;
  int l = from;
  while (l != to) {
    const int pj = links_.at(l).parent_joint;
    if (pj < 0) {
      throw std::invalid_argument("link '" + links_.at(to).name + "' is not an ancestor of '" +
                                  links_.at(from).name + "'");
    }
    path.push_back(pj);
    l = joints_[pj].parent_link;
  }
  return path;
}

double Model::TotalMass() const {
  double m = 0.0;
  for (const Link& link : links_) m += link.inertial.mass;
  return m;
}

}  // namespace uamp::planner
