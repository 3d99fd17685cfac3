#pragma once

// Reference reading of the bundled models with urdfdom alone: file lookup, pose conversion and a
// small forward kinematics over the urdfdom tree (mimic joints applied). Independent of the
// project's own importer, so the two can be checked against each other.

#include <urdf_parser/urdf_parser.h>

#include <Eigen/Geometry>
#include <functional>
#include <map>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "test_util.h"

namespace uamp::test {

inline constexpr double kPi = std::numbers::pi;

inline const std::vector<std::string> kAllModels = {
    "uam.urdf",          "objects/cabinet.urdf", "objects/chest.urdf",
    "objects/bulb.urdf", "objects/socket.urdf",  "objects/table.urdf",
    "objects/toy.urdf"};

inline std::string ModelFile(const std::string& relative) {
  return SourceDir() + "/models/" + relative;
}

inline urdf::ModelInterfaceSharedPtr LoadUrdf(const std::string& relative) {
  urdf::ModelInterfaceSharedPtr model = urdf::parseURDFFile(ModelFile(relative));
  if (!model) throw std::runtime_error("urdfdom cannot parse " + ModelFile(relative));
  return model;
}

inline Eigen::Vector3d ToVector(const urdf::Vector3& v) { return {v.x, v.y, v.z}; }

inline Eigen::Isometry3d ToIsometry(const urdf::Pose& pose) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = ToVector(pose.position);
  X.linear() =
      Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z)
          .normalized()
          .toRotationMatrix();
  return X;
}

inline Eigen::Matrix3d Rx(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).matrix();
}
inline Eigen::Matrix3d Ry(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).matrix();
}
inline Eigen::Matrix3d Rz(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).matrix();
}

inline Eigen::Isometry3d Pose(const Eigen::Vector3d& p,
                              const Eigen::Matrix3d& R = Eigen::Matrix3d::Identity()) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = p;
  X.linear() = R;
  return X;
}

// ------------------------------------------------------------------------------------------------
// Forward kinematics over the urdfdom tree.

using JointValues = std::map<std::string, double>;
using LinkPoses = std::map<std::string, Eigen::Isometry3d>;

inline double JointValue(const urdf::ModelInterface& model, const urdf::Joint& joint,
                         const JointValues& q) {
  if (joint.mimic) {
    const urdf::JointConstSharedPtr source = model.getJoint(joint.mimic->joint_name);
    if (!source) throw std::runtime_error("mimic source missing: " + joint.mimic->joint_name);
    return joint.mimic->multiplier * JointValue(model, *source, q) + joint.mimic->offset;
  }
  const auto it = q.find(joint.name);
  return it == q.end() ? 0.0 : it->second;
}

inline Eigen::Isometry3d JointMotion(const urdf::Joint& joint, double value) {
  const Eigen::Vector3d axis = ToVector(joint.axis);
  Eigen::Isometry3d M = Eigen::Isometry3d::Identity();
  if (joint.type == urdf::Joint::REVOLUTE || joint.type == urdf::Joint::CONTINUOUS) {
    M.linear() = Eigen::AngleAxisd(value, axis).toRotationMatrix();
  } else if (joint.type == urdf::Joint::PRISMATIC) {
    M.translation() = axis * value;
  }
  return M;
}

/// Pose of every link in W for joint values q (missing joints at 0), root at X_WR. Throws on a
/// value for a joint the model does not have (catches typos in the tests' tables).
inline LinkPoses ComputeLinkPoses(const urdf::ModelInterface& model, const JointValues& q,
                                  const Eigen::Isometry3d& X_WR = Eigen::Isometry3d::Identity()) {
  for (const auto& [name, value] : q) {
    if (!model.getJoint(name)) throw std::runtime_error(model.getName() + " has no joint " + name);
  }
  LinkPoses poses;
  std::function<void(const urdf::Link&, const Eigen::Isometry3d&)> visit =
      [&](const urdf::Link& link, const Eigen::Isometry3d& X_WL) {
        poses[link.name] = X_WL;
        for (const urdf::JointSharedPtr& joint : link.child_joints) {
          const Eigen::Isometry3d X_WC = X_WL *
                                         ToIsometry(joint->parent_to_joint_origin_transform) *
                                         JointMotion(*joint, JointValue(model, *joint, q));
          visit(*model.getLink(joint->child_link_name), X_WC);
        }
      };
  visit(*model.getRoot(), X_WR);
  return poses;
}

}  // namespace uamp::test
