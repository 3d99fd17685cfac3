// Queries allocate nothing of their own: pairs decided without FCL (boxes against boxes at margin
// 0, spheres and capsules against each other) allocate nothing at all; FCL's collide and GJK
// allocate their shape wrappers internally. The bundled UAM and cabinet are boxes only, so their
// yes/no checks never allocate. Counted by replacing the global operator new for this test
// executable.

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <random>

#include "collision_scenes.h"
#include "test_util.h"
#include "uamp/collision/collision.h"
#include "uamp/model_io/urdf.h"
#include "uamp/model/vkc.h"

namespace {
thread_local long allocations = 0;
}  // namespace

void* operator new(std::size_t size) {
  ++allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace uamp::planner {
namespace {

TEST(CollisionAllocation, InCollisionOnTheBundledModelsDoesNotAllocate) {
  const UrdfImport uam = LoadUrdfFile(test::SourceDir() + "/models/uam.urdf");
  const UrdfImport cabinet = LoadUrdfFile(test::SourceDir() + "/models/objects/cabinet.urdf");
  const Vkc vkc =
      Vkc::Build({uam.model, uam.robot.end_effector, uam.robot.gripper_joint, uam.robot.arm_joints},
                 uam.model->HomePositions(), {});
  Eigen::VectorXd door(1);
  door << 0.6;
  const CollisionWorld world(
      vkc.shared_model(),
      {MakeStaticBody("cabinet", *cabinet.model, test::Translation(1.0, 0, 0), door),
       MakeStaticBody("floor", test::BoxGeometry({6, 6, 0.1}), test::Translation(0, 0, -0.05))});
  CollisionWorkspace ws(world);
  std::mt19937 rng(51);
  KinematicsData kinematics = MakeKinematicsData(vkc.model());
  std::vector<std::vector<Eigen::Isometry3d>> states;
  const Eigen::VectorXd lo = vkc.model().PositionLowerLimits();
  const Eigen::VectorXd hi = vkc.model().PositionUpperLimits();
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 2000; ++i) {
    Eigen::VectorXd q(vkc.num_positions());
    for (int k = 0; k < q.size(); ++k) q[k] = lo[k] + (hi[k] - lo[k]) * u(rng);
    const double base_lo[6] = {0.1, -0.6, 0.25, -0.3, -0.3, -M_PI};
    const double base_hi[6] = {0.9, 0.6, 1.3, 0.3, 0.3, M_PI};
    for (int k = 0; k < 6; ++k) {
      q[vkc.base_variables()[k]] = base_lo[k] + (base_hi[k] - base_lo[k]) * u(rng);
    }
    CalcForwardKinematics(vkc.model(), Eigen::Isometry3d::Identity(), q, &kinematics);
    states.push_back(kinematics.X_WL);
  }
  int colliding = 0;
  const long before = allocations;
  for (const auto& X_WL : states) colliding += InCollision(world, X_WL, &ws);
  EXPECT_EQ(allocations - before, 0);
  EXPECT_GT(colliding, 200);  // Both outcomes were exercised.
  EXPECT_LT(colliding, 1800);
  EXPECT_EQ(ws.stats().narrowphase_calls, 0);
}

TEST(CollisionAllocation, SignedDistancesReuseTheirOutput) {
  // Spheres and capsules only: closed forms throughout, so nothing reaches FCL.
  auto moving = test::SingleLinkModel(
      "a", {test::MakeShape(test::SphereGeometry(0.1)),
            test::MakeShape(test::CapsuleGeometry(0.05, 0.3), test::Translation(0.2, 0, 0))});
  const CollisionWorld world(
      moving, {MakeStaticBody("b", test::CapsuleGeometry(0.1, 1.0), test::Translation(0.5, 0, 0)),
               MakeStaticBody("c", test::SphereGeometry(0.2), test::Translation(0, 0.6, 0))});
  CollisionWorkspace ws(world);
  std::vector<DistancePair> pairs;
  std::vector<Eigen::Isometry3d> X_WL = {Eigen::Isometry3d::Identity()};
  ASSERT_TRUE(SignedDistances(world, X_WL, 10.0, &ws, &pairs, DistancePairing::kEveryPiecePair));
  const long before = allocations;
  for (int i = 0; i < 100; ++i) {
    X_WL[0].translation().x() = 0.001 * i;
    ASSERT_TRUE(SignedDistances(world, X_WL, 10.0, &ws, &pairs, DistancePairing::kEveryPiecePair));
    (void)MinDistance(world, X_WL, &ws);
  }
  EXPECT_EQ(allocations - before, 0);
  EXPECT_EQ(pairs.size(), 4u);
}

}  // namespace
}  // namespace uamp::planner
