// The bundled models (models/uam.urdf, models/objects/*.urdf) against the naming contract and the
// dimensions stated in models/README.md. Read with urdfdom directly (and tinyxml2 for the <uamp>
// extension elements that urdfdom skips); clearances measured with FCL on the collision geometry.

#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <tinyxml2.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <numbers>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "models/urdfdom_reference.h"
#include "test_util.h"

namespace uamp::test {
namespace {

constexpr double kKgCm2 = 1e-4;

// ------------------------------------------------------------------------------------------------
// Collision geometry.

struct Body {
  std::string object;
  std::string link;
  std::string shape;
  std::shared_ptr<fcl::CollisionGeometryd> geometry;
  Eigen::Isometry3d X_WG;
};

std::shared_ptr<fcl::CollisionGeometryd> ToFcl(const urdf::Geometry& geometry) {
  switch (geometry.type) {
    case urdf::Geometry::BOX: {
      const auto& box = dynamic_cast<const urdf::Box&>(geometry);
      return std::make_shared<fcl::Boxd>(box.dim.x, box.dim.y, box.dim.z);
    }
    case urdf::Geometry::SPHERE:
      return std::make_shared<fcl::Sphered>(dynamic_cast<const urdf::Sphere&>(geometry).radius);
    case urdf::Geometry::CYLINDER: {
      const auto& cylinder = dynamic_cast<const urdf::Cylinder&>(geometry);
      return std::make_shared<fcl::Cylinderd>(cylinder.radius, cylinder.length);
    }
    default:
      throw std::runtime_error("not a primitive");
  }
}

std::vector<Body> Bodies(const urdf::ModelInterface& model, const LinkPoses& poses,
                         const std::string& object) {
  std::vector<Body> bodies;
  for (const auto& [name, link] : model.links_) {
    for (const urdf::CollisionSharedPtr& collision : link->collision_array) {
      bodies.push_back({object, name, collision->name, ToFcl(*collision->geometry),
                        poses.at(name) * ToIsometry(collision->origin)});
    }
  }
  return bodies;
}

double Distance(const Body& a, const Body& b) {
  fcl::CollisionObjectd object_a(a.geometry, a.X_WG);
  fcl::CollisionObjectd object_b(b.geometry, b.X_WG);
  fcl::DistanceRequestd request;
  request.enable_signed_distance = true;
  fcl::DistanceResultd result;
  fcl::distance(&object_a, &object_b, request, result);
  return result.min_distance;
}

std::string Describe(const Body& body) { return body.object + "/" + body.link + "/" + body.shape; }

/// Is p_W inside a collision primitive (boxes and spheres)?
bool Contains(const urdf::Collision& collision, const Eigen::Isometry3d& X_WL,
              const Eigen::Vector3d& p_W) {
  const Eigen::Vector3d p_G = (X_WL * ToIsometry(collision.origin)).inverse() * p_W;
  switch (collision.geometry->type) {
    case urdf::Geometry::BOX: {
      const auto& box = dynamic_cast<const urdf::Box&>(*collision.geometry);
      return std::abs(p_G.x()) <= box.dim.x / 2 && std::abs(p_G.y()) <= box.dim.y / 2 &&
             std::abs(p_G.z()) <= box.dim.z / 2;
    }
    case urdf::Geometry::SPHERE:
      return p_G.norm() <= dynamic_cast<const urdf::Sphere&>(*collision.geometry).radius;
    default:
      throw std::runtime_error("Contains: boxes and spheres only");
  }
}

/// The pair of links is joined directly by one joint.
bool Adjacent(const urdf::ModelInterface& model, const std::string& a, const std::string& b) {
  const urdf::LinkConstSharedPtr la = model.getLink(a);
  const urdf::LinkConstSharedPtr lb = model.getLink(b);
  return (la->parent_joint && la->parent_joint->parent_link_name == b) ||
         (lb->parent_joint && lb->parent_joint->parent_link_name == a);
}

::testing::AssertionResult Near(double actual, double expected, double tolerance,
                                const std::string& what) {
  if (std::abs(actual - expected) <= tolerance) return ::testing::AssertionSuccess();
  std::ostringstream s;
  s.precision(12);
  s << what << ": " << actual << " vs expected " << expected << ", difference " << actual - expected
    << " > tolerance " << tolerance;
  return ::testing::AssertionFailure() << s.str();
}

urdf::JointConstSharedPtr RequireJoint(const urdf::ModelInterface& model, const std::string& name,
                                       int type) {
  const urdf::JointConstSharedPtr joint = model.getJoint(name);
  if (!joint) throw std::runtime_error(model.getName() + ": no joint " + name);
  if (joint->type != type) {
    throw std::runtime_error(model.getName() + ": joint " + name + " has type " +
                             std::to_string(joint->type) + ", expected " + std::to_string(type));
  }
  return joint;
}

// ------------------------------------------------------------------------------------------------
// The robot.

class UamModel : public ::testing::Test {
 protected:
  void SetUp() override {
    robot_ = LoadUrdf("uam.urdf");
    ASSERT_EQ(xml_.LoadFile(ModelFile("uam.urdf").c_str()), tinyxml2::XML_SUCCESS);
  }
  static double Mass(const urdf::ModelInterface& model, const std::string& link) {
    const urdf::LinkConstSharedPtr l = model.getLink(link);
    return l && l->inertial ? l->inertial->mass : 0.0;
  }
  const tinyxml2::XMLElement* JointElement(const std::string& name) const {
    for (const tinyxml2::XMLElement* joint = xml_.RootElement()->FirstChildElement("joint");
         joint != nullptr; joint = joint->NextSiblingElement("joint")) {
      if (name == joint->Attribute("name")) return joint;
    }
    return nullptr;
  }
  urdf::ModelInterfaceSharedPtr robot_;
  tinyxml2::XMLDocument xml_;
};

TEST_F(UamModel, MassesAddUpToTableI) {
  double total = 0.0;
  for (const auto& [name, link] : robot_->links_) {
    if (link->inertial) total += link->inertial->mass;
  }
  EXPECT_TRUE(Near(total, 1.21, 1e-9, "total mass [kg]"));
  const double gripper = Mass(*robot_, "gripper_body") + Mass(*robot_, "gripper_finger_left") +
                         Mass(*robot_, "gripper_finger_right");
  EXPECT_TRUE(Near(gripper, 1.21 - 1.183, 1e-12, "gripper body + fingers [kg]"));
  EXPECT_EQ(Mass(*robot_, "ee_link"), 0.0);
  for (int i = 1; i <= 4; ++i) {
    EXPECT_EQ(robot_->getLink("gen" + std::to_string(i) + "_gimbal")->inertial, nullptr)
        << "the gimbal ring is massless";
  }
}

TEST_F(UamModel, TableIMassesAndInertias) {
  struct Row {
    std::string link;
    double mass;
    Eigen::Vector3d inertia_kg_cm2;
  };
  std::vector<Row> rows = {{"base_link", 0.168, {0.30, 0.30, 0.60}},
                           {"arm_link_1", 0.044, {0.22, 0.21, 0.04}},
                           {"arm_link_2", 0.040, {0.22, 0.19, 0.06}},
                           {"arm_link_3", 0.043, {0.82, 0.80, 0.15}}};
  for (int i = 1; i <= 4; ++i) {
    rows.push_back({"gen" + std::to_string(i) + "_rotor", 0.222, {2.23, 2.84, 4.51}});
  }
  for (const Row& row : rows) {
    SCOPED_TRACE(row.link);
    const urdf::LinkConstSharedPtr link = robot_->getLink(row.link);
    ASSERT_TRUE(link && link->inertial);
    const urdf::Inertial& I = *link->inertial;
    EXPECT_TRUE(Near(I.mass, row.mass, 1e-15, "mass"));
    EXPECT_TRUE(Near(I.ixx, row.inertia_kg_cm2.x() * kKgCm2, 1e-15, "ixx"));
    EXPECT_TRUE(Near(I.iyy, row.inertia_kg_cm2.y() * kKgCm2, 1e-15, "iyy"));
    EXPECT_TRUE(Near(I.izz, row.inertia_kg_cm2.z() * kKgCm2, 1e-15, "izz"));
    EXPECT_EQ(I.ixy, 0.0);
    EXPECT_EQ(I.ixz, 0.0);
    EXPECT_EQ(I.iyz, 0.0);
    const Eigen::Quaterniond q(I.origin.rotation.w, I.origin.rotation.x, I.origin.rotation.y,
                               I.origin.rotation.z);
    EXPECT_TRUE(MatricesNear(q.toRotationMatrix(), Eigen::Matrix3d::Identity(), 1e-15));
  }
}

TEST_F(UamModel, NamingContractLinksAndJoints) {
  EXPECT_EQ(robot_->getName(), "uam");
  EXPECT_EQ(robot_->getRoot()->name, "base_link");
  struct Expect {
    std::string joint;
    int type;
    std::string parent;
    std::string child;
  };
  std::vector<Expect> expected = {
      {"arm_1", urdf::Joint::REVOLUTE, "base_link", "arm_link_1"},
      {"arm_2", urdf::Joint::REVOLUTE, "arm_link_1", "arm_link_2"},
      {"arm_3", urdf::Joint::REVOLUTE, "arm_link_2", "arm_link_3"},
      {"gripper", urdf::Joint::PRISMATIC, "gripper_body", "gripper_finger_left"},
      {"gripper_mimic", urdf::Joint::PRISMATIC, "gripper_body", "gripper_finger_right"},
      {"ee_joint", urdf::Joint::FIXED, "gripper_body", "ee_link"},
      {"gripper_mount", urdf::Joint::FIXED, "arm_link_3", "gripper_body"}};
  for (int i = 1; i <= 4; ++i) {
    const std::string g = "gen" + std::to_string(i);
    expected.push_back({g + "_tilt", urdf::Joint::REVOLUTE, "base_link", g + "_gimbal"});
    expected.push_back({g + "_twist", urdf::Joint::REVOLUTE, g + "_gimbal", g + "_rotor"});
  }
  for (const Expect& e : expected) {
    SCOPED_TRACE(e.joint);
    const urdf::JointConstSharedPtr joint = RequireJoint(*robot_, e.joint, e.type);
    EXPECT_EQ(joint->parent_link_name, e.parent);
    EXPECT_EQ(joint->child_link_name, e.child);
  }
  EXPECT_EQ(robot_->joints_.size(), expected.size()) << "no joints beyond the contract";

  const urdf::JointConstSharedPtr gripper = robot_->getJoint("gripper");
  ASSERT_TRUE(gripper->limits);
  EXPECT_DOUBLE_EQ(gripper->limits->lower, 0.002);
  EXPECT_DOUBLE_EQ(gripper->limits->upper, 0.0175);
  EXPECT_EQ(gripper->mimic, nullptr);
  const urdf::JointConstSharedPtr mimic = robot_->getJoint("gripper_mimic");
  ASSERT_TRUE(mimic->mimic);
  EXPECT_EQ(mimic->mimic->joint_name, "gripper");
  EXPECT_EQ(mimic->mimic->multiplier, 1.0);
  EXPECT_EQ(mimic->mimic->offset, 0.0);
  EXPECT_DOUBLE_EQ(mimic->limits->lower, 0.002);
  EXPECT_DOUBLE_EQ(mimic->limits->upper, 0.0175);
}

TEST_F(UamModel, GeneratorsSitOnTheArmsWithTheirYaw) {
  for (int i = 1; i <= 4; ++i) {
    SCOPED_TRACE("generator " + std::to_string(i));
    const double psi = kPi / 4 + (i - 1) * kPi / 2;
    const urdf::JointConstSharedPtr tilt =
        RequireJoint(*robot_, "gen" + std::to_string(i) + "_tilt", urdf::Joint::REVOLUTE);
    const Eigen::Isometry3d X_BJ = ToIsometry(tilt->parent_to_joint_origin_transform);
    const Eigen::Vector3d d_i = Rz(psi) * Eigen::Vector3d(0.21, 0, 0);
    EXPECT_TRUE(MatricesNear(X_BJ.translation(), d_i, 1e-11));
    EXPECT_TRUE(Near(X_BJ.translation().norm(), 0.21, 1e-11, "|d_i| [m]"));
    EXPECT_TRUE(MatricesNear(X_BJ.linear(), Rz(psi), 1e-11));
    EXPECT_TRUE(MatricesNear(ToVector(tilt->axis), Eigen::Vector3d::UnitX(), 0.0));
    const urdf::JointConstSharedPtr twist =
        RequireJoint(*robot_, "gen" + std::to_string(i) + "_twist", urdf::Joint::REVOLUTE);
    EXPECT_TRUE(MatricesNear(ToIsometry(twist->parent_to_joint_origin_transform).matrix(),
                             Eigen::Matrix4d::Identity(), 0.0));
    EXPECT_TRUE(MatricesNear(ToVector(twist->axis), Eigen::Vector3d::UnitY(), 0.0));
    // Tilt covers the full turn (inverted flight needs alpha = ±pi), twist the yoke's ±pi/2.
    EXPECT_TRUE(Near(tilt->limits->lower, -kPi, 1e-11, "tilt lower"));
    EXPECT_TRUE(Near(tilt->limits->upper, kPi, 1e-11, "tilt upper"));
    EXPECT_TRUE(Near(twist->limits->lower, -kPi / 2, 1e-11, "twist lower"));
    EXPECT_TRUE(Near(twist->limits->upper, kPi / 2, 1e-11, "twist upper"));
  }
}

TEST_F(UamModel, GimbalRotationIsRzRxRy) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> alpha(-kPi, kPi);
  std::uniform_real_distribution<double> beta(-kPi / 2, kPi / 2);
  for (int sample = 0; sample < 200; ++sample) {
    JointValues q;
    std::vector<double> a(5), b(5);
    for (int i = 1; i <= 4; ++i) {
      a[i] = alpha(rng);
      b[i] = beta(rng);
      q["gen" + std::to_string(i) + "_tilt"] = a[i];
      q["gen" + std::to_string(i) + "_twist"] = b[i];
    }
    const LinkPoses poses = ComputeLinkPoses(*robot_, q);
    for (int i = 1; i <= 4; ++i) {
      const double psi = kPi / 4 + (i - 1) * kPi / 2;
      const Eigen::Isometry3d& X_BR = poses.at("gen" + std::to_string(i) + "_rotor");
      ASSERT_TRUE(MatricesNear(X_BR.linear(), Rz(psi) * Rx(a[i]) * Ry(b[i]), 1e-11))
          << "sample " << sample << " generator " << i;
      // The thrust direction in the arm frame: T [sin b, -sin a cos b, cos a cos b].
      const Eigen::Vector3d f_A = Rz(psi).transpose() * X_BR.linear().col(2);
      ASSERT_TRUE(MatricesNear(f_A,
                               Eigen::Vector3d(std::sin(b[i]), -std::sin(a[i]) * std::cos(b[i]),
                                               std::cos(a[i]) * std::cos(b[i])),
                               1e-11));
    }
  }
}

TEST_F(UamModel, GimbalJointsArePassiveAndNothingElseIs) {
  for (const auto& [name, joint] : robot_->joints_) {
    SCOPED_TRACE(name);
    const tinyxml2::XMLElement* element = JointElement(name);
    ASSERT_NE(element, nullptr);
    const tinyxml2::XMLElement* extension = element->FirstChildElement("uamp");
    const bool gimbal = name.ends_with("_tilt") || name.ends_with("_twist");
    if (gimbal) {
      ASSERT_NE(extension, nullptr) << "gimbal joint without <uamp passive=\"true\"/>";
      EXPECT_TRUE(extension->BoolAttribute("passive", false));
      EXPECT_EQ(extension->NextSiblingElement("uamp"), nullptr);
    } else {
      EXPECT_TRUE(extension == nullptr || !extension->BoolAttribute("passive", false));
    }
  }
}

TEST_F(UamModel, RobotExtensionNamesTheArmGripperAndEndEffector) {
  const tinyxml2::XMLElement* extension = xml_.RootElement()->FirstChildElement("uamp");
  ASSERT_NE(extension, nullptr);
  EXPECT_EQ(extension->NextSiblingElement("uamp"), nullptr) << "exactly one robot-level <uamp>";
  ASSERT_NE(extension->Attribute("end_effector"), nullptr);
  ASSERT_NE(extension->Attribute("gripper_joint"), nullptr);
  ASSERT_NE(extension->Attribute("arm_joints"), nullptr);
  EXPECT_STREQ(extension->Attribute("end_effector"), "ee_link");
  EXPECT_STREQ(extension->Attribute("gripper_joint"), "gripper");
  EXPECT_STREQ(extension->Attribute("arm_joints"), "arm_1 arm_2 arm_3");
  EXPECT_NE(robot_->getLink(extension->Attribute("end_effector")), nullptr);
  std::istringstream names(extension->Attribute("arm_joints"));
  for (std::string name; names >> name;) {
    EXPECT_NO_THROW(RequireJoint(*robot_, name, urdf::Joint::REVOLUTE)) << name;
  }
  EXPECT_NO_THROW(
      RequireJoint(*robot_, extension->Attribute("gripper_joint"), urdf::Joint::PRISMATIC));
}

TEST_F(UamModel, EndEffectorFrameAtZeroConfiguration) {
  const LinkPoses poses = ComputeLinkPoses(*robot_, {});
  const Eigen::Isometry3d& X_BE = poses.at("ee_link");
  // 0.04 shoulder drop + 0.14 + 0.13 + 0.05 + 0.055 straight down; approach (+z) downwards,
  // closing axis along the body y axis.
  EXPECT_TRUE(MatricesNear(X_BE.translation(), Eigen::Vector3d(0, 0, -0.415), 1e-12));
  EXPECT_TRUE(MatricesNear(X_BE.linear(), Ry(kPi), 1e-11));
  // Every arm axis is the body y axis (the arm moves in the body x-z plane).
  for (const std::string name : {"arm_1", "arm_2", "arm_3"}) {
    EXPECT_TRUE(MatricesNear(ToVector(robot_->getJoint(name)->axis), Eigen::Vector3d::UnitY(), 0.0))
        << name;
  }
  // Arm straight forward (q1 = -pi/2): the approach points along the body +x axis.
  const LinkPoses forward = ComputeLinkPoses(*robot_, {{"arm_1", -kPi / 2}});
  EXPECT_TRUE(MatricesNear(forward.at("ee_link").linear().col(2), Eigen::Vector3d::UnitX(), 1e-12));
  EXPECT_TRUE(
      MatricesNear(forward.at("ee_link").translation(), Eigen::Vector3d(0.375, 0, -0.04), 1e-12));
}

TEST_F(UamModel, FingersCloseAlongEndEffectorY) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> travel(0.002, 0.0175);
  std::uniform_real_distribution<double> angle(-1.5, 1.5);
  for (int sample = 0; sample < 50; ++sample) {
    const double q = travel(rng);
    const LinkPoses poses = ComputeLinkPoses(
        *robot_,
        {{"gripper", q}, {"arm_1", angle(rng)}, {"arm_2", angle(rng)}, {"arm_3", angle(rng)}});
    const Eigen::Isometry3d X_EW = poses.at("ee_link").inverse();
    // Extents of each finger's collision box in the ee frame.
    for (const auto& [finger, sign] :
         {std::pair{"gripper_finger_left", 1.0}, std::pair{"gripper_finger_right", -1.0}}) {
      const urdf::LinkConstSharedPtr link = robot_->getLink(finger);
      ASSERT_EQ(link->collision_array.size(), 1u);
      const auto& box = dynamic_cast<const urdf::Box&>(*link->collision_array[0]->geometry);
      const Eigen::Isometry3d X_EG =
          X_EW * poses.at(finger) * ToIsometry(link->collision_array[0]->origin);
      Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = Eigen::Vector3d::Constant(-1e9);
      for (int corner = 0; corner < 8; ++corner) {
        const Eigen::Vector3d c((corner & 1 ? 0.5 : -0.5) * box.dim.x,
                                (corner & 2 ? 0.5 : -0.5) * box.dim.y,
                                (corner & 4 ? 0.5 : -0.5) * box.dim.z);
        const Eigen::Vector3d p = X_EG * c;
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
      const double inner = sign > 0 ? lo.y() : hi.y();
      ASSERT_TRUE(Near(inner, sign * q, 1e-12, std::string(finger) + " inner face on ee y"));
      ASSERT_TRUE(Near(hi.z(), 0.012, 1e-12, "fingertip beyond ee along the approach"));
      ASSERT_LT(lo.z(), 0.0) << "the pads straddle the ee origin";
    }
  }
}

TEST_F(UamModel, ActuatorLimitsArePlausible) {
  for (const std::string name : {"arm_1", "arm_2", "arm_3"}) {
    SCOPED_TRACE(name);
    const urdf::JointConstSharedPtr joint = robot_->getJoint(name);
    ASSERT_TRUE(joint->limits && joint->dynamics);
    // Dynamixel XC330-T181-T at 11.1 V: stall torque 0.76 N·m, no-load speed 104 rev/min.
    EXPECT_GT(joint->limits->effort, 0.0);
    EXPECT_LE(joint->limits->effort, 0.80);
    EXPECT_GT(joint->limits->velocity, 0.0);
    EXPECT_LE(joint->limits->velocity, 113 * 2 * kPi / 60);
    EXPECT_LT(joint->limits->lower, 0.0);
    EXPECT_GT(joint->limits->upper, 0.0);
    EXPECT_GE(joint->limits->upper, kPi / 2) << "must reach straight forward";
    // Explicit damping torque on ~1e-4 kg·m² links at 1 ms stays far from the 2 I / h limit.
    EXPECT_GT(joint->dynamics->damping, 0.0);
    EXPECT_LT(joint->dynamics->damping, 0.02);
  }
  EXPECT_TRUE(Near(robot_->getJoint("arm_1")->limits->lower, -1.75, 1e-12, "arm_1 lower"));
}

TEST_F(UamModel, NoSelfCollisionAtHome) {
  const LinkPoses poses = ComputeLinkPoses(*robot_, {{"gripper", 0.002}});
  const std::vector<Body> bodies = Bodies(*robot_, poses, "uam");
  for (size_t i = 0; i < bodies.size(); ++i) {
    for (size_t j = i + 1; j < bodies.size(); ++j) {
      if (bodies[i].link == bodies[j].link || Adjacent(*robot_, bodies[i].link, bodies[j].link)) {
        continue;
      }
      EXPECT_GE(Distance(bodies[i], bodies[j]), 0.001)
          << Describe(bodies[i]) << " vs " << Describe(bodies[j]);
    }
  }
}

TEST_F(UamModel, StraightArmClearsTheRotorsAndFrameUpToTheShoulderLimits) {
  // At arm_1's limits (10 degrees above the horizontal, forward and backward) the straight arm
  // passes between two rotors and below the frame.
  for (const double q1 :
       {robot_->getJoint("arm_1")->limits->lower, robot_->getJoint("arm_1")->limits->upper}) {
    const std::vector<Body> bodies =
        Bodies(*robot_, ComputeLinkPoses(*robot_, {{"arm_1", q1}, {"gripper", 0.0175}}), "uam");
    for (const Body& arm : bodies) {
      if (arm.link.starts_with("gen") || arm.link == "base_link") continue;
      for (const Body& other : bodies) {
        if (!other.link.starts_with("gen") && other.link != "base_link") continue;
        if (Adjacent(*robot_, arm.link, other.link)) continue;
        EXPECT_GE(Distance(arm, other), 0.01)
            << "arm_1 = " << q1 << ": " << Describe(arm) << " vs " << Describe(other);
      }
    }
  }
}

TEST_F(UamModel, RotorsStayClearOfEachOtherAndTheFrameForAnyGimbalAngles) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> alpha(-kPi, kPi);
  std::uniform_real_distribution<double> beta(-kPi / 2, kPi / 2);
  double closest_pair = 1e9, closest_frame = 1e9;
  for (int sample = 0; sample < 300; ++sample) {
    JointValues q;
    for (int i = 1; i <= 4; ++i) {
      q["gen" + std::to_string(i) + "_tilt"] = alpha(rng);
      q["gen" + std::to_string(i) + "_twist"] = beta(rng);
    }
    const std::vector<Body> bodies = Bodies(*robot_, ComputeLinkPoses(*robot_, q), "uam");
    for (const Body& a : bodies) {
      if (!a.link.ends_with("_rotor")) continue;
      for (const Body& b : bodies) {
        if (b.link == "base_link") closest_frame = std::min(closest_frame, Distance(a, b));
        if (b.link.ends_with("_rotor") && a.link < b.link) {
          closest_pair = std::min(closest_pair, Distance(a, b));
        }
      }
    }
  }
  EXPECT_GE(closest_pair, 0.05) << "rotor boxes come within " << closest_pair << " m";
  EXPECT_GE(closest_frame, 0.005) << "a rotor box comes within " << closest_frame
                                  << " m of the frame";
}

// ------------------------------------------------------------------------------------------------
// Every model.

TEST(AllModels, LinksWithCollisionHaveMassAndAPhysicalInertia) {
  for (const std::string& file : kAllModels) {
    const urdf::ModelInterfaceSharedPtr model = LoadUrdf(file);
    for (const auto& [name, link] : model->links_) {
      SCOPED_TRACE(file + ": " + name);
      if (link->collision_array.empty()) continue;
      ASSERT_NE(link->inertial, nullptr);
      const urdf::Inertial& I = *link->inertial;
      EXPECT_GT(I.mass, 0.0);
      Eigen::Matrix3d tensor;
      tensor << I.ixx, I.ixy, I.ixz, I.ixy, I.iyy, I.iyz, I.ixz, I.iyz, I.izz;
      const Eigen::Vector3d moments =
          Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(tensor).eigenvalues();
      EXPECT_GT(moments.minCoeff(), 0.0) << "principal moments " << moments.transpose();
      const double tolerance = 1e-12 * moments.maxCoeff();
      for (int k = 0; k < 3; ++k) {
        EXPECT_LE(moments[k], moments[(k + 1) % 3] + moments[(k + 2) % 3] + tolerance)
            << "triangle inequality, principal moments " << moments.transpose();
      }
    }
  }
}

TEST(AllModels, GeometryIsPrimitiveAndCollisionUsesBoxesAndSpheres) {
  for (const std::string& file : kAllModels) {
    const urdf::ModelInterfaceSharedPtr model = LoadUrdf(file);
    for (const auto& [name, link] : model->links_) {
      SCOPED_TRACE(file + ": " + name);
      for (const urdf::CollisionSharedPtr& c : link->collision_array) {
        // FCL 0.7's cylinder pairs are unreliable (pitfalls.md), so collisions avoid them.
        EXPECT_TRUE(c->geometry->type == urdf::Geometry::BOX ||
                    c->geometry->type == urdf::Geometry::SPHERE)
            << c->name;
      }
      for (const urdf::VisualSharedPtr& v : link->visual_array) {
        EXPECT_NE(v->geometry->type, urdf::Geometry::MESH);
      }
    }
  }
}

TEST(AllModels, MovingJointsHaveLimitsAndALittleDamping) {
  for (const std::string& file : kAllModels) {
    const urdf::ModelInterfaceSharedPtr model = LoadUrdf(file);
    for (const auto& [name, joint] : model->joints_) {
      SCOPED_TRACE(file + ": " + name);
      if (joint->type == urdf::Joint::FIXED) continue;
      ASSERT_TRUE(joint->limits);
      EXPECT_LT(joint->limits->lower, joint->limits->upper);
      EXPECT_GT(joint->limits->effort, 0.0);
      EXPECT_GT(joint->limits->velocity, 0.0);
      ASSERT_TRUE(joint->dynamics);
      EXPECT_GT(joint->dynamics->damping, 0.0);
      if (file != "uam.urdf") {
        EXPECT_GT(joint->dynamics->friction, 0.0);
      }
    }
  }
}

// ------------------------------------------------------------------------------------------------
// The objects.

TEST(ObjectModels, NamingContract) {
  const urdf::ModelInterfaceSharedPtr cabinet = LoadUrdf("objects/cabinet.urdf");
  EXPECT_EQ(cabinet->getRoot()->name, "cabinet");
  EXPECT_EQ(RequireJoint(*cabinet, "door_hinge", urdf::Joint::REVOLUTE)->child_link_name, "door");
  EXPECT_EQ(RequireJoint(*cabinet, "door_handle_mount", urdf::Joint::FIXED)->child_link_name,
            "door_handle");
  const urdf::JointConstSharedPtr shelf = RequireJoint(*cabinet, "shelf_mount", urdf::Joint::FIXED);
  EXPECT_EQ(shelf->parent_link_name, "cabinet");
  EXPECT_EQ(shelf->child_link_name, "shelf");

  const urdf::ModelInterfaceSharedPtr chest = LoadUrdf("objects/chest.urdf");
  EXPECT_EQ(chest->getRoot()->name, "chest");
  EXPECT_EQ(RequireJoint(*chest, "drawer_slider", urdf::Joint::PRISMATIC)->child_link_name,
            "drawer");
  EXPECT_EQ(RequireJoint(*chest, "drawer_handle_mount", urdf::Joint::FIXED)->parent_link_name,
            "drawer");

  EXPECT_EQ(LoadUrdf("objects/bulb.urdf")->getRoot()->name, "bulb");
  EXPECT_EQ(LoadUrdf("objects/toy.urdf")->getRoot()->name, "toy");
  EXPECT_EQ(LoadUrdf("objects/table.urdf")->getRoot()->name, "table");
  const urdf::ModelInterfaceSharedPtr socket = LoadUrdf("objects/socket.urdf");
  EXPECT_EQ(socket->getRoot()->name, "socket");
  EXPECT_EQ(RequireJoint(*socket, "socket_seat_mount", urdf::Joint::FIXED)->child_link_name,
            "socket_seat");
}

struct GraspExpectation {
  std::string file;
  std::string link;
  Eigen::Vector3d p_RG;        // grasp frame position in the object's root frame, zero config
  Eigen::Vector3d approach_R;  // grasp +z in the root frame
};

const std::vector<GraspExpectation> kGrasps = {
    {"objects/cabinet.urdf", "door_handle", {-0.267, 0.25, 0.70}, Eigen::Vector3d::UnitX()},
    {"objects/chest.urdf", "drawer_handle", {-0.245, 0.0, 0.59}, Eigen::Vector3d::UnitX()},
    {"objects/toy.urdf", "toy", {-0.01, 0.0, 0.0}, Eigen::Vector3d::UnitX()},
    {"objects/bulb.urdf", "bulb", {0.0, 0.0, 0.046}, -Eigen::Vector3d::UnitZ()}};

TEST(ObjectModels, EveryGraspFrameIsAFixedChildOfItsLink) {
  std::set<std::string> seen;
  for (const std::string& file : kAllModels) {
    const urdf::ModelInterfaceSharedPtr model = LoadUrdf(file);
    for (const auto& [name, link] : model->links_) {
      if (!name.ends_with("_grasp")) continue;
      SCOPED_TRACE(file + ": " + name);
      const std::string owner = name.substr(0, name.size() - std::string("_grasp").size());
      ASSERT_TRUE(link->parent_joint);
      EXPECT_EQ(link->parent_joint->type, urdf::Joint::FIXED);
      EXPECT_EQ(link->parent_joint->parent_link_name, owner);
      EXPECT_TRUE(link->child_joints.empty());
      EXPECT_TRUE(link->collision_array.empty());
      seen.insert(file + ":" + owner);
    }
  }
  for (const GraspExpectation& g : kGrasps) {
    EXPECT_TRUE(seen.count(g.file + ":" + g.link)) << g.file << " has no " << g.link << "_grasp";
  }
}

TEST(ObjectModels, GraspFramesSitWhereTheReadmeSaysAndApproachIntoTheLink) {
  for (const GraspExpectation& g : kGrasps) {
    SCOPED_TRACE(g.file + ": " + g.link);
    const urdf::ModelInterfaceSharedPtr model = LoadUrdf(g.file);
    const LinkPoses poses = ComputeLinkPoses(*model, {});
    const Eigen::Isometry3d& X_RG = poses.at(g.link + "_grasp");
    EXPECT_TRUE(MatricesNear(X_RG.translation(), g.p_RG, 1e-12));
    EXPECT_TRUE(MatricesNear(X_RG.linear().col(2), g.approach_R, 1e-11));
    // The fingers close horizontally on handles and toy; x points down, like ee_link's x when the
    // arm points forward on a level vehicle.
    if (g.link != "bulb") {
      EXPECT_TRUE(MatricesNear(X_RG.linear().col(1), Eigen::Vector3d::UnitY(), 1e-11));
      EXPECT_TRUE(MatricesNear(X_RG.linear().col(0), -Eigen::Vector3d::UnitZ(), 1e-11));
    }
    // The grasp origin lies inside the graspable link, and the part between the fingers is thinner
    // than the open gripper and thicker than the closed one, 2 mm spare on each side.
    const urdf::LinkConstSharedPtr link = model->getLink(g.link);
    const Eigen::Isometry3d& X_RL = poses.at(g.link);
    auto inside = [&](const Eigen::Vector3d& p) {
      for (const urdf::CollisionSharedPtr& c : link->collision_array) {
        if (Contains(*c, X_RL, p)) return true;
      }
      return false;
    };
    ASSERT_TRUE(inside(X_RG.translation()));
    const Eigen::Vector3d y = X_RG.linear().col(1);
    double width = 0.0;
    const double step = 1e-5;
    for (double s = -0.05; s <= 0.05; s += step)
      width += inside(X_RG.translation() + s * y) ? step : 0.0;
    EXPECT_GE(width, 0.004 + 0.004) << "grasped width " << width;
    EXPECT_LE(width, 0.035 - 0.004) << "grasped width " << width;
    // Behind the grasp origin, where the palm (0.035 m back from the pad centre) goes, is free.
    const Eigen::Vector3d z = X_RG.linear().col(2);
    EXPECT_FALSE(inside(X_RG.translation() - 0.035 * z)) << "the palm would hit the part";
  }
}

TEST(ObjectModels, ContainerFramesSitOnTheirSupportSurfaces) {
  const urdf::ModelInterfaceSharedPtr cabinet = LoadUrdf("objects/cabinet.urdf");
  const LinkPoses cabinet_poses = ComputeLinkPoses(*cabinet, {{"door_hinge", 1.6}});
  EXPECT_TRUE(MatricesNear(cabinet_poses.at("shelf").matrix(), Pose({0, 0, 0.52}).matrix(), 1e-12));
  const urdf::ModelInterfaceSharedPtr chest = LoadUrdf("objects/chest.urdf");
  EXPECT_TRUE(MatricesNear(ComputeLinkPoses(*chest, {}).at("drawer").matrix(),
                           Pose({-0.02, 0, 0.515}).matrix(), 1e-12));
  EXPECT_TRUE(
      MatricesNear(ComputeLinkPoses(*chest, {{"drawer_slider", 0.25}}).at("drawer").matrix(),
                   Pose({-0.27, 0, 0.515}).matrix(), 1e-12));

  // The documented free interiors (root frame of each object), shrunk by 1 mm, touch nothing.
  struct Interior {
    urdf::ModelInterfaceSharedPtr model;
    JointValues q;
    Eigen::Vector3d lo, hi;
  };
  const std::vector<Interior> interiors = {
      {cabinet, {{"door_hinge", 1.6}}, {-0.20, -0.28, 0.52}, {0.18, 0.28, 0.88}},
      {chest, {}, {-0.18, -0.20, 0.515}, {0.14, 0.20, 0.64}},
      {chest, {{"drawer_slider", 0.3}}, {-0.48, -0.20, 0.515}, {-0.16, 0.20, 0.64}}};
  for (const Interior& interior : interiors) {
    const Eigen::Vector3d size = interior.hi - interior.lo;
    EXPECT_GE(size.x(), 0.3);
    EXPECT_GE(size.y(), 0.3);
    EXPECT_GE(size.z(), 0.06 + 0.06) << "room for a 6 cm toy and the fingers above it";
    const Body free{
        "interior", "", "",
        std::make_shared<fcl::Boxd>(size.x() - 0.002, size.y() - 0.002, size.z() - 0.002),
        Pose((interior.lo + interior.hi) / 2)};
    for (const Body& part : Bodies(*interior.model, ComputeLinkPoses(*interior.model, interior.q),
                                   interior.model->getName())) {
      EXPECT_GT(Distance(free, part), 0.0) << Describe(part) << " intrudes into the interior";
    }
  }
  // Support surfaces: the shelf's and the drawer floor's top faces are at their frames' z = 0.
  for (const auto& [model, link] :
       {std::pair{cabinet, std::string("shelf")}, std::pair{chest, std::string("drawer")}}) {
    double top = -1e9;
    for (const urdf::CollisionSharedPtr& c : model->getLink(link)->collision_array) {
      const auto& box = dynamic_cast<const urdf::Box&>(*c->geometry);
      if (std::abs(c->origin.position.x) < 0.1 && std::abs(c->origin.position.y) < 0.1) {
        top = std::max(top, c->origin.position.z + box.dim.z / 2);
      }
    }
    EXPECT_TRUE(Near(top, 0.0, 1e-12, link + " support surface height in its frame"));
  }
}

TEST(ObjectModels, ArticulatedObjectsDoNotCollideWithThemselves) {
  struct Case {
    std::string file;
    std::string joint;
    std::vector<double> values;
  };
  for (const Case& c : {Case{"objects/cabinet.urdf", "door_hinge", {0.0, 0.8, 1.6, 2.0}},
                        Case{"objects/chest.urdf", "drawer_slider", {0.0, 0.15, 0.30}}}) {
    const urdf::ModelInterfaceSharedPtr model = LoadUrdf(c.file);
    EXPECT_DOUBLE_EQ(model->getJoint(c.joint)->limits->upper, c.values.back());
    for (double value : c.values) {
      const std::vector<Body> bodies =
          Bodies(*model, ComputeLinkPoses(*model, {{c.joint, value}}), model->getName());
      for (size_t i = 0; i < bodies.size(); ++i) {
        for (size_t j = i + 1; j < bodies.size(); ++j) {
          if (bodies[i].link == bodies[j].link) continue;
          const urdf::LinkConstSharedPtr a = model->getLink(bodies[i].link);
          const urdf::LinkConstSharedPtr b = model->getLink(bodies[j].link);
          const bool fixed_pair =
              Adjacent(*model, a->name, b->name) &&
              ((a->parent_joint && a->parent_joint->type == urdf::Joint::FIXED &&
                a->parent_joint->parent_link_name == b->name) ||
               (b->parent_joint && b->parent_joint->type == urdf::Joint::FIXED &&
                b->parent_joint->parent_link_name == a->name));
          if (fixed_pair) continue;  // a handle screwed to its door may touch it
          EXPECT_GE(Distance(bodies[i], bodies[j]), 0.001)
              << c.joint << " = " << value << ": " << Describe(bodies[i]) << " vs "
              << Describe(bodies[j]);
        }
      }
    }
  }
}

TEST(ObjectModels, DoorOpensTowardsTheRobotAndLeavesTheFrontFree) {
  const urdf::ModelInterfaceSharedPtr cabinet = LoadUrdf("objects/cabinet.urdf");
  const urdf::JointConstSharedPtr hinge = cabinet->getJoint("door_hinge");
  EXPECT_TRUE(MatricesNear(ToVector(hinge->axis), Eigen::Vector3d::UnitZ(), 0.0));
  EXPECT_EQ(hinge->limits->lower, 0.0);
  EXPECT_GE(hinge->limits->upper, 1.6);
  const double x_closed = ComputeLinkPoses(*cabinet, {}).at("door_handle").translation().x();
  const double x_ajar =
      ComputeLinkPoses(*cabinet, {{"door_hinge", 0.3}}).at("door_handle").translation().x();
  EXPECT_LT(x_ajar, x_closed - 0.1) << "the handle moves towards -x (the robot) as the door opens";
  // The README's formula for the grasp frame at door angle theta.
  for (double theta : {0.0, 0.7, 1.6, 2.0}) {
    const Eigen::Isometry3d X_CG =
        ComputeLinkPoses(*cabinet, {{"door_hinge", theta}}).at("door_handle_grasp");
    const Eigen::Vector3d p(-0.20 - 0.067 * std::cos(theta) - 0.55 * std::sin(theta),
                            -0.30 - 0.067 * std::sin(theta) + 0.55 * std::cos(theta), 0.70);
    EXPECT_TRUE(MatricesNear(X_CG.translation(), p, 1e-12)) << "theta " << theta;
    EXPECT_TRUE(MatricesNear(X_CG.linear(), Rz(theta) * Ry(kPi / 2), 1e-11)) << "theta " << theta;
  }
  // The region in front of the opening, 0.4 m deep, is free once the door is open.
  const Body front{"front", "", "", std::make_shared<fcl::Boxd>(0.40, 0.56, 0.86),
                   Pose({-0.40, 0.0, 0.45})};
  for (double angle : {1.6, hinge->limits->upper}) {
    for (const Body& part :
         Bodies(*cabinet, ComputeLinkPoses(*cabinet, {{"door_hinge", angle}}), "cabinet")) {
      if (part.link != "door" && part.link != "door_handle") continue;
      EXPECT_GE(Distance(front, part), 0.015) << "door at " << angle << ": " << Describe(part);
    }
  }
}

TEST(ObjectModels, DrawerSlidesOutTowardsTheRobot) {
  const urdf::ModelInterfaceSharedPtr chest = LoadUrdf("objects/chest.urdf");
  const urdf::JointConstSharedPtr slider = chest->getJoint("drawer_slider");
  EXPECT_EQ(slider->limits->lower, 0.0);
  EXPECT_GE(slider->limits->upper, 0.2);
  const Eigen::Vector3d closed = ComputeLinkPoses(*chest, {}).at("drawer_handle").translation();
  const Eigen::Vector3d open = ComputeLinkPoses(*chest, {{"drawer_slider", slider->limits->upper}})
                                   .at("drawer_handle")
                                   .translation();
  EXPECT_TRUE(MatricesNear(open - closed, Eigen::Vector3d(-slider->limits->upper, 0, 0), 1e-12));
}

// The socket guides the bulb like a real lamp socket: a square bore that fits the screw with 0.5 mm
// a side, its contact exactly at the seat (a physical stop), and a chamfered mouth (funnel) whose
// walls lean 28° from the feed axis — below atan(1/μ) = 51° for the simulator's friction μ = 0.8,
// so a screw pushed up against a wall slides towards the axis instead of sticking.
TEST(ObjectModels, BulbSeatsOnTheSocketContactAndItsMouthGuidesTheScrew) {
  const urdf::ModelInterfaceSharedPtr socket = LoadUrdf("objects/socket.urdf");
  const urdf::ModelInterfaceSharedPtr bulb = LoadUrdf("objects/bulb.urdf");
  const LinkPoses socket_poses = ComputeLinkPoses(*socket, {});
  const Eigen::Isometry3d& X_SSeat = socket_poses.at("socket_seat");
  EXPECT_TRUE(MatricesNear(X_SSeat.matrix(), Pose({0, 0, -0.022}, Rx(kPi)).matrix(), 1e-11));
  const std::vector<Body> socket_bodies = Bodies(*socket, socket_poses, "socket");
  // The closest socket part to the bulb at X_SBulb (and which it is).
  auto closest = [&](const Eigen::Isometry3d& X_SBulb, std::string* socket_part = nullptr,
                     std::string* bulb_part = nullptr) {
    double best = 1e9;
    for (const Body& b : Bodies(*bulb, ComputeLinkPoses(*bulb, {}, X_SBulb), "bulb")) {
      for (const Body& s : socket_bodies) {
        const double d = Distance(b, s);
        if (d < best) {
          best = d;
          if (socket_part) *socket_part = s.shape;
          if (bulb_part) *bulb_part = b.shape;
        }
      }
    }
    return best;
  };
  auto clear_of_all_but_contact = [&](const Eigen::Isometry3d& X_SBulb) {
    double best = 1e9;
    for (const Body& b : Bodies(*bulb, ComputeLinkPoses(*bulb, {}, X_SBulb), "bulb")) {
      for (const Body& s : socket_bodies) {
        if (s.shape != "contact") best = std::min(best, Distance(b, s));
      }
    }
    return best;
  };
  // Seated: the screw's tip on the contact, the screw 0.5 mm clear of the bore.
  std::string part;
  EXPECT_NEAR(closest(X_SSeat, &part), 0.0, 1e-9);
  EXPECT_EQ(part, "contact");
  EXPECT_NEAR(clear_of_all_but_contact(X_SSeat), 0.0005, 1e-9);
  // Fed straight up along the seat's axis from 6 cm below, turned about that axis by up to the
  // place tolerance (0.02 rad: the square screw in the square bore) and up to 0.1 mm off the axis,
  // the bulb stays 0.2 mm clear of every part but the contact, and clear of that until the seat.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  std::uniform_real_distribution<double> turn(-0.02, 0.02);
  for (int sample = 0; sample < 200; ++sample) {
    const double s = 0.06 * (sample % 100) / 99.0;  // distance still to go
    const double r = sample < 100 ? 0.0001 : 0.0;
    const double direction = angle(rng);
    const Eigen::Isometry3d X_SBulb =
        Pose({r * std::cos(direction), r * std::sin(direction), 0.0}) * X_SSeat *
        Pose({0, 0, s}, Rz(turn(rng)));
    ASSERT_GE(clear_of_all_but_contact(X_SBulb), 0.0002)
        << "sample " << sample << " at " << s << " m to go";
    if (s > 1e-4) {
      ASSERT_GT(closest(X_SBulb), 0.0) << "sample " << sample << " at " << s << " m to go";
    }
  }
  // Fed straight up up to 9 mm off the axis (in any direction), the first thing the bulb touches is
  // a funnel wall, with its screw: nothing flat faces the feed (where a screw off the axis would
  // jam), and the wall turns it towards the bore.
  for (int sample = 0; sample < 120; ++sample) {
    const double r = 0.009 * (sample % 12 + 1) / 12.0;
    const double direction = angle(rng);
    const Eigen::Vector3d off(r * std::cos(direction), r * std::sin(direction), 0.0);
    double s = 0.06;
    std::string socket_part, bulb_part;
    while (s > 0.0 && closest(Pose(off) * X_SSeat * Pose({0, 0, s}, Rz(turn(rng))), &socket_part,
                              &bulb_part) > 0.0) {
      s -= 0.0002;
    }
    ASSERT_GT(s, 0.0) << "sample " << sample << ": reached the seat " << r << " m off the axis";
    EXPECT_THAT(socket_part, ::testing::StartsWith("funnel_"))
        << "sample " << sample << ", " << r << " m off the axis, " << s << " m to go";
    EXPECT_EQ(bulb_part, "screw") << "sample " << sample << ", " << r << " m off the axis";
  }
  // The funnel walls lean 28° from the feed axis (their long side), within the friction cone's
  // complement: tan 28° = 0.53 < 1/μ = 1.25.
  int walls = 0;
  for (const urdf::CollisionSharedPtr& c : socket->getLink("socket")->collision_array) {
    if (c->name.rfind("funnel_", 0) != 0) continue;
    ++walls;
    const Eigen::Vector3d along = ToIsometry(c->origin).linear().col(2);
    EXPECT_NEAR(std::acos(along.z()), 28.0 * kPi / 180.0, 1e-9) << c->name;
    EXPECT_LT(std::tan(std::acos(along.z())), 1.0 / 0.8) << c->name;
  }
  EXPECT_EQ(walls, 4);
}

// ------------------------------------------------------------------------------------------------
// Witness configurations: for each documented grasp or placement, an arm configuration whose base
// pose (derived from the grasp) is level (or inverted for the bulb) and keeps the robot clear of
// the scene: rotors by 2 cm, every other link by 3 mm, with the gripper open. The base poses are
// the ones models/README.md lists.

struct SceneObject {
  std::string file;
  Eigen::Isometry3d X_WO;
  JointValues q;
};

struct Witness {
  std::string name;
  std::vector<SceneObject> scene;
  int grasped;             // index into scene
  std::string grasp_link;  // the frame the ee goes to
  JointValues q_arm;
  Eigen::Vector3d p_WB;  // expected base position (README), 1 mm
  Eigen::Matrix3d R_WB;  // expected base attitude
};

std::vector<Witness> Witnesses() {
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  const Eigen::Matrix3d level = Eigen::Matrix3d::Identity();
  const double h = -kPi / 2;
  const SceneObject ceiling{"", Pose({0, 0, 2.0}), {}};  // a slab above the socket (see below)
  return {
      {"door handle, door closed",
       {{"objects/cabinet.urdf", I, {}}},
       0,
       "door_handle_grasp",
       {{"arm_1", -1.0}, {"arm_2", -0.3}, {"arm_3", h + 1.3}},
       {-0.615, 0.25, 0.850},
       level},
      {"door handle, door open 1.6 rad",
       {{"objects/cabinet.urdf", I, {{"door_hinge", 1.6}}}},
       0,
       "door_handle_grasp",
       {{"arm_1", -1.0}, {"arm_2", -0.3}, {"arm_3", h + 1.3}},
       {-0.738, -0.731, 0.850},
       Rz(1.6)},
      {"toy placed on the shelf",
       {{"objects/cabinet.urdf", I, {{"door_hinge", 1.6}}},
        {"objects/toy.urdf", Pose({-0.10, 0.0, 0.552}), {}}},
       1,
       "toy_grasp",
       {{"arm_1", h}, {"arm_2", 0.0}, {"arm_3", 0.0}},
       {-0.485, 0.0, 0.592},
       level},
      {"drawer handle, drawer closed",
       {{"objects/chest.urdf", I, {}}},
       0,
       "drawer_handle_grasp",
       {{"arm_1", -1.0}, {"arm_2", -0.3}, {"arm_3", h + 1.3}},
       {-0.593, 0.0, 0.740},
       level},
      {"drawer handle, drawer open 0.25 m",
       {{"objects/chest.urdf", I, {{"drawer_slider", 0.25}}}},
       0,
       "drawer_handle_grasp",
       {{"arm_1", -1.0}, {"arm_2", -0.3}, {"arm_3", h + 1.3}},
       {-0.843, 0.0, 0.740},
       level},
      {"toy placed in the open drawer",
       {{"objects/chest.urdf", I, {{"drawer_slider", 0.25}}},
        {"objects/toy.urdf", Pose({-0.24, 0.0, 0.547}), {}}},
       1,
       "toy_grasp",
       {{"arm_1", 0.0}, {"arm_2", 0.0}, {"arm_3", h}},
       {-0.355, 0.0, 0.857},
       level},
      {"toy on the table",
       {{"objects/table.urdf", I, {}}, {"objects/toy.urdf", Pose({0.25, 0.0, 0.752}), {}}},
       1,
       "toy_grasp",
       {{"arm_1", 0.0}, {"arm_2", h}, {"arm_3", 0.0}},
       {0.005, 0.0, 0.932},
       level},
      {"bulb standing on the table",
       {{"objects/table.urdf", I, {}}, {"objects/bulb.urdf", Pose({0.2, 0.0, 0.722}), {}}},
       1,
       "bulb_grasp",
       {},
       {0.2, 0.0, 1.183},
       level},
      {"bulb screwed into the ceiling socket",
       {{"objects/socket.urdf", Pose({0, 0, 2.0}), {}},
        {"objects/bulb.urdf", Pose({0, 0, 2.0 - 0.022}, Rx(kPi)), {}},
        ceiling},
       1,
       "bulb_grasp",
       {},
       {0.0, 0.0, 1.517},
       Rx(kPi)},
  };
}

TEST(Witness, RobotReachesEveryDocumentedGraspClearOfTheScene) {
  const urdf::ModelInterfaceSharedPtr robot = LoadUrdf("uam.urdf");
  for (const Witness& w : Witnesses()) {
    SCOPED_TRACE(w.name);
    // The scene: each object's collision bodies; an empty file is a 2 cm ceiling slab whose
    // underside is at the pose's z.
    std::vector<urdf::ModelInterfaceSharedPtr> models;
    std::vector<std::vector<Body>> scene;
    Eigen::Isometry3d X_WGrasp = Eigen::Isometry3d::Identity();
    for (size_t k = 0; k < w.scene.size(); ++k) {
      const SceneObject& object = w.scene[k];
      if (object.file.empty()) {
        scene.push_back({{"ceiling", "", "", std::make_shared<fcl::Boxd>(4.0, 4.0, 0.02),
                          object.X_WO * Pose({0, 0, 0.01})}});
        continue;
      }
      models.push_back(LoadUrdf(object.file));
      const LinkPoses poses = ComputeLinkPoses(*models.back(), object.q, object.X_WO);
      scene.push_back(Bodies(*models.back(), poses, models.back()->getName()));
      if (static_cast<int>(k) == w.grasped) X_WGrasp = poses.at(w.grasp_link);
    }
    // Base pose that puts ee_link exactly on the grasp frame.
    JointValues q = w.q_arm;
    q["gripper"] = 0.0175;
    const Eigen::Isometry3d X_BE = ComputeLinkPoses(*robot, q).at("ee_link");
    const Eigen::Isometry3d X_WB = X_WGrasp * X_BE.inverse();
    EXPECT_TRUE(MatricesNear(X_WB.translation(), w.p_WB, 1e-3)) << "base position (README)";
    EXPECT_TRUE(MatricesNear(X_WB.linear(), w.R_WB, 1e-9)) << "base attitude";
    for (const auto& [name, value] : w.q_arm) {
      const urdf::JointConstSharedPtr joint = robot->getJoint(name);
      EXPECT_GE(value, joint->limits->lower) << name;
      EXPECT_LE(value, joint->limits->upper) << name;
    }
    const std::vector<Body> robot_bodies = Bodies(*robot, ComputeLinkPoses(*robot, q, X_WB), "uam");
    for (size_t k = 0; k < scene.size(); ++k) {
      for (const Body& part : scene[k]) {
        for (const Body& link : robot_bodies) {
          const double margin = link.link.ends_with("_rotor") ? 0.02 : 0.003;
          EXPECT_GE(Distance(link, part), margin) << Describe(link) << " vs " << Describe(part);
        }
      }
    }
    // A held free object (toy, bulb) stays clear of the rest of the scene by 1 mm — except the
    // socket a bulb is screwed into (its tip on the contact, 0.5 mm in the bore: the test above).
    const std::string& held_file = w.scene[w.grasped].file;
    if (held_file.ends_with("toy.urdf") || held_file.ends_with("bulb.urdf")) {
      for (const Body& part : scene[w.grasped]) {
        for (size_t other = 0; other < scene.size(); ++other) {
          if (static_cast<int>(other) == w.grasped) continue;
          const bool container = held_file.ends_with("bulb.urdf") &&
                                 w.scene[other].file.ends_with("socket.urdf");
          if (container) continue;
          for (const Body& rest : scene[other]) {
            EXPECT_GE(Distance(part, rest), 0.001) << Describe(part) << " vs " << Describe(rest);
          }
        }
      }
    }
  }
}

}  // namespace
}  // namespace uamp::test
