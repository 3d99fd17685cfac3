// The collision world on the bundled models: the UAM (models/uam.urdf) as a VKC in front of the
// cabinet (models/objects/cabinet.urdf), at the documented door-handle witness configuration
// (models/README.md, "Witness configurations"), free-flying and with the door grasped.

#include <gtest/gtest.h>

#include "test_util.h"
#include "uamp/collision/collision.h"
#include "uamp/model_io/urdf.h"
#include "uamp/model/vkc.h"

namespace uamp::planner {
namespace {

struct Bundled {
  UrdfImport uam = LoadUrdfFile(test::SourceDir() + "/models/uam.urdf");
  UrdfImport cabinet = LoadUrdfFile(test::SourceDir() + "/models/objects/cabinet.urdf");
  ChainRobot robot{uam.model, uam.robot.end_effector, uam.robot.gripper_joint,
                   uam.robot.arm_joints};

  // The README's witness for the closed door's handle: arm (−1.0, −0.3, −0.2708), gripper open.
  Eigen::VectorXd WitnessArm() const {
    Eigen::VectorXd q = uam.model->HomePositions();
    const std::pair<const char*, double> values[] = {
        {"arm_1", -1.0}, {"arm_2", -0.3}, {"arm_3", -0.2708}, {"gripper", 0.0175}};
    for (const auto& [name, value] : values)
      q[uam.model->joint(*uam.model->FindJoint(name)).q_index] = value;
    return q;
  }
  // Link poses of a model at a root pose and joint values.
  static std::vector<Eigen::Isometry3d> Poses(const Model& model, const Eigen::Isometry3d& X_WR,
                                              const Eigen::VectorXd& q) {
    KinematicsData data = MakeKinematicsData(model);
    CalcForwardKinematics(model, X_WR, q, &data);
    return data.X_WL;
  }
  // The base pose that puts ee_link on the closed door's handle grasp frame.
  Eigen::Isometry3d WitnessBase() const {
    const auto robot_poses = Poses(*uam.model, Eigen::Isometry3d::Identity(), WitnessArm());
    const Eigen::Isometry3d X_BE = robot_poses[*uam.model->FindLink("ee_link")];
    const auto cabinet_poses = Poses(*cabinet.model, Eigen::Isometry3d::Identity(),
                                     Eigen::VectorXd::Zero(cabinet.model->num_positions()));
    return cabinet_poses[*cabinet.model->FindLink("door_handle_grasp")] * X_BE.inverse();
  }
};

TEST(CollisionBundledModels, DoorHandleWitnessHasTheDocumentedClearances) {
  const Bundled b;
  const Vkc vkc = Vkc::Build(b.robot, b.WitnessArm(), {});
  const StaticBody cabinet = MakeStaticBody(
      "cabinet", *b.cabinet.model, Eigen::Isometry3d::Identity(), Eigen::VectorXd::Zero(1));
  CollisionWorldOptions options;
  options.safety_margin = 0.001;
  CollisionWorld world(vkc.shared_model(), {cabinet}, options);
  EXPECT_TRUE(world.warnings().empty());
  const Eigen::Isometry3d X_WB = b.WitnessBase();
  EXPECT_TRUE(test::MatricesNear(X_WB.translation(), Eigen::Vector3d(-0.615, 0.25, 0.850), 1e-3));
  const Eigen::VectorXd x = vkc.ToConfiguration(X_WB, b.WitnessArm(), {});
  const auto X_WL = Bundled::Poses(vkc.model(), Eigen::Isometry3d::Identity(), x);
  CollisionWorkspace ws(world);
  EXPECT_FALSE(InCollision(world, X_WL, &ws));
  std::vector<DistancePair> pairs;
  ASSERT_TRUE(SignedDistances(world, X_WL, 0.5, &ws, &pairs));
  double rotors = 1.0, others = 1.0;
  std::string closest_other;
  for (const DistancePair& p : pairs) {
    if (p.b.is_moving()) continue;  // The README's clearances are to the scene.
    const std::string name = world.QualifiedName({CollisionLinkId::kMovingBody, p.link_a});
    if (name.ends_with("_rotor")) {
      rotors = std::min(rotors, p.distance);
    } else if (p.distance < others) {
      others = p.distance;
      closest_other = name;
    }
  }
  // README: rotors 0.131, others 0.0075 (a finger next to the handle).
  EXPECT_NEAR(rotors, 0.131, 1e-3);
  EXPECT_NEAR(others, 0.0075, 5e-4);
  EXPECT_TRUE(closest_other.starts_with("gripper_finger")) << closest_other;
}

TEST(CollisionBundledModels, GraspedDoorJoinsTheChainAndKeepsClear) {
  const Bundled b;
  const Eigen::Isometry3d X_WB = b.WitnessBase();
  const auto cabinet_poses =
      Bundled::Poses(*b.cabinet.model, Eigen::Isometry3d::Identity(), Eigen::VectorXd::Zero(1));
  Attachment door;
  door.object_name = "cabinet";
  door.model = b.cabinet.model;
  door.grasped_link = *b.cabinet.model->FindLink("door_handle");
  // ee_link sits on the grasp frame: the handle in the tip frame is the grasp frame's inverse.
  door.X_TL = cabinet_poses[*b.cabinet.model->FindLink("door_handle_grasp")].inverse() *
              cabinet_poses[door.grasped_link];
  door.q = Eigen::VectorXd::Zero(1);
  door.movable_joints = {"door_hinge"};
  door.X_WB_fixed = Eigen::Isometry3d::Identity();
  const Vkc vkc = Vkc::Build(b.robot, b.WitnessArm(), {door});
  // The carcass stands on the floor by design; the fingers may close on the handle.
  Geometry slab;
  slab.type = GeometryType::kBox;
  slab.box_size = Eigen::Vector3d(6.0, 6.0, 0.1);
  Eigen::Isometry3d X_WF = Eigen::Isometry3d::Identity();
  X_WF.translation().z() = -0.05;
  CollisionWorldOptions options;
  options.safety_margin = 0.001;
  options.allowed_pairs = {{"cabinet/cabinet", "floor"},
                           {"gripper_finger_*", "cabinet/door_handle"}};
  CollisionWorld world(vkc.shared_model(), {MakeStaticBody("floor", slab, X_WF)}, options);
  auto reason = [&](const char* a, const char* c) {
    const auto r = world.WhyAllowed(a, c);
    return std::string(r ? AllowedReasonName(*r) : "checked");
  };
  EXPECT_EQ(reason("arm_link_3", "cabinet/door"), "same rigid body");  // Held fast.
  EXPECT_EQ(reason("cabinet/door", "cabinet/cabinet"), "adjacent");    // The inverted hinge.
  EXPECT_EQ(reason("gripper_finger_left", "cabinet/door_handle"), "explicitly allowed");
  EXPECT_EQ(reason("gen1_rotor", "cabinet/cabinet"), "checked");
  EXPECT_EQ(reason("arm_link_1", "cabinet/door"), "checked");
  EXPECT_EQ(reason("cabinet/cabinet", "floor"), "explicitly allowed");
  EXPECT_EQ(reason("cabinet/door", "floor"), "checked");

  const Eigen::VectorXd x = vkc.ToConfiguration(X_WB, b.WitnessArm(), {door.q});
  const auto X_WL = Bundled::Poses(vkc.model(), Eigen::Isometry3d::Identity(), x);
  // The chain puts the carcass back where it stands.
  const int carcass = *vkc.model().FindLink("cabinet/cabinet");
  EXPECT_TRUE(test::MatricesNear(X_WL[carcass].matrix(), Eigen::Matrix4d::Identity(), 1e-9));
  CollisionWorkspace ws(world);
  CollidingPair first;
  EXPECT_FALSE(InCollision(world, X_WL, &ws, &first)) << DescribePair(world, first.link_a, first.b);
  DistancePair closest;
  EXPECT_GT(MinDistance(world, X_WL, &ws, 1.0, &closest), 0.001)
      << DescribePair(world, closest.link_a, closest.b);
}

}  // namespace
}  // namespace uamp::planner
