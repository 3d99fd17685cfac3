#pragma once

// A UAM model built programmatically with the bundled robot's naming contract (COMMON.md) and the
// seed paper's masses and inertias (uam.md, Table I). Arm link lengths are this test's choice.

#include <Eigen/Geometry>
#include <cmath>
#include <string>

#include "uamp/model/math.h"
#include "uamp/model/model.h"

namespace uamp::test {

struct TestUamOptions {
  double tilt_lower = -M_PI;
  double tilt_upper = M_PI;
  bool tilt_continuous = false;
  double twist_lower = -0.5 * M_PI;
  double twist_upper = 0.5 * M_PI;
  double gimbal_velocity = 6.0;
  /// Arm joint axes in their joint frames.
  Eigen::Vector3d arm_axis_1 = Eigen::Vector3d::UnitY();
  Eigen::Vector3d arm_axis_2 = Eigen::Vector3d::UnitY();
  Eigen::Vector3d arm_axis_3 = Eigen::Vector3d::UnitX();
};

inline planner::Inertial MakeInertial(double mass, const Eigen::Vector3d& com,
                                      const Eigen::Vector3d& diagonal_kg_cm2) {
  planner::Inertial inertial;
  inertial.mass = mass;
  inertial.p_LCm = com;
  inertial.I_Cm_L = (diagonal_kg_cm2 * 1e-4).asDiagonal();
  return inertial;
}

inline planner::Model MakeTestUamModel(const TestUamOptions& o = {}) {
  using planner::Joint;
  using planner::JointType;
  using planner::Link;
  planner::Model model("uam_test");
  const int base = model.AddLink(
      Link{.name = "base_link", .inertial = MakeInertial(0.168, {0, 0, 0}, {0.30, 0.30, 0.60})});
  for (int i = 1; i <= 4; ++i) {
    const double psi = (45.0 + 90.0 * (i - 1)) * M_PI / 180.0;
    const std::string g = "gen" + std::to_string(i);
    const int gimbal = model.AddLink(Link{.name = g + "_gimbal"});
    const int rotor = model.AddLink(
        Link{.name = g + "_rotor", .inertial = MakeInertial(0.222, {0, 0, 0}, {2.23, 2.84, 4.51})});
    Joint tilt;
    tilt.name = g + "_tilt";
    tilt.type = o.tilt_continuous ? JointType::kContinuous : JointType::kRevolute;
    tilt.parent_link = base;
    tilt.child_link = gimbal;
    tilt.X_PJ = planner::PoseFromXyzRpy(
        Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()) * Eigen::Vector3d(0.21, 0, 0),
        {0, 0, psi});
    tilt.axis_J = Eigen::Vector3d::UnitX();
    tilt.limits = {o.tilt_lower, o.tilt_upper, o.gimbal_velocity, 0.0};
    tilt.passive = true;
    model.AddJoint(tilt);
    Joint twist;
    twist.name = g + "_twist";
    twist.type = JointType::kRevolute;
    twist.parent_link = gimbal;
    twist.child_link = rotor;
    twist.axis_J = Eigen::Vector3d::UnitY();
    twist.limits = {o.twist_lower, o.twist_upper, o.gimbal_velocity, 0.0};
    twist.passive = true;
    model.AddJoint(twist);
  }
  // Arm below the frame: three revolute joints, link lengths 0.10, 0.10, 0.06 m.
  const int l1 = model.AddLink(Link{.name = "arm_link_1",
                                    .inertial = MakeInertial(0.044, {0, 0, -0.05}, {0.22, 0.21, 0.04})});
  const int l2 = model.AddLink(Link{.name = "arm_link_2",
                                    .inertial = MakeInertial(0.040, {0.005, 0, -0.05}, {0.22, 0.19, 0.06})});
  const int l3 = model.AddLink(Link{.name = "arm_link_3",
                                    .inertial = MakeInertial(0.043, {0, 0.003, -0.03}, {0.82, 0.80, 0.15})});
  const auto revolute = [&](const std::string& name, int parent, int child,
                            const Eigen::Vector3d& xyz, const Eigen::Vector3d& axis) {
    Joint j;
    j.name = name;
    j.type = JointType::kRevolute;
    j.parent_link = parent;
    j.child_link = child;
    j.X_PJ = planner::PoseFromXyzRpy(xyz, {0, 0, 0});
    j.axis_J = axis;
    j.limits = {-2.5, 2.5, 4.0, 0.6};
    model.AddJoint(j);
  };
  revolute("arm_1", base, l1, {0, 0, -0.04}, o.arm_axis_1);
  revolute("arm_2", l1, l2, {0, 0, -0.10}, o.arm_axis_2);
  revolute("arm_3", l2, l3, {0, 0, -0.10}, o.arm_axis_3);
  // Parallel gripper: prismatic finger plus a mimic finger, and the fixed end-effector frame.
  const int finger_a = model.AddLink(
      Link{.name = "finger_a", .inertial = MakeInertial(0.004, {0, 0, -0.01}, {0.01, 0.01, 0.005})});
  const int finger_b = model.AddLink(
      Link{.name = "finger_b", .inertial = MakeInertial(0.004, {0, 0, -0.01}, {0.01, 0.01, 0.005})});
  const int ee = model.AddLink(Link{.name = "ee_link"});
  Joint gripper;
  gripper.name = "gripper";
  gripper.type = JointType::kPrismatic;
  gripper.parent_link = l3;
  gripper.child_link = finger_a;
  gripper.X_PJ = planner::PoseFromXyzRpy({0, 0, -0.06}, {0, 0, 0});
  gripper.axis_J = Eigen::Vector3d::UnitY();
  gripper.limits = {0.002, 0.0175, 0.05, 5.0};
  const int gripper_index = model.AddJoint(gripper);
  Joint mimic = gripper;
  mimic.name = "gripper_mimic";
  mimic.child_link = finger_b;
  mimic.axis_J = -Eigen::Vector3d::UnitY();
  mimic.mimic = planner::Mimic{gripper_index, 1.0, 0.0};
  model.AddJoint(mimic);
  Joint ee_joint;
  ee_joint.name = "ee_fixed";
  ee_joint.type = JointType::kFixed;
  ee_joint.parent_link = l3;
  ee_joint.child_link = ee;
  ee_joint.X_PJ = planner::PoseFromXyzRpy({0, 0, -0.08}, {0, 0, 0});
  model.AddJoint(ee_joint);
  model.Finalize();
  return model;
}

}  // namespace uamp::test
