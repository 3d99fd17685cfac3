#pragma once

// Seeded random models for property tests.

#include <random>
#include <string>

#include "uamp/model/math.h"
#include "uamp/model/model.h"

namespace uamp::planner::test {

inline Eigen::Isometry3d RandomPose(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  return PoseFromXyzRpy({scale * u(rng), scale * u(rng), scale * u(rng)},
                        {M_PI * u(rng), 0.5 * M_PI * u(rng), M_PI * u(rng)});
}

struct RandomTreeOptions {
  bool with_mimic = true;                // the last movable joint mimics joint 0
  bool with_joint_offsets = true;        // some joints get a non-identity X_JC
  bool identity_parent_offsets = false;  // every other joint gets X_PJ = identity
  std::string prefix = "l";
};

// A random tree of `n` links, every joint type in turn, limits [-2, 2].
inline Model RandomTree(std::mt19937& rng, int n, const RandomTreeOptions& options = {}) {
  Model model("random");
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  model.AddLink(Link{.name = options.prefix + "0"});
  for (int i = 1; i < n; ++i) {
    const int child = model.AddLink(Link{.name = options.prefix + std::to_string(i)});
    Joint joint;
    joint.name = "j" + std::to_string(i);
    joint.type = static_cast<JointType>(i % 4);
    joint.parent_link = std::uniform_int_distribution<int>(0, i - 1)(rng);
    joint.child_link = child;
    joint.X_PJ = RandomPose(rng, 0.3);
    if (options.identity_parent_offsets && i % 2 == 0) joint.X_PJ = Eigen::Isometry3d::Identity();
    joint.X_JC = (options.with_joint_offsets && i % 3 == 0) ? RandomPose(rng, 0.2)
                                                             : Eigen::Isometry3d::Identity();
    joint.axis_J = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    joint.limits = {-2.0, 2.0, 1.0, 1.0};
    model.AddJoint(joint);
  }
  if (options.with_mimic) {
    Joint& last = model.mutable_joint(model.num_joints() - 1);
    if (last.type != JointType::kFixed) last.mimic = Mimic{0, -0.7, 0.1};
  }
  model.Finalize();
  return model;
}

inline Eigen::VectorXd RandomConfiguration(std::mt19937& rng, const Model& model) {
  Eigen::VectorXd q(model.num_positions());
  for (int i = 0; i < q.size(); ++i) {
    const JointLimits& l = model.joint(model.position_joint(i)).limits;
    const double lo = std::isfinite(l.lower) ? l.lower : -M_PI;
    const double hi = std::isfinite(l.upper) ? l.upper : M_PI;
    q[i] = std::uniform_real_distribution<double>(lo, hi)(rng);
  }
  return q;
}

}  // namespace uamp::planner::test
