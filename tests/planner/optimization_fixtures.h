#pragma once

// Planning steps for the optimisation tests and benchmarks: a small aerial manipulator (floating
// base, 3-joint arm, parallel gripper), a door on a hinge for a closed-chain step, and a pillar
// for a free-flight step. Distances to the pillar come from spheres on the robot's links (exact
// signed distances of sphere–cylinder pairs, with their analytic gradients).

#include <Eigen/Core>
#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "uamp/planner/ik.h"
#include "uamp/planner/kinematics.h"
#include "uamp/planner/math.h"
#include "uamp/planner/model.h"
#include "uamp/planner/optimization.h"
#include "uamp/planner/vkc.h"

namespace uamp::planner::test {

inline std::shared_ptr<Model> SmallAerialManipulator() {
  auto model = std::make_shared<Model>("small_uam");
  auto add_link = [&](const std::string& name) { return model->AddLink(Link{.name = name}); };
  auto add_joint = [&](const std::string& name, JointType type, int parent, int child,
                       const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy,
                       const Eigen::Vector3d& axis, double lo, double hi) {
    Joint j;
    j.name = name;
    j.type = type;
    j.parent_link = parent;
    j.child_link = child;
    j.X_PJ = PoseFromXyzRpy(xyz, rpy);
    j.axis_J = axis;
    j.limits = {lo, hi, 1.0, 1.0};
    return model->AddJoint(j);
  };
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  const int base = add_link("base_link");
  const int a1 = add_link("arm_link_1");
  const int a2 = add_link("arm_link_2");
  const int a3 = add_link("arm_link_3");
  const int fl = add_link("finger_left");
  const int fr = add_link("finger_right");
  const int ee = add_link("ee_link");
  add_joint("arm_1", JointType::kRevolute, base, a1, {0.1, 0, -0.08}, zero, {0, 1, 0}, -1.6, 1.6);
  add_joint("arm_2", JointType::kRevolute, a1, a2, {0.25, 0, 0}, zero, {0, 1, 0}, -2.2, 2.2);
  add_joint("arm_3", JointType::kRevolute, a2, a3, {0.2, 0, 0}, zero, {1, 0, 0}, -2.5, 2.5);
  const int g = add_joint("gripper", JointType::kPrismatic, a3, fl, {0.06, 0, 0}, zero,
                          {0, 1, 0}, 0.002, 0.0175);
  const int m = add_joint("gripper_mimic", JointType::kPrismatic, a3, fr, {0.06, 0, 0}, zero,
                          {0, -1, 0}, 0.002, 0.0175);
  model->mutable_joint(m).mimic = Mimic{g, 1.0, 0.0};
  // ee +z (approach) along the last link's x axis.
  add_joint("ee_fixed", JointType::kFixed, a3, ee, {0.08, 0, 0}, {0, M_PI / 2, 0}, {1, 0, 0}, 0,
            0);
  model->Finalize();
  return model;
}

inline ChainRobot SmallAerialManipulatorChain() {
  return ChainRobot{SmallAerialManipulator(), "ee_link", "gripper", {"arm_1", "arm_2", "arm_3"}};
}

// A cabinet door: base `frame`, hinge about z, the door panel along +x, a handle 0.4 m from the
// hinge whose frame's +z points into the door (+y).
inline std::shared_ptr<Model> Door() {
  auto object = std::make_shared<Model>("door");
  object->AddLink(Link{.name = "frame"});
  object->AddLink(Link{.name = "door"});
  object->AddLink(Link{.name = "handle"});
  Joint hinge;
  hinge.name = "hinge";
  hinge.type = JointType::kRevolute;
  hinge.parent_link = 0;
  hinge.child_link = 1;
  hinge.axis_J = Eigen::Vector3d::UnitZ();
  hinge.limits = {-1.7, 0.1, 1.0, 1.0};
  object->AddJoint(hinge);
  Joint handle;
  handle.name = "handle_fixed";
  handle.type = JointType::kFixed;
  handle.parent_link = 1;
  handle.child_link = 2;
  handle.X_PJ = PoseFromXyzRpy({0.4, -0.03, 0.0}, {-M_PI / 2, 0, 0});
  object->AddJoint(handle);
  object->Finalize();
  return object;
}

// Spheres on a chain's links against vertical pillars (infinite cylinders along world z).
class PillarClearance : public ClearanceFunction {
 public:
  struct Sphere {
    int link;
    Eigen::Vector3d p_LS;
    double radius;
  };
  struct Pillar {
    Eigen::Vector2d center;
    double radius;
  };
  PillarClearance(const Model& model, std::vector<Sphere> spheres, std::vector<Pillar> pillars)
      : model_(model),
        spheres_(std::move(spheres)),
        pillars_(std::move(pillars)),
        J_(6, model.num_positions()) {}

  double Distance(const KinematicsData& kinematics, const Sphere& s, const Pillar& p,
                  Eigen::Vector3d* p_WS, Eigen::Vector3d* n_W) const {
    *p_WS = kinematics.X_WL[s.link] * s.p_LS;
    const Eigen::Vector2d r = p_WS->head<2>() - p.center;
    const double rho = r.norm();
    *n_W << r / rho, 0.0;
    return rho - p.radius - s.radius;
  }

  void Calc(const Eigen::Ref<const Eigen::VectorXd>&, const KinematicsData& kinematics,
            double max_distance, std::vector<double>* distances,
            std::vector<double>* gradients) override {
    const int n = model_.num_positions();
    for (const Sphere& s : spheres_) {
      for (const Pillar& p : pillars_) {
        Eigen::Vector3d p_WS, n_W;
        const double d = Distance(kinematics, s, p, &p_WS, &n_W);
        if (d >= max_distance) continue;
        CalcPointJacobianWorld(model_, kinematics, s.link, p_WS, J_);
        const Eigen::VectorXd g = J_.topRows<3>().transpose() * n_W;
        distances->push_back(d);
        gradients->insert(gradients->end(), g.data(), g.data() + n);
      }
    }
  }

  // Smallest signed distance over every sphere–pillar pair.
  double Clearance(const Eigen::Ref<const Eigen::VectorXd>& x) const {
    KinematicsData data = MakeKinematicsData(model_);
    CalcForwardKinematics(model_, Eigen::Isometry3d::Identity(), x, &data);
    double best = std::numeric_limits<double>::infinity();
    for (const Sphere& s : spheres_) {
      for (const Pillar& p : pillars_) {
        Eigen::Vector3d p_WS, n_W;
        best = std::min(best, Distance(data, s, p, &p_WS, &n_W));
      }
    }
    return best;
  }

 private:
  const Model& model_;
  std::vector<Sphere> spheres_;
  std::vector<Pillar> pillars_;
  Eigen::MatrixXd J_;
};

// Spheres covering the small manipulator: the frame with its rotors, the arm links, the hand.
inline std::vector<PillarClearance::Sphere> RobotSpheres(const Vkc& vkc) {
  const Model& m = vkc.model();
  return {{*m.FindLink("base_link"), {0, 0, 0}, 0.32},
          {*m.FindLink("arm_link_1"), {0.12, 0, 0}, 0.06},
          {*m.FindLink("arm_link_2"), {0.1, 0, 0}, 0.06},
          {*m.FindLink("ee_link"), {0, 0, -0.02}, 0.05}};
}

// A step of the door problem: the robot holds the handle, the chain is closed at the frame, the
// door must open by `opening` rad towards the robot (hinge value −opening; the inverted hinge's
// VKC variable is +opening).
struct DoorStep {
  ChainRobot robot;
  std::shared_ptr<Model> door;
  std::unique_ptr<Vkc> vkc;
  Eigen::VectorXd start;
  int hinge_variable = -1;
  TrajectoryGoal goal;
  std::vector<Eigen::VectorXd> seed;  // T waypoints on the chain manifold, deliberately wiggly
};

inline DoorStep MakeDoorStep(double opening, int waypoints, unsigned seed_rng = 5) {
  DoorStep step;
  step.robot = SmallAerialManipulatorChain();
  step.door = Door();
  const Eigen::Isometry3d X_W_frame = PoseFromXyzRpy({0.0, 0.0, 1.0}, {0, 0, 0});
  KinematicsData door_data = MakeKinematicsData(*step.door);
  CalcForwardKinematics(*step.door, X_W_frame, Eigen::VectorXd::Zero(1), &door_data);
  const Eigen::Isometry3d X_W_handle = door_data.X_WL[2];

  // Reach the handle with the robot alone (IK), then grasp it there.
  Eigen::VectorXd q_robot = step.robot.model->HomePositions();
  const Vkc bare = Vkc::Build(step.robot, q_robot, {});
  Eigen::VectorXd x = bare.ToConfiguration(
      PoseFromBaseConfiguration((Eigen::VectorXd(6) << 0.3, -0.65, 1.2, 0, 0, M_PI / 2).finished()),
      q_robot, {});
  x[6] = 0.6;
  x[7] = -1.0;
  IkWorkspace ik(bare.model());
  std::vector<bool> fixed(bare.num_positions(), false);
  fixed[3] = fixed[4] = true;  // keep the vehicle level
  SolveIk(bare.model(), {PoseTarget{bare.end_effector_link(), X_W_handle}}, fixed, {}, &x, &ik);
  Eigen::VectorXd q_back = q_robot;
  bare.FromConfiguration(x, &q_back, nullptr);
  CalcForwardKinematics(bare.model(), Eigen::Isometry3d::Identity(), x, &ik.kinematics);
  const Eigen::Isometry3d X_WE = ik.kinematics.X_WL[bare.end_effector_link()];

  Attachment a;
  a.object_name = "door";
  a.model = step.door;
  a.grasped_link = 2;
  a.X_TL = X_WE.inverse() * X_W_handle;
  a.q = Eigen::VectorXd::Zero(1);
  a.movable_joints = {"hinge"};
  a.X_WB_fixed = X_W_frame;
  step.vkc = std::make_unique<Vkc>(Vkc::Build(step.robot, q_back, {a}));
  step.start = step.vkc->ToConfiguration(PoseFromBaseConfiguration(x.head<6>()), q_back, {a.q});
  step.hinge_variable = step.vkc->model().joint(*step.vkc->model().FindJoint("door/hinge")).q_index;
  // The inverted hinge: x = −q.
  step.goal.variable_targets = {{step.hinge_variable, opening}};

  // Seed: the hinge moves linearly; the rest is projected onto the chain manifold from a
  // wiggling guess, so the seed is feasible but far from smooth.
  const Model& m = step.vkc->model();
  const ClosedChain& chain = *step.vkc->closed_chain();
  IkWorkspace w(m);
  std::vector<bool> hold(m.num_positions(), false);
  hold[step.hinge_variable] = true;
  std::mt19937 rng(seed_rng);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  step.seed.assign(waypoints, step.start);
  IkOptions options;
  options.tolerance = 1e-9;
  options.max_iterations = 200;
  for (int t = 1; t < waypoints; ++t) {
    Eigen::VectorXd guess = step.seed[t - 1];
    guess[step.hinge_variable] = opening * t / (waypoints - 1);
    guess[2] += 0.03 * u(rng);
    guess[5] += 0.05 * u(rng);
    guess[6] += 0.05 * u(rng);
    SolveIk(m, {PoseTarget{chain.link, chain.X_WB_fixed, chain.weights}}, hold, options, &guess,
            &w);
    step.seed[t] = guess;
  }
  return step;
}

// A free-flight step: fly the bare robot past a pillar; the seed zig-zags around it.
struct PillarStep {
  ChainRobot robot;
  std::unique_ptr<Vkc> vkc;
  Eigen::VectorXd start;
  TrajectoryGoal goal;
  std::vector<Eigen::VectorXd> seed;
  std::unique_ptr<PillarClearance> clearance;
};

inline PillarStep MakePillarStep(int waypoints) {
  PillarStep step;
  step.robot = SmallAerialManipulatorChain();
  const Eigen::VectorXd q = step.robot.model->HomePositions();
  step.vkc = std::make_unique<Vkc>(Vkc::Build(step.robot, q, {}));
  const Vkc& vkc = *step.vkc;
  Eigen::VectorXd base(6);
  base << -1.5, 0.0, 1.0, 0.0, 0.0, 0.0;
  step.start = vkc.ToConfiguration(PoseFromBaseConfiguration(base), q, {});
  Eigen::VectorXd goal = step.start;
  goal[0] = 1.5;
  step.goal.pose_targets = {
      PoseTarget{vkc.base_link(), PoseFromBaseConfiguration(goal.head<6>())}};
  step.clearance = std::make_unique<PillarClearance>(
      vkc.model(), RobotSpheres(vkc),
      std::vector<PillarClearance::Pillar>{{Eigen::Vector2d(0.0, 0.0), 0.25}});
  // A detour well clear of the pillar on the +y side, zig-zagging in y and z and turning yaw.
  std::vector<Eigen::VectorXd> corners;
  const double ys[] = {0.0, 0.5, 1.0, 0.8, 1.1, 0.9, 0.5, 0.0};
  const double xs[] = {-1.5, -1.2, -0.8, -0.3, 0.3, 0.8, 1.2, 1.5};
  const int n = vkc.num_positions();
  for (int k = 0; k < 8; ++k) {
    Eigen::VectorXd c(n);
    c = step.start;
    c[0] = xs[k];
    c[1] = ys[k];
    c[2] = 1.0 + (k % 2 ? 0.15 : -0.1) * (k > 0 && k < 7);
    c[5] = (k % 2 ? 0.3 : -0.2) * (k > 0 && k < 7);
    c[6] = (k % 2 ? 0.4 : -0.3) * (k > 0 && k < 7);
    corners.push_back(c);
  }
  corners.back() = goal;
  step.seed = ResampleByArcLength(corners, waypoints);
  return step;
}

}  // namespace uamp::planner::test
