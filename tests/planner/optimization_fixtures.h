#pragma once

// Planning steps for the optimisation tests and benchmarks, on the bundled models: the UAM opening
// the cabinet door (a closed chain), and the UAM flying past a pillar. Distances to the pillar come
// from spheres on the robot's links (exact sphere–cylinder signed distances with their analytic
// gradients).

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "uamp/model/ik.h"
#include "uamp/model/kinematics.h"
#include "uamp/model/math.h"
#include "uamp/model/model.h"
#include "uamp/planner/optimization.h"
#include "uamp/model_io/urdf.h"
#include "uamp/model/vkc.h"
#include "uamp/model/world.h"

namespace uamp::planner::test {

/// The bundled robot `models/uam.urdf` under `source_dir`.
inline ChainRobot BundledRobot(const std::string& source_dir) {
  const UrdfImport import = LoadUrdfFile(source_dir + "/models/uam.urdf");
  return ChainRobot{import.model, import.robot.end_effector, import.robot.gripper_joint,
                    import.robot.arm_joints};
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
            double max_distance, std::vector<ClearancePair>* pairs,
            std::vector<double>* gradients) override {
    const int n = model_.num_positions();
    for (std::size_t i = 0; i < spheres_.size(); ++i) {
      for (std::size_t j = 0; j < pillars_.size(); ++j) {
        Eigen::Vector3d p_WS, n_W;
        const double d = Distance(kinematics, spheres_[i], pillars_[j], &p_WS, &n_W);
        if (d >= max_distance) continue;
        CalcPointJacobianWorld(model_, kinematics, spheres_[i].link, p_WS, J_);
        const Eigen::VectorXd g = J_.topRows<3>().transpose() * n_W;
        pairs->push_back({static_cast<std::int64_t>(100 * i + j), d});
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

// Spheres covering the UAM: the frame with its rotor boxes (extreme points at 0.261 m), the arm
// links and the gripper.
inline std::vector<PillarClearance::Sphere> RobotSpheres(const Vkc& vkc) {
  const Model& m = vkc.model();
  return {{*m.FindLink("base_link"), {0, 0, 0}, 0.27},
          {*m.FindLink("arm_link_1"), {0, 0, -0.07}, 0.05},
          {*m.FindLink("arm_link_2"), {0, 0, -0.065}, 0.05},
          {*m.FindLink("ee_link"), {0, 0, -0.02}, 0.04}};
}

// The UAM holding the cabinet's door handle (cabinet at (1, 0, 0), facing the robot along −x),
// the chain closed at the cabinet; the door must open to `opening` rad (the inverted hinge's VKC
// variable is −opening). The seed moves the hinge linearly and projects every waypoint onto the
// chain manifold from a randomly disturbed guess: feasible, but far from smooth.
struct DoorStep {
  ChainRobot robot;
  WorldState world;
  std::unique_ptr<Vkc> vkc;
  Eigen::VectorXd start;
  int hinge_variable = -1;
  StepGoal goal;
  std::vector<Eigen::VectorXd> seed;
};

inline DoorStep MakeDoorStep(const std::string& source_dir, double opening, int waypoints,
                             unsigned seed_rng = 5) {
  DoorStep step;
  step.robot = BundledRobot(source_dir);
  ObjectState cabinet;
  cabinet.name = "cabinet";
  cabinet.model = LoadUrdfFile(source_dir + "/models/objects/cabinet.urdf").model;
  cabinet.q = Eigen::VectorXd::Zero(cabinet.model->num_positions());
  cabinet.X_P_root = PoseFromXyzRpy({1.0, 0.0, 0.0}, {0, 0, 0});
  cabinet.movable = true;
  step.world.objects.push_back(cabinet);
  step.world.robot_q = step.robot.model->HomePositions();

  // Reach the handle's grasp frame with the robot alone (level vehicle, arm forward).
  const Model& cab = *step.world.objects[0].model;
  KinematicsData cabinet_data = MakeKinematicsData(cab);
  CalcObjectLinkPoses(step.world, 0, &cabinet_data);
  const Eigen::Isometry3d X_W_grasp = cabinet_data.X_WL[*cab.FindLink("door_handle_grasp")];
  const Vkc bare = BuildVkc(step.world, step.robot);
  Eigen::VectorXd x = CurrentConfiguration(step.world, bare);
  x.head<6>() << 0.36, 0.25, 0.74, 0.0, 0.0, 0.0;
  const Model& bm = bare.model();
  x[bm.joint(*bm.FindJoint("arm_1")).q_index] = -1.2;
  x[bm.joint(*bm.FindJoint("arm_2")).q_index] = -0.3;
  x[bm.joint(*bm.FindJoint("gripper")).q_index] = 0.012;
  IkWorkspace ik(bm);
  std::vector<bool> fixed(bare.num_positions(), false);
  fixed[3] = fixed[4] = true;  // keep the vehicle level
  fixed[bm.joint(*bm.FindJoint("gripper")).q_index] = true;
  SolveIk(bm, {PoseTarget{bare.end_effector_link(), X_W_grasp}}, fixed, {}, &x, &ik);
  ApplyConfiguration(bare, x, &step.world);
  Grasp(step.robot, 0, *cab.FindLink("door_handle"), &step.world);

  ChainOptions chain_options;
  chain_options.movable_object_joints = {"door_hinge"};
  chain_options.closed_chain = true;
  step.vkc = std::make_unique<Vkc>(BuildVkc(step.world, step.robot, chain_options));
  step.start = CurrentConfiguration(step.world, *step.vkc);
  const Model& m = step.vkc->model();
  step.hinge_variable = m.joint(*m.FindJoint("cabinet/door_hinge")).q_index;
  step.goal.variable_targets = {{step.hinge_variable, -opening}};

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
    guess[step.hinge_variable] = -opening * t / (waypoints - 1);
    guess[2] += 0.03 * u(rng);
    guess[5] += 0.05 * u(rng);
    guess[6] += 0.05 * u(rng);
    SolveIk(m, {PoseTarget{chain.link, chain.X_WB_fixed, chain.weights}}, hold, options, &guess,
            &w);
    step.seed[t] = guess;
  }
  return step;
}

// Fly the bare UAM from (−1.5, 0, 1) to (1.5, 0, 1) past a pillar of radius 0.25 at the origin;
// the seed zig-zags around it on the +y side (in y, z, yaw and the arm).
struct PillarStep {
  ChainRobot robot;
  std::unique_ptr<Vkc> vkc;
  Eigen::VectorXd start;
  StepGoal goal;
  std::vector<Eigen::VectorXd> seed;
  std::unique_ptr<PillarClearance> clearance;
};

inline PillarStep MakePillarStep(const std::string& source_dir, int waypoints) {
  PillarStep step;
  step.robot = BundledRobot(source_dir);
  const Eigen::VectorXd q = step.robot.model->HomePositions();
  step.vkc = std::make_unique<Vkc>(Vkc::Build(step.robot, q, {}));
  const Vkc& vkc = *step.vkc;
  const int n = vkc.num_positions();
  Eigen::VectorXd base(6);
  base << -1.5, 0.0, 1.0, 0.0, 0.0, 0.0;
  step.start = vkc.ToConfiguration(PoseFromBaseConfiguration(base), q, {});
  Eigen::VectorXd goal(n);
  goal = step.start;
  goal[0] = 1.5;
  step.goal.pose_targets = {
      PoseTarget{vkc.base_link(), PoseFromBaseConfiguration(goal.head<6>())}};
  step.clearance = std::make_unique<PillarClearance>(
      vkc.model(), RobotSpheres(vkc),
      std::vector<PillarClearance::Pillar>{{Eigen::Vector2d(0.0, 0.0), 0.25}});
  const int arm_1 = vkc.model().joint(*vkc.model().FindJoint("arm_1")).q_index;
  std::vector<Eigen::VectorXd> corners;
  const double ys[] = {0.0, 0.5, 1.0, 0.8, 1.1, 0.9, 0.5, 0.0};
  const double xs[] = {-1.5, -1.2, -0.8, -0.3, 0.3, 0.8, 1.2, 1.5};
  for (int k = 0; k < 8; ++k) {
    Eigen::VectorXd c(n);
    c = step.start;
    const bool inner = k > 0 && k < 7;
    c[0] = xs[k];
    c[1] = ys[k];
    c[2] = 1.0 + (k % 2 ? 0.15 : -0.1) * inner;
    c[5] = (k % 2 ? 0.3 : -0.2) * inner;
    c[arm_1] = (k % 2 ? 0.4 : -0.3) * inner;
    corners.push_back(c);
  }
  corners.back() = goal;
  step.seed = ResampleByArcLength(corners, waypoints);
  return step;
}

}  // namespace uamp::planner::test
