// The collision world on hand-built scenes: distances, witness points and normals against closed
// forms, yes/no collision with a safety margin, meshes and their hulls, error messages and
// non-finite input.

#include "uamp/collision/collision.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>

#include "collision_analytic.h"
#include "collision_scenes.h"
#include "test_util.h"
#include "uamp/model/math.h"

namespace uamp::planner {
namespace {

using test::BoxGeometry;
using test::CapsuleGeometry;
using test::CylinderGeometry;
using test::MakeShape;
using test::SphereGeometry;
using ::testing::HasSubstr;

Eigen::Isometry3d RandomPose(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Quaterniond q(u(rng), u(rng), u(rng), u(rng));
  if (q.norm() < 1e-3) q = Eigen::Quaterniond::Identity();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = q.normalized().toRotationMatrix();
  X.translation() = scale * Eigen::Vector3d(u(rng), u(rng), u(rng));
  return X;
}

// One moving link "a" carrying geometry A against a static body "b" with geometry B.
struct PairScene {
  std::shared_ptr<Model> moving;
  CollisionWorld world;
  PairScene(const Geometry& a, const Geometry& b, const Eigen::Isometry3d& X_WB,
            double margin = 0.0)
      : moving(test::SingleLinkModel("a", {MakeShape(a)})),
        world(moving, {MakeStaticBody("b", b, X_WB)}, Options(margin)) {}
  static CollisionWorldOptions Options(double margin) {
    CollisionWorldOptions o;
    o.safety_margin = margin;
    return o;
  }
};

// The closest pair of a pair scene at X_WA (there is exactly one piece pair for primitives).
DistancePair Closest(const PairScene& scene, const Eigen::Isometry3d& X_WA,
                     CollisionWorkspace* ws) {
  std::vector<DistancePair> pairs;
  EXPECT_TRUE(SignedDistances(scene.world, {X_WA}, 100.0, ws, &pairs));
  EXPECT_EQ(pairs.size(), 1u);
  return pairs.empty() ? DistancePair{} : pairs[0];
}

// Checks a pair's self-consistency and that it matches the closed form `expected`; `on_a` and
// `on_b` give signed distances of a world point to A and B (witness points lie on the surfaces).
template <typename OnA, typename OnB>
::testing::AssertionResult PairMatches(const DistancePair& pair, double expected, OnA on_a,
                                       OnB on_b, double tolerance) {
  std::ostringstream s;
  if (pair.status != DistanceStatus::kOk) s << "status " << static_cast<int>(pair.status) << "; ";
  if (std::abs(pair.distance - expected) > tolerance) {
    s << "distance " << pair.distance << " vs closed form " << expected << " (difference "
      << pair.distance - expected << ", tolerance " << tolerance << "); ";
  }
  if (std::abs(pair.n_W.norm() - 1.0) > 1e-9) s << "|n| = " << pair.n_W.norm() << "; ";
  const double along = pair.n_W.dot(pair.p_WA - pair.p_WB);
  if (std::abs(along - pair.distance) > tolerance) {
    s << "nᵀ(p_A − p_B) = " << along << " vs distance " << pair.distance << "; ";
  }
  if (std::abs(on_a(pair.p_WA)) > tolerance) {
    s << "p_WA " << pair.p_WA.transpose() << " is " << on_a(pair.p_WA) << " off A; ";
  }
  if (std::abs(on_b(pair.p_WB)) > tolerance) {
    s << "p_WB " << pair.p_WB.transpose() << " is " << on_b(pair.p_WB) << " off B; ";
  }
  if (s.str().empty()) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << s.str();
}

constexpr double kDistanceTolerance = 1e-6;
constexpr int kTrials = 400;

TEST(CollisionDistance, SphereSphereMatchesClosedForm) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> radius(0.02, 0.3);
  for (int trial = 0; trial < kTrials; ++trial) {
    const double ra = radius(rng), rb = radius(rng);
    const Eigen::Isometry3d X_WB = RandomPose(rng, 1.0);
    PairScene scene(SphereGeometry(ra), SphereGeometry(rb), X_WB);
    CollisionWorkspace ws(scene.world);
    const Eigen::Isometry3d X_WA = RandomPose(rng, 1.0) * Eigen::Translation3d(0, 0, 0);
    Eigen::Isometry3d X = X_WA;
    // Half the trials close to B, so that many penetrate.
    if (trial % 2)
      X.translation() = X_WB.translation() +
                        0.4 * (X_WA.translation() - X_WB.translation()).normalized() * (ra + rb);
    const double expected = (X.translation() - X_WB.translation()).norm() - ra - rb;
    const DistancePair pair = Closest(scene, X, &ws);
    ASSERT_TRUE(PairMatches(
        pair, expected, [&](const Eigen::Vector3d& p) { return (p - X.translation()).norm() - ra; },
        [&](const Eigen::Vector3d& p) { return (p - X_WB.translation()).norm() - rb; },
        kDistanceTolerance))
        << "trial " << trial;
    // The normal points from B to A.
    if (std::abs(expected) > 1e-3) {
      ASSERT_TRUE(
          test::MatricesNear(pair.n_W, (X.translation() - X_WB.translation()).normalized(), 1e-6));
    }
  }
}

TEST(CollisionDistance, SphereBoxMatchesClosedForm) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> size(0.05, 0.6);
  for (int trial = 0; trial < kTrials; ++trial) {
    const Eigen::Vector3d box(size(rng), size(rng), size(rng));
    const double r = 0.5 * size(rng);
    const Eigen::Isometry3d X_WB = RandomPose(rng, 1.0);
    PairScene scene(SphereGeometry(r), BoxGeometry(box), X_WB);
    CollisionWorkspace ws(scene.world);
    Eigen::Isometry3d X_WA = RandomPose(rng, 0.5);
    X_WA.translation() += X_WB.translation();
    const double expected =
        test::PointBoxSignedDistance(X_WB.inverse() * X_WA.translation(), 0.5 * box) - r;
    const DistancePair pair = Closest(scene, X_WA, &ws);
    ASSERT_TRUE(PairMatches(
        pair, expected,
        [&](const Eigen::Vector3d& p) { return (p - X_WA.translation()).norm() - r; },
        [&](const Eigen::Vector3d& p) {
          return test::PointBoxSignedDistance(X_WB.inverse() * p, 0.5 * box);
        },
        kDistanceTolerance))
        << "trial " << trial << " box " << box.transpose() << " r " << r;
  }
}

TEST(CollisionDistance, CapsuleSphereAndCapsuleCapsuleMatchClosedForm) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.02, 0.4);
  for (int trial = 0; trial < kTrials; ++trial) {
    const double ra = 0.5 * u(rng), la = u(rng), rb = 0.5 * u(rng), lb = u(rng);
    const Eigen::Isometry3d X_WB = RandomPose(rng, 1.0);
    Eigen::Isometry3d X_WA = RandomPose(rng, 0.4);
    X_WA.translation() += X_WB.translation();
    Eigen::Vector3d a0, a1, b0, b1;
    test::AxisSegment(X_WA, la, &a0, &a1);
    test::AxisSegment(X_WB, lb, &b0, &b1);
    const bool spheres = trial % 2 == 0;
    // Capsule A against sphere B, or against capsule B.
    const double axis_distance =
        spheres ? (X_WB.translation() - test::ClosestOnSegment(X_WB.translation(), a0, a1)).norm()
                : test::SegmentSegmentDistance(a0, a1, b0, b1);
    if (axis_distance < 1e-3) continue;  // Crossing axes: no simple closed form for the depth.
    const double expected = axis_distance - ra - rb;
    PairScene scene(CapsuleGeometry(ra, la), spheres ? SphereGeometry(rb) : CapsuleGeometry(rb, lb),
                    X_WB);
    CollisionWorkspace ws(scene.world);
    const DistancePair pair = Closest(scene, X_WA, &ws);
    ASSERT_TRUE(PairMatches(
        pair, expected,
        [&](const Eigen::Vector3d& p) { return test::PointCapsuleSignedDistance(p, X_WA, ra, la); },
        [&](const Eigen::Vector3d& p) {
          return spheres ? (p - X_WB.translation()).norm() - rb
                         : test::PointCapsuleSignedDistance(p, X_WB, rb, lb);
        },
        kDistanceTolerance))
        << "trial " << trial;
  }
}

TEST(CollisionDistance, AlignedBoxBoxMatchesClosedForm) {
  // Boxes sharing a random orientation: the gap (or the smallest overlap) along the common axes.
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> size(0.05, 0.5);
  for (int trial = 0; trial < kTrials; ++trial) {
    const Eigen::Vector3d ha(0.5 * size(rng), 0.5 * size(rng), 0.5 * size(rng));
    const Eigen::Vector3d hb(0.5 * size(rng), 0.5 * size(rng), 0.5 * size(rng));
    const Eigen::Isometry3d X_WB = RandomPose(rng, 1.0);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const Eigen::Vector3d t(0.8 * u(rng), 0.8 * u(rng), 0.8 * u(rng));  // A in B's frame.
    Eigen::Isometry3d X_WA = X_WB * Eigen::Translation3d(t);
    const Eigen::Vector3d gap = t.cwiseAbs() - ha - hb;
    const double expected = gap.maxCoeff() > 0 ? gap.cwiseMax(0.0).norm() : gap.maxCoeff();
    // Skip near-ties between overlap axes, where the depth's witness points are ambiguous.
    if (gap.maxCoeff() < 0) {
      Eigen::Vector3d sorted = gap;
      std::sort(sorted.data(), sorted.data() + 3);
      if (sorted[2] - sorted[1] < 1e-3) continue;
    }
    PairScene scene(BoxGeometry(2 * ha), BoxGeometry(2 * hb), X_WB);
    CollisionWorkspace ws(scene.world);
    const DistancePair pair = Closest(scene, X_WA, &ws);
    ASSERT_TRUE(PairMatches(
        pair, expected,
        [&](const Eigen::Vector3d& p) {
          return test::PointBoxSignedDistance(X_WA.inverse() * p, ha);
        },
        [&](const Eigen::Vector3d& p) {
          return test::PointBoxSignedDistance(X_WB.inverse() * p, hb);
        },
        kDistanceTolerance))
        << "trial " << trial << " gap " << gap.transpose();
  }
}

TEST(CollisionDistance, CylinderIsACircumscribedPrismWithinItsBound) {
  // Sphere against the side of a cylinder: the prism's distance lies in
  // [true − r(1/cos(π/n) − 1), true].
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int sides = 16;
  for (int trial = 0; trial < kTrials; ++trial) {
    const double r = 0.05 + 0.2 * u(rng), l = 0.1 + 0.5 * u(rng), rs = 0.02 + 0.1 * u(rng);
    const Eigen::Isometry3d X_WB = RandomPose(rng, 1.0);
    const double angle = 2 * M_PI * u(rng);
    const double rho = r + rs + 0.3 * u(rng) - 0.1;
    const Eigen::Vector3d p_B(rho * std::cos(angle), rho * std::sin(angle), (u(rng) - 0.5) * l);
    const Eigen::Isometry3d X_WA(Eigen::Translation3d(X_WB * p_B));
    const double truth = test::PointCylinderSignedDistance(p_B, r, l) - rs;
    PairScene scene(SphereGeometry(rs), CylinderGeometry(r, l), X_WB);
    CollisionWorkspace ws(scene.world);
    const DistancePair pair = Closest(scene, X_WA, &ws);
    const double bound = r * (1.0 / std::cos(M_PI / sides) - 1.0);
    ASSERT_EQ(pair.status, DistanceStatus::kOk);
    ASSERT_LE(pair.distance, truth + kDistanceTolerance) << "trial " << trial;
    ASSERT_GE(pair.distance, truth - bound - kDistanceTolerance) << "trial " << trial;
  }
}

TEST(CollisionQuery, InCollisionHonoursTheSafetyMargin) {
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> size(0.05, 0.4);
  int hits = 0, misses = 0;
  for (int trial = 0; trial < 3 * kTrials; ++trial) {
    const double margin = std::array<double, 3>{0.0, 0.01, 0.05}[trial % 3];
    const Eigen::Vector3d box(size(rng), size(rng), size(rng));
    const double r = 0.5 * size(rng);
    const Eigen::Isometry3d X_WB = RandomPose(rng, 1.0);
    Eigen::Isometry3d X_WA = RandomPose(rng, 0.5);
    X_WA.translation() += X_WB.translation();
    const double d =
        test::PointBoxSignedDistance(X_WB.inverse() * X_WA.translation(), 0.5 * box) - r;
    if (std::abs(d - margin) < 1e-6) continue;
    // Each geometry pairing: sphere–box (analytic in FCL), capsule of length 0 (GJK).
    for (const Geometry& a : {SphereGeometry(r), CapsuleGeometry(r, 0.0)}) {
      PairScene scene(a, BoxGeometry(box), X_WB, margin);
      CollisionWorkspace ws(scene.world);
      CollidingPair first;
      const bool colliding = InCollision(scene.world, {X_WA}, &ws, &first);
      ASSERT_EQ(colliding, d < margin)
          << "trial " << trial << " distance " << d << " margin " << margin;
      if (colliding) {
        EXPECT_EQ(first.link_a, 0);
        EXPECT_EQ(first.b, (CollisionLinkId{0, 0}));
        EXPECT_EQ(DescribePair(scene.world, first.link_a, first.b), "a — b");
      }
      EXPECT_EQ(ws.stats().fcl_failures, 0);
      (d < margin ? hits : misses)++;
    }
  }
  EXPECT_GT(hits, 100);
  EXPECT_GT(misses, 100);
}

TEST(CollisionQuery, MinDistanceIsTheSmallestPairAndRespectsItsCap) {
  // Three static bodies around a moving sphere at the origin.
  auto moving = test::SingleLinkModel("probe", {MakeShape(SphereGeometry(0.1))});
  std::vector<StaticBody> statics = {
      MakeStaticBody("near", SphereGeometry(0.1), test::Translation(0.5, 0, 0)),
      MakeStaticBody("nearer", BoxGeometry({0.2, 0.2, 0.2}), test::Translation(0, 0.35, 0)),
      MakeStaticBody("far", CapsuleGeometry(0.05, 0.3), test::Translation(0, 0, 2.0))};
  CollisionWorld world(moving, statics);
  CollisionWorkspace ws(world);
  DistancePair closest;
  const std::vector<Eigen::Isometry3d> X_WL = {Eigen::Isometry3d::Identity()};
  EXPECT_NEAR(MinDistance(world, X_WL, &ws, 10.0, &closest), 0.15, 1e-9);
  EXPECT_EQ(world.QualifiedName(closest.b), "nearer");
  EXPECT_NEAR(closest.n_W.y(), -1.0, 1e-9);
  // Capped: nothing closer than 0.1 → the cap comes back.
  EXPECT_EQ(MinDistance(world, X_WL, &ws, 0.1), 0.1);
  std::vector<DistancePair> pairs;
  ASSERT_TRUE(SignedDistances(world, X_WL, 0.5, &ws, &pairs));
  ASSERT_EQ(pairs.size(), 2u);  // "near" at 0.3 and "nearer" at 0.15; "far" is beyond 0.5.
  EXPECT_EQ(world.QualifiedName(pairs[0].b), "near");
  EXPECT_NEAR(pairs[0].distance, 0.3, 1e-9);
  EXPECT_NEAR(pairs[1].distance, 0.15, 1e-9);
}

TEST(CollisionQuery, PerLinkPairIsTheClosestOfItsPieces) {
  // A link with three shapes against a static body with two: every piece pair vs per link pair.
  std::mt19937 rng(7);
  auto moving = test::SingleLinkModel(
      "a", {MakeShape(SphereGeometry(0.05)),
            MakeShape(BoxGeometry({0.1, 0.05, 0.2}), test::Translation(0.1, 0, 0)),
            MakeShape(CapsuleGeometry(0.03, 0.2), test::Translation(0, 0.1, 0))});
  StaticBody b;
  b.name = "b";
  b.links.push_back(StaticLink{"l",
                               test::Translation(0.3, 0, 0),
                               {MakeShape(BoxGeometry({0.1, 0.3, 0.1})),
                                MakeShape(SphereGeometry(0.08), test::Translation(0, 0, 0.2))}});
  CollisionWorld world(moving, {b});
  CollisionWorkspace ws(world);
  std::vector<DistancePair> every, closest;
  for (int trial = 0; trial < kTrials; ++trial) {
    const std::vector<Eigen::Isometry3d> X_WL = {RandomPose(rng, 0.3)};
    ASSERT_TRUE(SignedDistances(world, X_WL, 10.0, &ws, &every, DistancePairing::kEveryPiecePair));
    ASSERT_TRUE(SignedDistances(world, X_WL, 10.0, &ws, &closest));
    ASSERT_EQ(every.size(), 6u);
    ASSERT_EQ(closest.size(), 1u);
    double smallest = std::numeric_limits<double>::infinity();
    for (const DistancePair& p : every) smallest = std::min(smallest, p.distance);
    ASSERT_EQ(closest[0].distance, smallest);
    ASSERT_EQ(MinDistance(world, X_WL, &ws), smallest);
    ASSERT_EQ(world.QualifiedName(closest[0].b), "b/l");
  }
}

TEST(CollisionMesh, ExactMeshForYesNoAndItsHullForSignedDistance) {
  // A box mesh with no convex pieces: the world hulls it (Qhull), so signed distances equal the
  // box's; yes/no collision uses the triangles.
  std::mt19937 rng(8);
  const Eigen::Vector3d size(0.3, 0.2, 0.4);
  const Geometry mesh = test::MeshGeometry(test::BoxMesh(size));
  for (int trial = 0; trial < kTrials; ++trial) {
    const double r = 0.02 + 0.1 * std::uniform_real_distribution<double>(0, 1)(rng);
    const Eigen::Isometry3d X_WB = RandomPose(rng, 1.0);
    Eigen::Isometry3d X_WA = RandomPose(rng, 0.4);
    X_WA.translation() += X_WB.translation();
    const double expected =
        test::PointBoxSignedDistance(X_WB.inverse() * X_WA.translation(), 0.5 * size) - r;
    PairScene scene(SphereGeometry(r), mesh, X_WB);
    CollisionWorkspace ws(scene.world);
    const DistancePair pair = Closest(scene, X_WA, &ws);
    ASSERT_NEAR(pair.distance, expected, kDistanceTolerance) << "trial " << trial;
    // A sphere wholly inside the mesh touches no triangle: an exact mesh is a surface.
    const bool inside = expected < -2 * r;
    const bool touching = std::abs(expected) < 1e-6;
    if (!touching) {
      ASSERT_EQ(InCollision(scene.world, {X_WA}, &ws), expected < 0 && !inside)
          << "trial " << trial << " distance " << expected;
    }
  }
}

TEST(CollisionMesh, ConvexPiecesAreReportedSeparately) {
  // An L made of two boxes, given as one mesh with two convex pieces.
  auto part1 = test::BoxMesh({0.4, 0.1, 0.1}, {0.2, 0.0, 0.0});
  auto part2 = test::BoxMesh({0.1, 0.1, 0.4}, {0.0, 0.0, 0.2});
  auto whole = std::make_shared<TriangleMesh>(*part1);
  for (const Eigen::Vector3i& t : part2->triangles) {
    whole->triangles.push_back(t + Eigen::Vector3i::Constant(8));
  }
  whole->vertices.insert(whole->vertices.end(), part2->vertices.begin(), part2->vertices.end());
  const Geometry l_shape = test::MeshGeometry(whole, {part1, part2});
  // A sphere in the L's inner corner: the hull of the whole L would swallow it.
  PairScene scene(SphereGeometry(0.05), l_shape, Eigen::Isometry3d::Identity());
  CollisionWorkspace ws(scene.world);
  const Eigen::Isometry3d X_WA(Eigen::Translation3d(0.2, 0.0, 0.2));
  std::vector<DistancePair> pairs;
  ASSERT_TRUE(
      SignedDistances(scene.world, {X_WA}, 1.0, &ws, &pairs, DistancePairing::kEveryPiecePair));
  ASSERT_EQ(pairs.size(), 2u);
  EXPECT_EQ(pairs[0].piece_b, 0);
  EXPECT_EQ(pairs[1].piece_b, 1);
  EXPECT_NEAR(pairs[0].distance, 0.2 - 0.05 - 0.05, 1e-9);  // Above the horizontal bar.
  EXPECT_NEAR(pairs[1].distance, 0.2 - 0.05 - 0.05, 1e-9);  // Beside the vertical bar.
  EXPECT_FALSE(InCollision(scene.world, {X_WA}, &ws));
}

TEST(CollisionMesh, UnloadedMeshIsLeftOutWithAWarning) {
  Geometry missing;
  missing.type = GeometryType::kMesh;
  missing.mesh_file = "/nowhere/handle.stl";
  auto moving =
      test::SingleLinkModel("a", {MakeShape(missing, Eigen::Isometry3d::Identity(), "grip")});
  CollisionWorld world(moving, {});
  ASSERT_EQ(world.warnings().size(), 1u);
  EXPECT_THAT(world.warnings()[0], HasSubstr("/nowhere/handle.stl"));
  EXPECT_THAT(world.warnings()[0], HasSubstr("moving link 'a'"));
  EXPECT_THAT(world.warnings()[0], HasSubstr("'grip'"));
}

TEST(CollisionErrors, BadConfigurationIsReportedWithAnActionableMessage) {
  auto moving = test::SingleLinkModel("a", {MakeShape(SphereGeometry(0.1))});
  auto expect_throw = [&](std::vector<StaticBody> statics, const CollisionWorldOptions& options,
                          const std::string& fragment) {
    try {
      CollisionWorld world(moving, std::move(statics), options);
      ADD_FAILURE() << "no exception; expected one mentioning '" << fragment << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_THAT(e.what(), HasSubstr(fragment));
    }
  };
  CollisionWorldOptions negative;
  negative.safety_margin = -0.01;
  expect_throw({}, negative, "safety margin");
  CollisionWorldOptions few_sides;
  few_sides.cylinder_sides = 3;
  expect_throw({}, few_sides, "cylinder_sides");
  CollisionWorldOptions bad_reference;
  bad_reference.reference_positions = Eigen::VectorXd::Zero(3);
  expect_throw({}, bad_reference, "reference configuration has 3 values");
  CollisionWorldOptions typo;
  typo.allowed_pairs = {{"a", "tabel*"}};
  expect_throw({MakeStaticBody("table", BoxGeometry({1, 1, 1}), Eigen::Isometry3d::Identity())},
               typo, "pattern 'tabel*' matches no link");
  expect_throw({MakeStaticBody("t", BoxGeometry({1, 0, 1}), Eigen::Isometry3d::Identity())}, {},
               "static link 't', collision shape 0: box size must be positive");
  expect_throw({MakeStaticBody("a", SphereGeometry(1), Eigen::Isometry3d::Identity())}, {},
               "two links are both named 'a'");
  auto flat = std::make_shared<TriangleMesh>();
  expect_throw({MakeStaticBody("m", test::MeshGeometry(flat), Eigen::Isometry3d::Identity())}, {},
               "has no triangles");
  Model unfinished("loose");
  unfinished.AddLink(Link{.name = "x"});
  try {
    CollisionWorld world(std::make_shared<Model>(unfinished), {});
    ADD_FAILURE() << "no exception for an unfinalized model";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("'loose' is not finalized"));
  }
  EXPECT_THROW(MakeStaticBody("s", *moving, std::vector<Eigen::Isometry3d>(2)),
               std::invalid_argument);
}

TEST(CollisionQuery, NonFinitePosesAreConservative) {
  PairScene scene(SphereGeometry(0.1), SphereGeometry(0.1), test::Translation(5, 0, 0));
  CollisionWorkspace ws(scene.world);
  for (double bad : {std::nan(""), std::numeric_limits<double>::infinity()}) {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear()(1, 2) = bad;
    EXPECT_TRUE(InCollision(scene.world, {X}, &ws));
    EXPECT_EQ(MinDistance(scene.world, {X}, &ws), -std::numeric_limits<double>::infinity());
    std::vector<DistancePair> pairs(3);
    EXPECT_FALSE(SignedDistances(scene.world, {X}, 1.0, &ws, &pairs));
    EXPECT_TRUE(pairs.empty());
  }
  EXPECT_EQ(ws.stats().nonfinite_poses, 6);
  EXPECT_FALSE(InCollision(scene.world, {Eigen::Isometry3d::Identity()}, &ws));
}

TEST(CollisionQuery, StaticBodyFromAModelUsesItsJointValues) {
  // The stand-in cabinet with the door opened by 90°: the door leaves the front.
  auto cabinet = test::CabinetStandIn();
  Eigen::VectorXd q(1);
  q << M_PI / 2;
  const StaticBody body = MakeStaticBody("cabinet", *cabinet, Eigen::Isometry3d::Identity(), q);
  EXPECT_EQ(body.links.size(), 4u);  // door_handle_grasp has no geometry.
  auto probe = test::SingleLinkModel("probe", {MakeShape(SphereGeometry(0.02))});
  CollisionWorld world(probe, {body});
  CollisionWorkspace ws(world);
  EXPECT_TRUE(world.FindLink("cabinet/door_handle").has_value());
  // In front of the closed door's middle: free now that the door is open.
  EXPECT_FALSE(InCollision(world, {test::Translation(-0.01, 0.0, 0.35)}, &ws));
  // Where the open door is now: x = −0.25 (door along −x from the hinge at y = −0.25).
  CollidingPair first;
  EXPECT_TRUE(InCollision(world, {test::Translation(-0.25, -0.26, 0.35)}, &ws, &first));
  EXPECT_EQ(world.QualifiedName(first.b), "cabinet/door");
}

}  // namespace
}  // namespace uamp::planner
