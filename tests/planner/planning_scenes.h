#pragma once

// Scenes for sampling and optimisation tests, built from the bundled models: the UAM flying
// through a window in a wall, weaving through a grove of pillars, and holding the cabinet's door
// handle (witness configuration from models/README.md).

#include <memory>
#include <string>
#include <vector>

#include "test_util.h"
#include "uamp/bench/benchmark.h"
#include "uamp/collision/checker.h"
#include "uamp/collision/collision.h"
#include "uamp/model/math.h"
#include "uamp/model_io/urdf.h"
#include "uamp/model/vkc.h"
#include "uamp/model/world.h"

namespace uamp::planner::test {

inline ChainRobot BundledRobot() {
  static const UrdfImport robot = LoadUrdfFile(uamp::test::SourceDir() + "/models/uam.urdf");
  return ChainRobot{robot.model, robot.robot.end_effector, robot.robot.gripper_joint,
                    robot.robot.arm_joints};
}

inline std::shared_ptr<const Model> BundledObject(const std::string& name) {
  return LoadUrdfFile(uamp::test::SourceDir() + "/models/objects/" + name + ".urdf").model;
}

inline StaticBody Box(const std::string& name, const Eigen::Vector3d& size,
                      const Eigen::Vector3d& center) {
  Geometry g;
  g.type = GeometryType::kBox;
  g.box_size = size;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = center;
  return MakeStaticBody(name, g, X);
}

inline StaticBody Pillar(const std::string& name, double x, double y) {
  Geometry g;
  g.type = GeometryType::kCylinder;
  g.radius = 0.1;
  g.length = 2.5;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() << x, y, 1.25;
  return MakeStaticBody(name, g, X);
}

inline StaticBody Floor() { return Box("floor", {8, 8, 0.02}, {0, 0, -0.01}); }

// A scene object (box or cylinder) of uamp/bench/benchmark.h's scenes as a static body.
inline StaticBody ToStaticBody(const SceneObject& object) {
  Geometry g;
  if (object.kind == ObjectKind::kCylinder) {
    g.type = GeometryType::kCylinder;
    g.radius = object.radius;
    g.length = object.length;
  } else {
    g.type = GeometryType::kBox;
    g.box_size = object.box_size;
  }
  return MakeStaticBody(object.name, g, object.X_WO);
}

inline std::vector<StaticBody> ToStaticBodies(const std::vector<SceneObject>& objects) {
  std::vector<StaticBody> bodies;
  for (const SceneObject& o : objects) bodies.push_back(ToStaticBody(o));
  return bodies;
}

// The benchmark's clutter scenes (uamp/bench/benchmark.h), shared with `uamp bench`.
// A wall at x = 0 with a 0.9 × 0.9 m window centred at y = 1.0, z = 1.05. The straight line from
// (−1.5, −0.5, 1) to (1.5, −0.5, 1) runs into the wall.
inline std::vector<StaticBody> WindowScene() {
  return ToStaticBodies(::uamp::planner::WindowScene());
}

// Pillars of radius 0.1 in staggered rows; the straight line along y = 0 hits two of them.
inline std::vector<StaticBody> GroveScene() { return ToStaticBodies(::uamp::planner::GroveScene()); }

inline CollisionWorldOptions SceneOptions(const ChainRobot& robot,
                                          std::vector<AllowedPair> extra = {}) {
  CollisionWorldOptions options;
  options.safety_margin = 0.005;
  options.allow_overlaps_at_reference = false;
  options.allowed_pairs = RobotAllowedPairs(robot);
  for (AllowedPair& p : extra) options.allowed_pairs.push_back(std::move(p));
  return options;
}

// The robot alone at a base pose (level, yaw 0), arm at home.
struct FreeFlight {
  ChainRobot robot = BundledRobot();
  std::shared_ptr<const Vkc> vkc;
  std::unique_ptr<ConfigurationChecker> checker;
  Eigen::VectorXd start;
};

inline FreeFlight MakeFreeFlight(std::vector<StaticBody> scene, const Eigen::Vector3d& p_start) {
  FreeFlight f;
  f.vkc = std::make_shared<const Vkc>(Vkc::Build(f.robot, f.robot.model->HomePositions(), {}));
  f.checker = std::make_unique<ConfigurationChecker>(
      f.vkc, CollisionWorld(f.vkc->shared_model(), std::move(scene), SceneOptions(f.robot)));
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = p_start;
  f.start = f.vkc->ToConfiguration(X, f.robot.model->HomePositions(), {});
  return f;
}

// The UAM holding the closed cabinet door's handle, chain closed at the cabinet (at the world
// origin), the hinge movable.
struct DoorOpening {
  ChainRobot robot = BundledRobot();
  WorldState world;
  std::shared_ptr<const Vkc> vkc;
  std::unique_ptr<ConfigurationChecker> checker;
  Eigen::VectorXd start;
  int hinge_variable = -1;
};

inline DoorOpening MakeDoorOpening() {
  DoorOpening d;
  const Model& robot = *d.robot.model;
  d.world.robot_q = robot.HomePositions();
  const double arm[3] = {-1.0, -0.3, -0.2708};
  for (int i = 0; i < 3; ++i) {
    d.world.robot_q[robot.joint(*robot.FindJoint(d.robot.arm_joints[i])).q_index] = arm[i];
  }
  d.world.robot_q[robot.joint(*robot.FindJoint(d.robot.gripper_joint)).q_index] = 0.0175;
  d.world.X_W_base.translation() << -0.615, 0.25, 0.85;
  ObjectState cabinet;
  cabinet.name = "cabinet";
  cabinet.model = BundledObject("cabinet");
  cabinet.q = cabinet.model->HomePositions();
  cabinet.movable = true;
  d.world.objects.push_back(cabinet);
  Grasp(d.robot, 0, *cabinet.model->FindLink("door_handle"), &d.world);
  ChainOptions options;
  options.movable_object_joints = {"door_hinge"};
  options.closed_chain = true;
  d.vkc = std::make_shared<const Vkc>(BuildVkc(d.world, d.robot, options));
  d.checker = std::make_unique<ConfigurationChecker>(
      d.vkc, CollisionWorld(d.vkc->shared_model(), {Floor()},
                            // The cabinet stands on the floor by design.
                            SceneOptions(d.robot, {{"cabinet/cabinet", "floor"}})));
  d.start = CurrentConfiguration(d.world, *d.vkc);
  const std::vector<std::string> names = d.vkc->model().PositionNames();
  for (int i = 0; i < static_cast<int>(names.size()); ++i) {
    if (names[i] == "cabinet/door_hinge") d.hinge_variable = i;
  }
  return d;
}

}  // namespace uamp::planner::test
