// Forward kinematics and FK + Jacobian on the UAM's virtual kinematic chain: the robot alone
// (10 DoF) and holding the bundled cabinet's door handle with the chain closed (11 DoF).

#include <benchmark/benchmark.h>

#include <random>

#include "uamp/model/kinematics.h"
#include "uamp/model_io/urdf.h"
#include "uamp/model/vkc.h"

namespace uamp::planner {
namespace {

ChainRobot LoadRobot() {
  UrdfImport robot = LoadUrdfFile(std::string(UAMP_BENCH_DATA_DIR) + "/models/uam.urdf");
  return ChainRobot{robot.model, robot.robot.end_effector, robot.robot.gripper_joint,
                    robot.robot.arm_joints};
}

Vkc MakeChain(bool holding_door) {
  const ChainRobot robot = LoadRobot();
  std::vector<Attachment> attachments;
  if (holding_door) {
    UrdfImport cabinet =
        LoadUrdfFile(std::string(UAMP_BENCH_DATA_DIR) + "/models/objects/cabinet.urdf");
    Attachment a;
    a.object_name = "cabinet";
    a.model = cabinet.model;
    a.grasped_link = *cabinet.model->FindLink("door_handle");
    a.q = cabinet.model->HomePositions();
    a.movable_joints = {"door_hinge"};
    a.X_WB_fixed = Eigen::Isometry3d::Identity();
    attachments.push_back(a);
  }
  return Vkc::Build(robot, robot.model->HomePositions(), attachments);
}

void Run(benchmark::State& state, bool holding_door, bool jacobian) {
  const Vkc vkc = MakeChain(holding_door);
  const Model& model = vkc.model();
  KinematicsData data = MakeKinematicsData(model);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::vector<Eigen::VectorXd> configurations(64, Eigen::VectorXd(model.num_positions()));
  for (Eigen::VectorXd& x : configurations) {
    for (int i = 0; i < x.size(); ++i) x[i] = u(rng);
  }
  Eigen::MatrixXd J(6, model.num_positions());
  const int tip = vkc.tip_link();
  std::size_t k = 0;
  for (auto _ : state) {
    CalcForwardKinematics(model, Eigen::Isometry3d::Identity(), configurations[k++ % 64], &data);
    if (jacobian) CalcPointJacobian(model, data, tip, Eigen::Vector3d::Zero(), J);
    benchmark::DoNotOptimize(data.X_WL.back());
    benchmark::DoNotOptimize(J.data());
  }
  state.counters["dof"] = model.num_positions();
  state.counters["links"] = model.num_links();
}

void BM_FkRobotChain(benchmark::State& s) { Run(s, false, false); }
void BM_FkJacobianRobotChain(benchmark::State& s) { Run(s, false, true); }
void BM_FkHoldingCabinetDoor(benchmark::State& s) { Run(s, true, false); }
void BM_FkJacobianHoldingCabinetDoor(benchmark::State& s) { Run(s, true, true); }
BENCHMARK(BM_FkRobotChain);
BENCHMARK(BM_FkJacobianRobotChain);
BENCHMARK(BM_FkHoldingCabinetDoor);
BENCHMARK(BM_FkJacobianHoldingCabinetDoor);

}  // namespace
}  // namespace uamp::planner

BENCHMARK_MAIN();
