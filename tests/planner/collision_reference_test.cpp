// The collision world against a brute-force reference: every non-allowed shape pair of the UAM
// stand-in in the cabinet scene checked directly with FCL, without any of the world's culling. This
// shows that the bounding-volume prefilters never hide a collision and that the allowed-collision
// matrix is honoured (an allowed pair never makes a state collide).

#include <fcl/fcl.h>
#include <gtest/gtest.h>

#include <random>

#include "collision_analytic.h"
#include "collision_scenes.h"
#include "uamp/collision/collision.h"

namespace uamp::planner {
namespace {

std::shared_ptr<fcl::CollisionGeometryd> ReferenceGeometry(const Geometry& g) {
  switch (g.type) {
    case GeometryType::kBox:
      return std::make_shared<fcl::Boxd>(g.box_size);
    case GeometryType::kSphere:
      return std::make_shared<fcl::Sphered>(g.radius);
    case GeometryType::kCapsule:
      return std::make_shared<fcl::Capsuled>(g.radius, g.length);
    case GeometryType::kCylinder:
      return std::make_shared<fcl::Cylinderd>(g.radius, g.length);
    case GeometryType::kMesh:
      break;
  }
  return nullptr;
}

// Signed distance of a world point to a primitive shape on a link at X_WL.
double PointShapeSignedDistance(const Eigen::Vector3d& p_W, const Shape& shape,
                                const Eigen::Isometry3d& X_WL) {
  const Eigen::Isometry3d X_WG = X_WL * shape.X_LG;
  const Geometry& g = shape.geometry;
  switch (g.type) {
    case GeometryType::kBox:
      return test::PointBoxSignedDistance(X_WG.inverse() * p_W, 0.5 * g.box_size);
    case GeometryType::kSphere:
      return (p_W - X_WG.translation()).norm() - g.radius;
    case GeometryType::kCapsule:
      return test::PointCapsuleSignedDistance(p_W, X_WG, g.radius, g.length);
    default:
      break;
  }
  return std::nan("");
}

struct ReferenceShape {
  CollisionLinkId link;
  std::shared_ptr<fcl::CollisionGeometryd> geometry;
  Eigen::Isometry3d X_LG;  // Moving: in the link; static: in the world.
};

// Minimum over every checked shape pair of FCL's unsigned distance (−1 when they overlap), and
// whether any pair collides (fcl::collide).
struct Reference {
  double min_distance = std::numeric_limits<double>::infinity();
  bool colliding = false;
};

class BruteForce {
 public:
  explicit BruteForce(const CollisionWorld& world) : world_(world) {
    const Model& model = world.moving_model();
    for (int i = 0; i < model.num_links(); ++i) {
      for (const Shape& s : model.link(i).collisions) {
        moving_.push_back(
            {{CollisionLinkId::kMovingBody, i}, ReferenceGeometry(s.geometry), s.X_LG});
      }
    }
    for (int b = 0; b < static_cast<int>(world.static_bodies().size()); ++b) {
      const StaticBody& body = world.static_bodies()[b];
      for (int l = 0; l < static_cast<int>(body.links.size()); ++l) {
        for (const Shape& s : body.links[l].collisions) {
          static_.push_back({{b, l}, ReferenceGeometry(s.geometry), body.links[l].X_WL * s.X_LG});
        }
      }
    }
  }

  Reference Evaluate(const std::vector<Eigen::Isometry3d>& X_WL) const {
    Reference r;
    auto visit = [&](const ReferenceShape& a, const Eigen::Isometry3d& X_WA,
                     const ReferenceShape& b, const Eigen::Isometry3d& X_WB) {
      if (world_.WhyAllowed(a.link, b.link)) return;
      fcl::CollisionRequestd creq;
      fcl::CollisionResultd cres;
      fcl::collide(a.geometry.get(), X_WA, b.geometry.get(), X_WB, creq, cres);
      r.colliding = r.colliding || cres.isCollision();
      fcl::DistanceRequestd dreq(false, false, 0.0, 0.0, 1e-12);
      fcl::DistanceResultd dres;
      fcl::distance(a.geometry.get(), X_WA, b.geometry.get(), X_WB, dreq, dres);
      r.min_distance = std::min(r.min_distance, dres.min_distance);
    };
    for (std::size_t i = 0; i < moving_.size(); ++i) {
      const Eigen::Isometry3d X_WA = X_WL[moving_[i].link.link] * moving_[i].X_LG;
      for (const ReferenceShape& s : static_) visit(moving_[i], X_WA, s, s.X_LG);
      for (std::size_t j = i + 1; j < moving_.size(); ++j) {
        if (moving_[j].link == moving_[i].link) continue;
        visit(moving_[i], X_WA, moving_[j], X_WL[moving_[j].link.link] * moving_[j].X_LG);
      }
    }
    return r;
  }

 private:
  const CollisionWorld& world_;
  std::vector<ReferenceShape> moving_, static_;
};

TEST(CollisionReference, CullingNeverHidesACollision) {
  const test::CabinetScene scene = test::MakeCabinetScene(0.6, /*held_box=*/true);
  const std::vector<std::string> names = scene.uam->PositionNames();
  ASSERT_EQ(names[0], "base_x");
  ASSERT_EQ(names[5], "base_yaw");
  std::mt19937 rng(21);
  KinematicsData kinematics = MakeKinematicsData(*scene.uam);
  for (double margin : {0.0, 0.02}) {
    CollisionWorldOptions options;
    options.safety_margin = margin;
    CollisionWorld world(scene.uam, scene.statics, options);
    CollisionWorkspace ws(world);
    BruteForce reference(world);
    int colliding = 0, free = 0, self = 0, compared_distances = 0;
    for (int trial = 0; trial < 3000; ++trial) {
      const Eigen::VectorXd q = test::RandomUamConfiguration(*scene.uam, rng);
      CalcForwardKinematics(*scene.uam, Eigen::Isometry3d::Identity(), q, &kinematics);
      const Reference expected = reference.Evaluate(kinematics.X_WL);
      CollidingPair first;
      const bool actual = InCollision(world, kinematics.X_WL, &ws, &first);
      if (margin == 0.0) {
        ASSERT_EQ(actual, expected.colliding)
            << "trial " << trial << " min distance " << expected.min_distance;
      } else {
        if (std::abs(expected.min_distance - margin) < 1e-5) continue;
        ASSERT_EQ(actual, expected.min_distance < margin)
            << "trial " << trial << " reference min distance " << expected.min_distance;
      }
      if (actual) {
        ASSERT_FALSE(
            world.WhyAllowed(CollisionLinkId{CollisionLinkId::kMovingBody, first.link_a}, first.b))
            << DescribePair(world, first.link_a, first.b);
        self += first.b.is_moving();
      }
      (actual ? colliding : free)++;
      // The clearance agrees with FCL's distance where both are distances (no overlap). At its
      // default tolerance FCL's GJK stops early on capsules (by up to 5e-4 m in this scene), so
      // the reference runs at 1e-12. The closest pair's witness points must lie on their shapes:
      // its distance is one the shapes really attain.
      DistancePair closest;
      const double clearance = MinDistance(world, kinematics.X_WL, &ws,
                                           std::numeric_limits<double>::infinity(), &closest);
      if (expected.min_distance > 1e-4) {
        const Shape& shape_a = scene.uam->link(closest.link_a).collisions[closest.shape_a];
        const Shape& shape_b = closest.b.is_moving()
                                   ? scene.uam->link(closest.b.link).collisions[closest.shape_b]
                                   : world.static_bodies()[closest.b.body]
                                         .links[closest.b.link]
                                         .collisions[closest.shape_b];
        const Eigen::Isometry3d X_WLB =
            closest.b.is_moving()
                ? kinematics.X_WL[closest.b.link]
                : world.static_bodies()[closest.b.body].links[closest.b.link].X_WL;
        ASSERT_NEAR(
            PointShapeSignedDistance(closest.p_WA, shape_a, kinematics.X_WL[closest.link_a]), 0.0,
            1e-9);
        ASSERT_NEAR(PointShapeSignedDistance(closest.p_WB, shape_b, X_WLB), 0.0, 1e-9);
        ASSERT_NEAR((closest.p_WA - closest.p_WB).norm(), clearance, 1e-12);
        ASSERT_LE(clearance, expected.min_distance + 1e-9) << "trial " << trial;
        ASSERT_NEAR(clearance, expected.min_distance, 1e-7)
            << "trial " << trial << " closest " << DescribePair(world, closest.link_a, closest.b)
            << " shapes " << closest.shape_a << ", " << closest.shape_b << " status "
            << static_cast<int>(closest.status) << " p_WA " << closest.p_WA.transpose() << " p_WB "
            << closest.p_WB.transpose();
        ++compared_distances;
      } else if (expected.min_distance < 0.0) {
        ASSERT_LT(clearance, 1e-9) << "trial " << trial;
      }
    }
    // The scene exercises both outcomes, self-collisions and the distance comparison.
    EXPECT_GT(colliding, 300) << "margin " << margin;
    EXPECT_GT(free, 300) << "margin " << margin;
    EXPECT_GT(self, 10) << "margin " << margin;
    EXPECT_GT(compared_distances, 300) << "margin " << margin;
    EXPECT_EQ(ws.stats().fcl_failures, 0);
  }
}

}  // namespace
}  // namespace uamp::planner
