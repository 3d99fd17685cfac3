// The allowed-collision matrix: which pairs are skipped and why, and that skipped pairs never
// report a collision while checked ones do.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "collision_scenes.h"
#include "uamp/collision/collision.h"

namespace uamp::planner {
namespace {

using test::BoxGeometry;
using test::MakeShape;
using ::testing::HasSubstr;
using ::testing::Optional;

std::string Reason(const std::optional<AllowedReason>& reason) {
  return reason ? AllowedReasonName(*reason) : "checked";
}

TEST(CollisionAcm, UamPairsAreSkippedForTheRightReasons) {
  auto uam = test::UamStandIn();
  CollisionWorldOptions options;
  options.allowed_pairs = {{"gripper_finger_*", "gripper_finger_*"}};
  const StaticBody cabinet = MakeStaticBody("cabinet", *test::CabinetStandIn(),
                                            test::Translation(1, 0, 0), Eigen::VectorXd::Zero(1));
  CollisionWorld world(uam, {cabinet}, options);
  const std::vector<std::pair<std::pair<std::string, std::string>, std::string>> expected = {
      {{"base_link", "gen1_rotor"}, "same rigid body"},  // Gimbals locked (fixed) in the VKC.
      {{"gen1_rotor", "gen3_rotor"}, "same rigid body"},
      {{"base_link", "gen1_gimbal"}, "no geometry"},
      {{"world", "base_link"}, "no geometry"},
      {{"base_link", "arm_link_1"}, "adjacent"},
      {{"arm_link_2", "arm_link_1"}, "adjacent"},
      {{"gen2_rotor", "arm_link_1"}, "checked"},  // Rigid with base_link, but not its parent.
      {{"gen2_rotor", "base_link"}, "same rigid body"},
      {{"arm_link_2", "base_link"}, "checked"},
      {{"arm_link_3", "gen2_rotor"}, "checked"},
      {{"arm_link_3", "arm_link_1"}, "checked"},
      {{"gripper_finger_left", "arm_link_3"}, "adjacent"},
      {{"gripper_finger_left", "gripper_finger_right"}, "explicitly allowed"},
      {{"gripper_finger_left", "arm_link_2"}, "checked"},
      {{"base_link", "cabinet/door"}, "checked"},
      {{"gripper_finger_right", "cabinet/cabinet"}, "checked"},
      {{"cabinet/door", "cabinet/shelf"}, "static pair"},
      {{"arm_link_3", "arm_link_3"}, "same link"},
  };
  for (const auto& [pair, reason] : expected) {
    EXPECT_EQ(Reason(world.WhyAllowed(pair.first, pair.second)), reason)
        << pair.first << " — " << pair.second;
    EXPECT_EQ(Reason(world.WhyAllowed(pair.second, pair.first)), reason)
        << pair.second << " — " << pair.first << " (order must not matter)";
  }
  try {
    (void)world.WhyAllowed("base_link", "cabinet/drawer");
    ADD_FAILURE() << "no exception for an unknown link";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("no link named 'cabinet/drawer'"));
  }
}

TEST(CollisionAcm, PassiveJointsAreRigidOnlyWhenAskedTo) {
  auto uam = test::UamStandIn({.virtual_base = false, .gimbals_fixed = false});
  CollisionWorldOptions rigid;
  EXPECT_EQ(Reason(CollisionWorld(uam, {}, rigid).WhyAllowed("base_link", "gen1_rotor")),
            "same rigid body");
  CollisionWorldOptions moving;
  moving.passive_joints_rigid = false;
  // Two moving joints (tilt, twist) between them, but the gimbal has no geometry: adjacent.
  CollisionWorld world(uam, {}, moving);
  EXPECT_EQ(Reason(world.WhyAllowed("base_link", "gen1_rotor")), "adjacent");
  EXPECT_EQ(Reason(world.WhyAllowed("gen1_rotor", "gen2_rotor")), "checked");
}

// Three boxes in a row of revolute joints; the third folds back onto the first at home.
std::shared_ptr<Model> FoldedChain() {
  auto model = std::make_shared<Model>("folded");
  Link a{.name = "a"}, b{.name = "b"}, c{.name = "c"};
  a.collisions = {MakeShape(BoxGeometry({0.2, 0.05, 0.05}), test::Translation(0.1, 0, 0))};
  b.collisions = {MakeShape(BoxGeometry({0.2, 0.05, 0.05}), test::Translation(0.1, 0, 0))};
  c.collisions = {MakeShape(BoxGeometry({0.2, 0.05, 0.05}), test::Translation(0.1, 0, 0))};
  const int ia = model->AddLink(a), ib = model->AddLink(b), ic = model->AddLink(c);
  // b sits above a and points along +x; c points back along −x and dips into a at q = 0.
  model->AddJoint(test::MakeJoint("ab", JointType::kRevolute, ia, ib,
                                  test::Translation(0.2, 0, 0.06), Eigen::Vector3d::UnitZ(), -2,
                                  2));
  Eigen::Isometry3d X_bc = test::Translation(0.1, 0, -0.03);
  X_bc.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  model->AddJoint(
      test::MakeJoint("bc", JointType::kRevolute, ib, ic, X_bc, Eigen::Vector3d::UnitY(), -2, 2));
  model->Finalize();
  return model;
}

std::vector<Eigen::Isometry3d> Poses(const Model& model, const Eigen::VectorXd& q) {
  KinematicsData data = MakeKinematicsData(model);
  CalcForwardKinematics(model, Eigen::Isometry3d::Identity(), q, &data);
  return data.X_WL;
}

TEST(CollisionAcm, OverlapsAtTheReferenceConfigurationAreAllowed) {
  auto chain = FoldedChain();
  const std::vector<Eigen::Isometry3d> home = Poses(*chain, Eigen::Vector2d::Zero());
  CollisionWorld allowing(chain, {});
  EXPECT_EQ(Reason(allowing.WhyAllowed("a", "c")), "overlap at reference configuration");
  CollisionWorkspace ws_allowing(allowing);
  EXPECT_FALSE(InCollision(allowing, home, &ws_allowing));

  CollisionWorldOptions strict;
  strict.allow_overlaps_at_reference = false;
  CollisionWorld checking(chain, {}, strict);
  EXPECT_EQ(Reason(checking.WhyAllowed("a", "c")), "checked");
  CollisionWorkspace ws_checking(checking);
  CollidingPair first;
  ASSERT_TRUE(InCollision(checking, home, &ws_checking, &first));
  EXPECT_EQ(DescribePair(checking, first.link_a, first.b), "a — c");

  // A reference configuration where c is lifted clear of a: the pair stays checked.
  CollisionWorldOptions lifted;
  lifted.reference_positions = Eigen::Vector2d(0.0, -1.0);
  EXPECT_EQ(Reason(CollisionWorld(chain, {}, lifted).WhyAllowed("a", "c")), "checked");
}

TEST(CollisionAcm, ExplicitMovingStaticPairsByPattern) {
  // A held toy pushed into the cabinet's shelf.
  auto toy = test::SingleLinkModel("toy/toy", {MakeShape(BoxGeometry({0.05, 0.05, 0.05}))});
  const StaticBody cabinet = MakeStaticBody(
      "cabinet", *test::CabinetStandIn(), Eigen::Isometry3d::Identity(), Eigen::VectorXd::Zero(1));
  const std::vector<Eigen::Isometry3d> on_shelf = {test::Translation(0.2, 0.0, 0.35)};
  for (const std::vector<AllowedPair>& allowed :
       {std::vector<AllowedPair>{{"toy/toy", "cabinet/shelf"}},
        std::vector<AllowedPair>{{"cabinet/sh*", "toy/*"}}}) {
    CollisionWorldOptions options;
    options.allowed_pairs = allowed;
    CollisionWorld world(toy, {cabinet}, options);
    EXPECT_EQ(Reason(world.WhyAllowed("toy/toy", "cabinet/shelf")), "explicitly allowed");
    EXPECT_EQ(Reason(world.WhyAllowed("toy/toy", "cabinet/cabinet")), "checked");
    CollisionWorkspace ws(world);
    EXPECT_FALSE(InCollision(world, on_shelf, &ws));
    std::vector<DistancePair> pairs;
    ASSERT_TRUE(SignedDistances(world, on_shelf, 1.0, &ws, &pairs));
    for (const DistancePair& p : pairs) EXPECT_NE(world.QualifiedName(p.b), "cabinet/shelf");
  }
  CollisionWorld strict(toy, {cabinet});
  CollisionWorkspace ws(strict);
  CollidingPair first;
  ASSERT_TRUE(InCollision(strict, on_shelf, &ws, &first));
  EXPECT_EQ(DescribePair(strict, first.link_a, first.b), "toy/toy — cabinet/shelf");
  EXPECT_LT(MinDistance(strict, on_shelf, &ws), -0.02);
}

TEST(CollisionAcm, SelfCollisionCanBeTurnedOff) {
  auto uam = test::UamStandIn();
  CollisionWorld with(uam, {});
  CollisionWorldOptions options;
  options.self_collision = false;
  CollisionWorld without(uam, {}, options);
  EXPECT_GT(with.num_checked_pairs(), 0);
  EXPECT_EQ(without.num_checked_pairs(), 0);
  EXPECT_EQ(Reason(without.WhyAllowed("arm_link_3", "base_link")), "self-collision off");
}

TEST(CollisionAcm, HeldObjectMayTouchOnlyTheFingersAndItsOwnLink) {
  // The held toy hangs from ee_link (rigid with arm_link_3); it overlaps the fingers in the
  // reference configuration (they hold it); the rest of the robot must keep clear of it.
  auto uam = test::UamStandIn({.held_box = true});
  CollisionWorld world(uam, {});
  EXPECT_EQ(Reason(world.WhyAllowed("toy/toy", "gripper_finger_left")),
            "overlap at reference configuration");
  EXPECT_EQ(Reason(world.WhyAllowed("toy/toy", "arm_link_3")), "same rigid body");
  EXPECT_EQ(Reason(world.WhyAllowed("toy/toy", "arm_link_2")), "checked");
  EXPECT_EQ(Reason(world.WhyAllowed("toy/toy", "gen4_rotor")), "checked");
}

}  // namespace
}  // namespace uamp::planner
