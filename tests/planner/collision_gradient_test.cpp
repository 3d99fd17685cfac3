// Gradients of signed distance, ∂d/∂q = n_Wᵀ (J_v(A at p_WA) − J_v(B at p_WB)), against central
// differences of the whole signed-distance function of q (forward kinematics, then the query).

#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <random>
#include <tuple>

#include "collision_scenes.h"
#include "test_util.h"
#include "uamp/collision/collision.h"

namespace uamp::planner {
namespace {

using test::BoxGeometry;
using test::CapsuleGeometry;
using test::MakeShape;
using test::SphereGeometry;

using PairKey = std::tuple<int, int, int, int, int, int, int>;
PairKey Key(const DistancePair& p) {
  return {p.link_a, p.b.body, p.b.link, p.shape_a, p.shape_b, p.piece_a, p.piece_b};
}

std::map<PairKey, DistancePair> DistancesAt(const CollisionWorld& world, const Eigen::VectorXd& q,
                                            KinematicsData* kinematics, CollisionWorkspace* ws) {
  CalcForwardKinematics(world.moving_model(), Eigen::Isometry3d::Identity(), q, kinematics);
  std::vector<DistancePair> pairs;
  EXPECT_TRUE(
      SignedDistances(world, kinematics->X_WL, 10.0, ws, &pairs, DistancePairing::kEveryPiecePair));
  std::map<PairKey, DistancePair> out;
  for (const DistancePair& p : pairs) out[Key(p)] = p;
  return out;
}

constexpr double kKinkJump = 0.05;

struct GradientCheck {
  int checked = 0;
  int kinks = 0;  // Pairs whose one-sided differences disagree: not differentiable within h.
  int penetrating = 0;
  int self = 0;
  double worst = 0.0;
};

// For every pair at q: the analytic gradient against central differences with step h. Pairs that
// touch (|d| < 1e-4) are skipped, and so are pairs whose forward and backward differences
// disagree by more than kKinkJump: the distance has a kink within h of q there (e.g. a thin
// slab deep inside a box, halfway between its two exits). A wrong gradient of a smooth distance
// is still caught: its one-sided differences agree with each other, not with the gradient.
// `which`: +1 separated pairs only, −1 overlapping pairs only, 0 both.
void CheckGradients(const CollisionWorld& world, const Eigen::VectorXd& q, double h,
                    double tolerance, GradientCheck* check, int which = 0) {
  const Model& model = world.moving_model();
  KinematicsData kinematics = MakeKinematicsData(model);
  CollisionWorkspace ws(world);
  const std::map<PairKey, DistancePair> at_q = DistancesAt(world, q, &kinematics, &ws);
  std::map<PairKey, Eigen::VectorXd> analytic;
  CalcForwardKinematics(model, Eigen::Isometry3d::Identity(), q, &kinematics);
  for (const auto& [key, pair] : at_q) {
    Eigen::VectorXd gradient(model.num_positions());
    CalcSignedDistanceGradient(world, kinematics, pair, &ws, gradient);
    analytic[key] = gradient;
  }
  std::map<PairKey, Eigen::VectorXd> numeric;
  for (const auto& [key, pair] : at_q) numeric[key] = Eigen::VectorXd::Zero(model.num_positions());
  std::map<PairKey, bool> kink;
  std::map<PairKey, bool> usable;
  for (const auto& [key, pair] : at_q) {
    usable[key] = pair.status == DistanceStatus::kOk && std::abs(pair.distance) > 1e-4 &&
                  (which == 0 || (which > 0) == (pair.distance > 0.0));
  }
  for (int i = 0; i < model.num_positions(); ++i) {
    Eigen::VectorXd qp = q, qm = q;
    qp[i] += h;
    qm[i] -= h;
    const auto plus = DistancesAt(world, qp, &kinematics, &ws);
    const auto minus = DistancesAt(world, qm, &kinematics, &ws);
    for (const auto& [key, pair] : at_q) {
      auto p = plus.find(key), m = minus.find(key);
      if (p == plus.end() || m == minus.end() || p->second.status != DistanceStatus::kOk ||
          m->second.status != DistanceStatus::kOk) {
        usable[key] = false;
        continue;
      }
      numeric[key][i] = (p->second.distance - m->second.distance) / (2 * h);
      const double forward = (p->second.distance - pair.distance) / h;
      const double backward = (pair.distance - m->second.distance) / h;
      // Smooth curvature separates them by h·|d''| (≤ 1e-3 at these steps); a kink by O(1).
      if (std::abs(forward - backward) > kKinkJump) kink[key] = true;
    }
  }
  for (const auto& [key, pair] : at_q) {
    if (!usable[key]) continue;
    if (kink[key]) {
      ++check->kinks;
      continue;
    }
    ASSERT_TRUE(test::MatricesNear(analytic[key], numeric[key], tolerance))
        << DescribePair(world, pair.link_a, pair.b) << " shapes " << pair.shape_a << ", "
        << pair.shape_b << " distance " << pair.distance;
    check->worst = std::max(check->worst, (analytic[key] - numeric[key]).cwiseAbs().maxCoeff());
    ++check->checked;
    check->penetrating += pair.distance < 0.0;
    check->self += pair.b.is_moving();
  }
}

// A free-flying chain of spheres, capsules and boxes (a VKC-like virtual base, then a revolute
// and a prismatic joint) among static primitives; its first and last links may collide.
std::shared_ptr<Model> PrimitiveChain() {
  auto model = std::make_shared<Model>("zoo");
  const int last_virtual = test::AddVirtualBase(model.get());
  Link body{.name = "body"};
  body.collisions = {MakeShape(SphereGeometry(0.08)),
                     MakeShape(CapsuleGeometry(0.03, 0.2), test::Translation(0.1, 0, 0))};
  const int ib = model->AddLink(body);
  test::AttachToVirtualBase(model.get(), last_virtual, ib);
  Link arm{.name = "arm"};
  arm.collisions = {MakeShape(BoxGeometry({0.25, 0.04, 0.06}), test::Translation(0.125, 0, 0))};
  const int ia = model->AddLink(arm);
  model->AddJoint(test::MakeJoint("elbow", JointType::kRevolute, ib, ia,
                                  test::Translation(0.25, 0, 0),
                                  Eigen::Vector3d(0.3, 0.2, 1.0).normalized(), -3, 3));
  Link tip{.name = "tip"};
  tip.collisions = {MakeShape(CapsuleGeometry(0.02, 0.1)), MakeShape(SphereGeometry(0.04))};
  const int it = model->AddLink(tip);
  model->AddJoint(test::MakeJoint("slide", JointType::kPrismatic, ia, it,
                                  test::Translation(0.25, 0, 0), Eigen::Vector3d::UnitX(), -0.3,
                                  0.3));
  model->Finalize();
  return model;
}

TEST(CollisionGradient, PrimitivePairsMatchCentralDifferences) {
  auto chain = PrimitiveChain();
  std::vector<StaticBody> statics = {
      MakeStaticBody("ball", SphereGeometry(0.1), test::Translation(0.3, 0.2, 0.0)),
      MakeStaticBody("crate", BoxGeometry({0.2, 0.3, 0.25}),
                     PoseFromXyzRpy({0.0, -0.3, 0.1}, {0.3, 0.2, 0.5})),
      MakeStaticBody("pole", CapsuleGeometry(0.04, 0.6),
                     PoseFromXyzRpy({-0.2, 0.1, 0.0}, {1.2, 0.0, 0.3}))};
  CollisionWorldOptions options;
  options.allow_overlaps_at_reference = false;
  CollisionWorld world(chain, statics, options);
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  // Closed forms and polished GJK witnesses are exact to rounding: with h = 1e-6 the central
  // difference is good to ~1e-16/h + h²·|d'''| ≈ 1e-9.
  const double h = 1e-6, tolerance = 1e-6;
  GradientCheck check;
  for (int trial = 0; trial < 150; ++trial) {
    Eigen::VectorXd q(chain->num_positions());
    q << 0.2 * u(rng), 0.2 * u(rng), 0.2 * u(rng), M_PI * u(rng), 0.5 * M_PI * u(rng),
        M_PI * u(rng), 3.0 * u(rng), 0.3 * u(rng);
    CheckGradients(world, q, h, tolerance, &check);
    if (::testing::Test::HasFatalFailure()) {
      ADD_FAILURE() << "trial " << trial;
      return;
    }
  }
  // Both separated and penetrating pairs, and self pairs, were compared.
  EXPECT_GT(check.checked, 1000);
  EXPECT_LT(check.kinks, check.checked / 20);
  EXPECT_GT(check.penetrating, 50);
  EXPECT_GT(check.self, 50);
  std::printf("primitive pairs: %d checked (%d overlapping, %d self), %d kinks, worst %.2e\n",
              check.checked, check.penetrating, check.self, check.kinks, check.worst);
}

TEST(CollisionGradient, UamInTheCabinetSceneMatchesCentralDifferences) {
  const test::CabinetScene scene = test::MakeCabinetScene(0.6, /*held_box=*/true);
  CollisionWorld world(scene.uam, scene.statics);
  std::mt19937 rng(32);
  // Separated pairs (polished GJK witnesses, closed forms) and overlapping ones (separating-axis
  // depth) are exact to rounding, so h = 1e-6 as above, for both.
  GradientCheck separated, overlapping;
  for (int trial = 0; trial < 80; ++trial) {
    const Eigen::VectorXd q = test::RandomUamConfiguration(*scene.uam, rng);
    KinematicsData kinematics = MakeKinematicsData(*scene.uam);
    CollisionWorkspace ws(world);
    CalcForwardKinematics(*scene.uam, Eigen::Isometry3d::Identity(), q, &kinematics);
    CheckGradients(world, q, 1e-6, 1e-6, &separated, +1);
    if (MinDistance(world, kinematics.X_WL, &ws) < 0.0) {
      CheckGradients(world, q, 1e-6, 1e-6, &overlapping, -1);
    }
    if (::testing::Test::HasFatalFailure()) {
      ADD_FAILURE() << "trial " << trial;
      return;
    }
  }
  std::printf(
      "UAM: %d separated pairs (worst %.2e), %d overlapping (worst %.2e), %d self, %d kinks\n",
      separated.checked, separated.worst, overlapping.checked, overlapping.worst,
      separated.self + overlapping.self, separated.kinks + overlapping.kinks);
  EXPECT_GT(separated.checked, 200);
  EXPECT_LT(separated.kinks + overlapping.kinks, (separated.checked + overlapping.checked) / 20);
  EXPECT_GT(overlapping.penetrating, 10);
  EXPECT_GT(separated.self + overlapping.self, 20);
}

TEST(CollisionGradient, StaticPairGradientIsTheNormalTimesThePointJacobian) {
  // A sphere on a prismatic x joint beside a wall: ∂d/∂x = n_x exactly.
  auto model = std::make_shared<Model>("slider");
  const int root = model->AddLink(Link{.name = "rail"});
  Link ball{.name = "ball"};
  ball.collisions = {MakeShape(SphereGeometry(0.1))};
  const int ib = model->AddLink(ball);
  model->AddJoint(test::MakeJoint("x", JointType::kPrismatic, root, ib,
                                  Eigen::Isometry3d::Identity(), Eigen::Vector3d::UnitX(), -1, 1));
  model->Finalize();
  CollisionWorld world(
      model, {MakeStaticBody("wall", BoxGeometry({0.1, 2, 2}), test::Translation(1.0, 0, 0))});
  CollisionWorkspace ws(world);
  KinematicsData kinematics = MakeKinematicsData(*model);
  CalcForwardKinematics(*model, Eigen::Isometry3d::Identity(), Eigen::VectorXd::Constant(1, 0.2),
                        &kinematics);
  std::vector<DistancePair> pairs;
  ASSERT_TRUE(SignedDistances(world, kinematics.X_WL, 1.0, &ws, &pairs));
  ASSERT_EQ(pairs.size(), 1u);
  EXPECT_NEAR(pairs[0].distance, 0.95 - 0.2 - 0.1, 1e-12);
  Eigen::VectorXd gradient(1);
  CalcSignedDistanceGradient(world, kinematics, pairs[0], &ws, gradient);
  EXPECT_NEAR(gradient[0], -1.0, 1e-12);
}

}  // namespace
}  // namespace uamp::planner
