#pragma once

// Small robots built in code, with the structure of the UAM, for tests that must not depend on the
// bundled models.

#include <memory>

#include "uamp/model/math.h"
#include "uamp/model/model.h"
#include "uamp/model/vkc.h"

namespace uamp::planner::test {

// A small robot with the structure of the UAM: a passive gimbal pair, two arm joints, a gripper
// with a mimic finger and an end-effector frame.
inline std::shared_ptr<Model> MiniRobot() {
  auto model = std::make_shared<Model>("mini");
  auto add_link = [&](const std::string& name) { return model->AddLink(Link{.name = name}); };
  auto add_joint = [&](const std::string& name, JointType type, int parent, int child,
                       const Eigen::Vector3d& xyz, const Eigen::Vector3d& axis, double lo,
                       double hi) {
    Joint j;
    j.name = name;
    j.type = type;
    j.parent_link = parent;
    j.child_link = child;
    j.X_PJ = PoseFromXyzRpy(xyz, {0.1, -0.2, 0.3});
    j.axis_J = axis;
    j.limits = {lo, hi, 1.0, 1.0};
    return model->AddJoint(j);
  };
  const int base = add_link("base_link");
  const int gimbal = add_link("gen1_gimbal");
  const int rotor = add_link("gen1_rotor");
  const int a1 = add_link("arm_link_1");
  const int a2 = add_link("arm_link_2");
  const int fl = add_link("finger_left");
  const int fr = add_link("finger_right");
  const int ee = add_link("ee_link");
  add_joint("gen1_tilt", JointType::kRevolute, base, gimbal, {0.21, 0, 0}, {1, 0, 0}, -1.5, 1.5);
  add_joint("gen1_twist", JointType::kRevolute, gimbal, rotor, {0, 0, 0}, {0, 1, 0}, -1.5, 1.5);
  add_joint("arm_1", JointType::kRevolute, base, a1, {0, 0, -0.05}, {0, 1, 0}, -2, 2);
  add_joint("arm_2", JointType::kRevolute, a1, a2, {0.1, 0, 0}, {0, 1, 0}, -2, 2);
  const int g = add_joint("gripper", JointType::kPrismatic, a2, fl, {0.1, 0.01, 0}, {0, 1, 0},
                          0.002, 0.0175);
  const int m = add_joint("gripper_mimic", JointType::kPrismatic, a2, fr, {0.1, -0.01, 0},
                          {0, -1, 0}, 0.002, 0.0175);
  model->mutable_joint(m).mimic = Mimic{g, 1.0, 0.0};
  add_joint("ee_fixed", JointType::kFixed, a2, ee, {0.12, 0, 0}, {1, 0, 0}, 0, 0);
  model->mutable_joint(0).passive = true;
  model->mutable_joint(1).passive = true;
  model->Finalize();
  return model;
}

inline ChainRobot MiniRobotChain() {
  return ChainRobot{MiniRobot(), "ee_link", "gripper", {"arm_1", "arm_2"}};
}

}  // namespace uamp::planner::test
