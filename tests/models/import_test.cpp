// The bundled models through the project's own importer (uamp/model_io/urdf.h): every file imports in
// strict mode without warnings, and the imported Model agrees with the urdfdom reference reading
// (urdfdom_reference.h) on masses, geometry, the uamp extensions and forward kinematics.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>
#include <string>
#include <vector>

#include "models/urdfdom_reference.h"
#include "test_util.h"
#include "uamp/model/kinematics.h"
#include "uamp/model_io/urdf.h"

namespace uamp::test {
namespace {

planner::UrdfImport ImportStrict(const std::string& file) {
  planner::UrdfImportOptions options;
  options.strict = true;
  return planner::LoadUrdfFile(ModelFile(file), options);
}

TEST(ModelsImport, EveryBundledModelImportsStrictlyWithoutWarnings) {
  for (const std::string& file : kAllModels) {
    SCOPED_TRACE(file);
    const planner::UrdfImport imported = ImportStrict(file);
    ASSERT_TRUE(imported.model && imported.model->finalized());
    EXPECT_TRUE(imported.warnings.empty()) << imported.warnings.front();
    const urdf::ModelInterfaceSharedPtr reference = LoadUrdf(file);
    EXPECT_EQ(imported.model->num_links(), static_cast<int>(reference->links_.size()));
    EXPECT_EQ(imported.model->num_joints(), static_cast<int>(reference->joints_.size()));
    EXPECT_EQ(imported.model->link(imported.model->root_link()).name, reference->getRoot()->name);
  }
}

TEST(ModelsImport, UamDeclarationPassiveJointsHomeAndMass) {
  const planner::UrdfImport imported = ImportStrict("uam.urdf");
  const planner::Model& model = *imported.model;
  EXPECT_EQ(imported.robot.end_effector, "ee_link");
  EXPECT_EQ(imported.robot.gripper_joint, "gripper");
  EXPECT_EQ(imported.robot.arm_joints, (std::vector<std::string>{"arm_1", "arm_2", "arm_3"}));
  for (const planner::Joint& joint : model.joints()) {
    const bool gimbal = joint.name.ends_with("_tilt") || joint.name.ends_with("_twist");
    EXPECT_EQ(joint.passive, gimbal) << joint.name;
  }
  EXPECT_NEAR(model.TotalMass(), 1.21, 1e-9);
  const planner::Joint& mimic = model.joint(*model.FindJoint("gripper_mimic"));
  ASSERT_TRUE(mimic.mimic.has_value());
  EXPECT_EQ(model.joint(mimic.mimic->source_joint).name, "gripper");
  EXPECT_EQ(mimic.q_index, -1);
  // 8 gimbal angles, 3 arm joints and the gripper.
  EXPECT_EQ(model.num_positions(), 12);
  const std::vector<std::string> names = model.PositionNames();
  const Eigen::VectorXd home = model.HomePositions();
  for (int i = 0; i < model.num_positions(); ++i) {
    EXPECT_EQ(home[i], names[i] == "gripper" ? 0.002 : 0.0) << names[i];
  }
}

TEST(ModelsImport, MassesAndCollisionShapesMatchTheReference) {
  for (const std::string& file : kAllModels) {
    const planner::UrdfImport imported = ImportStrict(file);
    const urdf::ModelInterfaceSharedPtr reference = LoadUrdf(file);
    for (const planner::Link& link : imported.model->links()) {
      SCOPED_TRACE(file + ": " + link.name);
      const urdf::LinkConstSharedPtr ref = reference->getLink(link.name);
      ASSERT_NE(ref, nullptr);
      EXPECT_EQ(link.inertial.mass, ref->inertial ? ref->inertial->mass : 0.0);
      ASSERT_EQ(link.collisions.size(), ref->collision_array.size());
      for (size_t k = 0; k < link.collisions.size(); ++k) {
        const planner::Shape& shape = link.collisions[k];
        const urdf::Collision& c = *ref->collision_array[k];
        EXPECT_TRUE(MatricesNear(shape.X_LG.matrix(), ToIsometry(c.origin).matrix(), 1e-15));
        if (c.geometry->type == urdf::Geometry::BOX) {
          const auto& box = dynamic_cast<const urdf::Box&>(*c.geometry);
          EXPECT_EQ(shape.geometry.type, planner::GeometryType::kBox);
          EXPECT_TRUE(MatricesNear(shape.geometry.box_size, ToVector(box.dim), 0.0));
        } else {
          EXPECT_EQ(shape.geometry.type, planner::GeometryType::kSphere);
          EXPECT_EQ(shape.geometry.radius, dynamic_cast<const urdf::Sphere&>(*c.geometry).radius);
        }
      }
    }
  }
}

TEST(ModelsImport, ForwardKinematicsMatchesTheReference) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::uniform_real_distribution<double> angle(-3.0, 3.0);
  for (const std::string& file : kAllModels) {
    SCOPED_TRACE(file);
    const planner::UrdfImport imported = ImportStrict(file);
    const planner::Model& model = *imported.model;
    const urdf::ModelInterfaceSharedPtr reference = LoadUrdf(file);
    planner::KinematicsData data = planner::MakeKinematicsData(model);
    const Eigen::VectorXd lower = model.PositionLowerLimits();
    const Eigen::VectorXd upper = model.PositionUpperLimits();
    const std::vector<std::string> names = model.PositionNames();
    for (int sample = 0; sample < 50; ++sample) {
      Eigen::VectorXd q(model.num_positions());
      JointValues values;
      for (int i = 0; i < q.size(); ++i) {
        q[i] = lower[i] + unit(rng) * (upper[i] - lower[i]);
        values[names[i]] = q[i];
      }
      const Eigen::Isometry3d X_WR = Pose({angle(rng), angle(rng), angle(rng)},
                                          Rz(angle(rng)) * Ry(angle(rng)) * Rx(angle(rng)));
      planner::CalcForwardKinematics(model, X_WR, q, &data);
      const LinkPoses expected = ComputeLinkPoses(*reference, values, X_WR);
      for (int l = 0; l < model.num_links(); ++l) {
        ASSERT_TRUE(
            MatricesNear(data.X_WL[l].matrix(), expected.at(model.link(l).name).matrix(), 1e-12))
            << model.link(l).name << ", sample " << sample;
      }
    }
  }
}

}  // namespace
}  // namespace uamp::test
