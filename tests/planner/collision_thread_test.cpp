// Thread safety: threads sharing one world (and its FCL geometry), each with its own workspace,
// give the same answers as one thread alone; and FCL is not driven into its failure modes by the
// nearly touching polytopes that the narrow phase hands it.

#include <gtest/gtest.h>

#include <random>
#include <thread>

#include "collision_scenes.h"
#include "uamp/collision/collision.h"

namespace uamp::planner {
namespace {

struct Answer {
  bool colliding = false;
  CollidingPair first;
  double clearance = 0.0;
  std::vector<DistancePair> pairs;
};

bool Same(const Answer& x, const Answer& y) {
  if (x.colliding != y.colliding || x.first.link_a != y.first.link_a || !(x.first.b == y.first.b)) {
    return false;
  }
  // Bitwise: the same inputs must take the same path through the same code.
  if (!(x.clearance == y.clearance) || x.pairs.size() != y.pairs.size()) return false;
  for (std::size_t i = 0; i < x.pairs.size(); ++i) {
    const DistancePair& a = x.pairs[i];
    const DistancePair& b = y.pairs[i];
    if (a.link_a != b.link_a || !(a.b == b.b) || a.shape_a != b.shape_a || a.shape_b != b.shape_b ||
        !(a.distance == b.distance) || a.p_WA != b.p_WA || a.p_WB != b.p_WB || a.n_W != b.n_W ||
        a.status != b.status) {
      return false;
    }
  }
  return true;
}

Answer Ask(const CollisionWorld& world, const std::vector<Eigen::Isometry3d>& X_WL,
           CollisionWorkspace* ws) {
  Answer answer;
  answer.colliding = InCollision(world, X_WL, ws, &answer.first);
  answer.clearance = MinDistance(world, X_WL, ws, 1.0);
  EXPECT_TRUE(SignedDistances(world, X_WL, 0.05, ws, &answer.pairs));
  return answer;
}

TEST(CollisionThreads, TwoThreadsOnOneWorldAgreeWithOneThread) {
  const test::CabinetScene scene = test::MakeCabinetScene(0.4, /*held_box=*/true);
  CollisionWorldOptions options;
  options.safety_margin = 0.005;
  const CollisionWorld world(scene.uam, scene.statics, options);
  constexpr int kStates = 10000;
  std::mt19937 rng(41);
  std::vector<std::vector<Eigen::Isometry3d>> states;
  KinematicsData kinematics = MakeKinematicsData(*scene.uam);
  for (int i = 0; i < kStates; ++i) {
    CalcForwardKinematics(*scene.uam, Eigen::Isometry3d::Identity(),
                          test::RandomUamConfiguration(*scene.uam, rng), &kinematics);
    states.push_back(kinematics.X_WL);
  }
  std::vector<Answer> reference(kStates);
  {
    CollisionWorkspace ws(world);
    for (int i = 0; i < kStates; ++i) reference[i] = Ask(world, states[i], &ws);
  }
  int colliding = 0;
  for (const Answer& a : reference) colliding += a.colliding;
  ASSERT_GT(colliding, kStates / 10);
  ASSERT_LT(colliding, kStates * 9 / 10);

  // Both threads go through every state, in opposite orders, so that they work on different
  // states at the same time and on the same state around the middle.
  std::vector<int> mismatches(2, 0);
  auto run = [&](int id) {
    CollisionWorkspace ws(world);
    for (int k = 0; k < kStates; ++k) {
      const int i = id == 0 ? k : kStates - 1 - k;
      if (!Same(Ask(world, states[i], &ws), reference[i])) ++mismatches[id];
    }
  };
  std::thread first(run, 0), second(run, 1);
  first.join();
  second.join();
  EXPECT_EQ(mismatches[0], 0);
  EXPECT_EQ(mismatches[1], 0);
}

TEST(CollisionRobustness, NearlyTouchingPolytopesNeitherCrashNorFail) {
  // Level boxes, capsules and mesh hulls brought within 1e-12..1e-3 m of touching (or that deep
  // into each other) — where EPA degenerates — checked through every query.
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const std::vector<Geometry> shapes = {
      test::BoxGeometry({0.15, 0.15, 0.035}), test::CapsuleGeometry(0.012, 0.1),
      test::MeshGeometry(test::BoxMesh({0.1, 0.2, 0.05})), test::CylinderGeometry(0.05, 0.2)};
  int cases = 0;
  for (const Geometry& a : shapes) {
    for (const Geometry& b : shapes) {
      auto moving = test::SingleLinkModel("a", {test::MakeShape(a)});
      CollisionWorld world(moving, {MakeStaticBody("b", b, test::Translation(0.0, 0.0, 0.0))});
      CollisionWorkspace ws(world);
      for (int trial = 0; trial < 500; ++trial) {
        // Find the touching height above b by bisection on InCollision, then offset.
        // Small sideways offsets, so that the shapes overlap at z = 0 and touch at one height.
        Eigen::Isometry3d X = test::Translation(0.01 * (u(rng) - 0.5), 0.01 * (u(rng) - 0.5), 0.0);
        if (trial % 2)
          X.linear() =
              Eigen::AngleAxisd(0.5 * M_PI * u(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix();
        double lo = 0.0, hi = 1.0;
        ASSERT_TRUE(InCollision(world, {X}, &ws));
        for (int it = 0; it < 60; ++it) {
          X.translation().z() = 0.5 * (lo + hi);
          (InCollision(world, {X}, &ws) ? lo : hi) = 0.5 * (lo + hi);
        }
        const double offset = std::pow(10.0, -3.0 - 9.0 * u(rng)) * (u(rng) < 0.5 ? -1 : 1);
        X.translation().z() = hi + offset;
        std::vector<DistancePair> pairs;
        (void)InCollision(world, {X}, &ws);
        ASSERT_TRUE(SignedDistances(world, {X}, 1.0, &ws, &pairs));
        ASSERT_EQ(pairs.size(), 1u);
        ASSERT_NE(pairs[0].status, DistanceStatus::kFallback)
            << "trial " << trial << " shapes " << static_cast<int>(a.type) << ", "
            << static_cast<int>(b.type) << " offset " << offset << " rotated " << trial % 2;
        ASSERT_TRUE(std::isfinite(pairs[0].distance));
        ASSERT_LT(std::abs(pairs[0].distance), 2e-3)
            << "trial " << trial << " shapes " << static_cast<int>(a.type) << ", "
            << static_cast<int>(b.type) << " offset " << offset << " rotated " << trial % 2 << " z "
            << X.translation().z() << " n " << pairs[0].n_W.transpose();
        ++cases;
      }
      EXPECT_EQ(ws.stats().fcl_failures, 0);
    }
  }
  EXPECT_EQ(cases, 16 * 500);
}

}  // namespace
}  // namespace uamp::planner
