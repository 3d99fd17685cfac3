// Collision checks and distance queries for the full UAM state in the cabinet scene: the bundled
// models/uam.urdf as a VKC (virtual base, gimbals locked) flying in front of
// models/objects/cabinet.urdf (door open 0.6 rad) on a floor slab. The states are 4096 random VKC
// configurations a sampler would try near the cabinet: base x ∈ [0.1, 0.9] m (the cabinet's
// front is at x = 0.8), y ∈ [−0.6, 0.6] m, z ∈ [0.25, 1.3] m, roll and pitch within ±0.3 rad, any
// yaw, arm and gripper uniform within their limits. Link poses are computed once up front unless
// the benchmark says "WithKinematics".
//
// Counters: colliding = fraction of states in collision; narrowphase = exact pair tests (FCL or
// closed form) per query; the rest of the time is culling.

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <map>
#include <memory>
#include <random>
#include <string>

#include "uamp/collision/collision.h"
#include "uamp/model/kinematics.h"
#include "uamp/model_io/urdf.h"
#include "uamp/model/vkc.h"

namespace uamp::planner {
namespace {

std::string ModelsDir() {
  const char* dir = std::getenv("UAMP_DATA_DIR");
  return std::string(dir ? dir : UAMP_BENCH_SOURCE_DIR) + "/models";
}

struct Scene {
  std::shared_ptr<const Model> vkc_model;
  std::unique_ptr<CollisionWorld> world;
  std::vector<Eigen::VectorXd> configurations;
  std::vector<std::vector<Eigen::Isometry3d>> poses;
  std::vector<int> free_states;       // Indices of collision-free states.
  std::vector<int> colliding_states;  // Indices of colliding states.
  double colliding_fraction = 0.0;
};

std::vector<StaticBody> CabinetStatics(double door_angle) {
  const UrdfImport cabinet = LoadUrdfFile(ModelsDir() + "/objects/cabinet.urdf");
  Eigen::VectorXd q = Eigen::VectorXd::Zero(cabinet.model->num_positions());
  q[0] = door_angle;
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.translation() = Eigen::Vector3d(1.0, 0.0, 0.0);
  Geometry slab;
  slab.type = GeometryType::kBox;
  slab.box_size = Eigen::Vector3d(6.0, 6.0, 0.1);
  Eigen::Isometry3d X_WF = Eigen::Isometry3d::Identity();
  X_WF.translation() = Eigen::Vector3d(0.0, 0.0, -0.05);
  return {MakeStaticBody("cabinet", *cabinet.model, X_WC, q), MakeStaticBody("floor", slab, X_WF)};
}

Vkc FreeFlyingUam() {
  const UrdfImport uam = LoadUrdfFile(ModelsDir() + "/uam.urdf");
  ChainRobot robot{uam.model, uam.robot.end_effector, uam.robot.gripper_joint,
                   uam.robot.arm_joints};
  return Vkc::Build(robot, uam.model->HomePositions(), {});
}

// Built once per safety margin.
const Scene& CabinetScene(double margin) {
  static std::map<double, std::unique_ptr<Scene>> scenes;
  auto& scene = scenes[margin];
  if (scene) return *scene;
  scene = std::make_unique<Scene>();
  const Vkc vkc = FreeFlyingUam();
  scene->vkc_model = vkc.shared_model();
  CollisionWorldOptions options;
  options.safety_margin = margin;
  scene->world = std::make_unique<CollisionWorld>(scene->vkc_model, CabinetStatics(0.6), options);
  const Model& model = *scene->vkc_model;
  const Eigen::VectorXd lo = model.PositionLowerLimits(), hi = model.PositionUpperLimits();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  KinematicsData kinematics = MakeKinematicsData(model);
  CollisionWorkspace ws(*scene->world);
  for (int i = 0; i < 4096; ++i) {
    Eigen::VectorXd q(model.num_positions());
    for (int k = 0; k < q.size(); ++k) q[k] = lo[k] + (hi[k] - lo[k]) * u(rng);
    const std::vector<int>& base = vkc.base_variables();
    const double base_lo[6] = {0.1, -0.6, 0.25, -0.3, -0.3, -M_PI};
    const double base_hi[6] = {0.9, 0.6, 1.3, 0.3, 0.3, M_PI};
    for (int k = 0; k < 6; ++k) q[base[k]] = base_lo[k] + (base_hi[k] - base_lo[k]) * u(rng);
    CalcForwardKinematics(model, Eigen::Isometry3d::Identity(), q, &kinematics);
    scene->configurations.push_back(q);
    scene->poses.push_back(kinematics.X_WL);
    if (InCollision(*scene->world, kinematics.X_WL, &ws)) {
      scene->colliding_states.push_back(i);
    } else {
      scene->free_states.push_back(i);
    }
  }
  scene->colliding_fraction =
      static_cast<double>(scene->colliding_states.size()) / scene->poses.size();
  return *scene;
}

void Report(benchmark::State& state, const CollisionWorkspace& ws, double colliding) {
  state.counters["colliding"] = colliding;
  state.counters["narrowphase"] = static_cast<double>(ws.stats().narrowphase_calls) /
                                  std::max<std::int64_t>(1, ws.stats().queries);
  state.counters["checks_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

// Every state in turn (the mix a sampler sees).
void BM_InCollision(benchmark::State& state) {
  const Scene& scene = CabinetScene(state.range(0) * 1e-3);
  CollisionWorkspace ws(*scene.world);
  std::size_t i = 0;
  int hits = 0;
  for (auto _ : state) {
    hits += InCollision(*scene.world, scene.poses[i], &ws);
    i = (i + 1) % scene.poses.size();
  }
  Report(state, ws, static_cast<double>(hits) / state.iterations());
}
BENCHMARK(BM_InCollision)->ArgName("margin_mm")->Arg(0)->Arg(10);

// Collision-free states only: no early exit, every pair culled or tested.
void BM_InCollisionFreeStates(benchmark::State& state) {
  const Scene& scene = CabinetScene(state.range(0) * 1e-3);
  CollisionWorkspace ws(*scene.world);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(InCollision(*scene.world, scene.poses[scene.free_states[i]], &ws));
    i = (i + 1) % scene.free_states.size();
  }
  Report(state, ws, 0.0);
}
BENCHMARK(BM_InCollisionFreeStates)->ArgName("margin_mm")->Arg(0)->Arg(10);

// Forward kinematics of the VKC plus the check: what an OMPL validity checker pays.
void BM_InCollisionWithKinematics(benchmark::State& state) {
  const Scene& scene = CabinetScene(0.0);
  CollisionWorkspace ws(*scene.world);
  KinematicsData kinematics = MakeKinematicsData(*scene.vkc_model);
  std::size_t i = 0;
  int hits = 0;
  for (auto _ : state) {
    CalcForwardKinematics(*scene.vkc_model, Eigen::Isometry3d::Identity(), scene.configurations[i],
                          &kinematics);
    hits += InCollision(*scene.world, kinematics.X_WL, &ws);
    i = (i + 1) % scene.configurations.size();
  }
  Report(state, ws, static_cast<double>(hits) / state.iterations());
}
BENCHMARK(BM_InCollisionWithKinematics);

// Clearance (OMPL's clearance()): the smallest signed distance over every checked pair.
void BM_MinDistance(benchmark::State& state) {
  const Scene& scene = CabinetScene(0.0);
  CollisionWorkspace ws(*scene.world);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(MinDistance(*scene.world, scene.poses[i], &ws));
    i = (i + 1) % scene.poses.size();
  }
  Report(state, ws, scene.colliding_fraction);
}
BENCHMARK(BM_MinDistance);

// Every pair closer than max_distance with witness points and normals (the optimiser's query),
// plus the gradient of each.
void BM_SignedDistances(benchmark::State& state) {
  const Scene& scene = CabinetScene(0.0);
  CollisionWorkspace ws(*scene.world);
  std::vector<DistancePair> pairs;
  const double max_distance = state.range(0) * 1e-3;
  std::size_t i = 0, total = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        SignedDistances(*scene.world, scene.poses[i], max_distance, &ws, &pairs));
    total += pairs.size();
    i = (i + 1) % scene.poses.size();
  }
  Report(state, ws, scene.colliding_fraction);
  state.counters["pairs"] = static_cast<double>(total) / state.iterations();
}
BENCHMARK(BM_SignedDistances)->ArgName("max_distance_mm")->Arg(20)->Arg(100);

void BM_SignedDistancesWithGradients(benchmark::State& state) {
  const Scene& scene = CabinetScene(0.0);
  CollisionWorkspace ws(*scene.world);
  KinematicsData kinematics = MakeKinematicsData(*scene.vkc_model);
  std::vector<DistancePair> pairs;
  Eigen::VectorXd gradient(scene.vkc_model->num_positions());
  std::size_t i = 0;
  for (auto _ : state) {
    CalcForwardKinematics(*scene.vkc_model, Eigen::Isometry3d::Identity(), scene.configurations[i],
                          &kinematics);
    benchmark::DoNotOptimize(SignedDistances(*scene.world, kinematics.X_WL, 0.1, &ws, &pairs));
    for (const DistancePair& pair : pairs) {
      CalcSignedDistanceGradient(*scene.world, kinematics, pair, &ws, gradient);
      benchmark::DoNotOptimize(gradient.data());
    }
    i = (i + 1) % scene.configurations.size();
  }
  Report(state, ws, scene.colliding_fraction);
}
BENCHMARK(BM_SignedDistancesWithGradients);

// Building the world for a planning step (geometry, allowed-collision matrix, culling data).
void BM_BuildWorld(benchmark::State& state) {
  const Scene& scene = CabinetScene(0.0);
  const std::vector<StaticBody> statics = CabinetStatics(0.6);
  for (auto _ : state) {
    benchmark::DoNotOptimize(CollisionWorld(scene.vkc_model, statics));
  }
  state.counters["checked_pairs"] = scene.world->num_checked_pairs();
}
BENCHMARK(BM_BuildWorld)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace uamp::planner

BENCHMARK_MAIN();
