#pragma once

// Hand-built models for the collision tests and benchmarks: shapes, a free-flying body, and a
// stand-in for the UAM and the cabinet that follow the naming contract of models/ (base_link,
// gen<i>_gimbal/gen<i>_rotor, arm_link_1..3, gripper fingers, ee_link; cabinet door, door_handle,
// shelf). The stand-ins are not the bundled URDFs: dimensions are plausible, not measured.

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "uamp/collision/collision.h"
#include "uamp/model/math.h"
#include "uamp/model/model.h"

namespace uamp::test {

using planner::Geometry;
using planner::GeometryType;
using planner::Joint;
using planner::JointType;
using planner::Link;
using planner::Model;
using planner::Shape;

inline Geometry BoxGeometry(const Eigen::Vector3d& size) {
  Geometry g;
  g.type = GeometryType::kBox;
  g.box_size = size;
  return g;
}
inline Geometry SphereGeometry(double radius) {
  Geometry g;
  g.type = GeometryType::kSphere;
  g.radius = radius;
  return g;
}
inline Geometry CapsuleGeometry(double radius, double length) {
  Geometry g;
  g.type = GeometryType::kCapsule;
  g.radius = radius;
  g.length = length;
  return g;
}
inline Geometry CylinderGeometry(double radius, double length) {
  Geometry g;
  g.type = GeometryType::kCylinder;
  g.radius = radius;
  g.length = length;
  return g;
}

/// A closed box mesh (12 outward triangles) centred at `center`.
inline std::shared_ptr<planner::TriangleMesh> BoxMesh(
    const Eigen::Vector3d& size, const Eigen::Vector3d& center = Eigen::Vector3d::Zero()) {
  auto mesh = std::make_shared<planner::TriangleMesh>();
  for (int i = 0; i < 8; ++i) {
    mesh->vertices.push_back(center + 0.5 * Eigen::Vector3d((i & 1) ? size.x() : -size.x(),
                                                            (i & 2) ? size.y() : -size.y(),
                                                            (i & 4) ? size.z() : -size.z()));
  }
  const int faces[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                            {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (const auto& f : faces) mesh->triangles.emplace_back(f[0], f[1], f[2]);
  return mesh;
}

inline Geometry MeshGeometry(
    std::shared_ptr<const planner::TriangleMesh> mesh,
    std::vector<std::shared_ptr<const planner::TriangleMesh>> pieces = {}) {
  Geometry g;
  g.type = GeometryType::kMesh;
  g.mesh_file = "hand-built";
  g.mesh = std::move(mesh);
  g.convex_pieces = std::move(pieces);
  return g;
}

inline Shape MakeShape(const Geometry& geometry,
                       const Eigen::Isometry3d& X_LG = Eigen::Isometry3d::Identity(),
                       std::string name = "") {
  Shape s;
  s.name = std::move(name);
  s.X_LG = X_LG;
  s.geometry = geometry;
  return s;
}

inline Eigen::Isometry3d Translation(double x, double y, double z) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(x, y, z);
  return X;
}

inline Joint MakeJoint(const std::string& name, JointType type, int parent, int child,
                       const Eigen::Isometry3d& X_PJ, const Eigen::Vector3d& axis, double lower,
                       double upper) {
  Joint j;
  j.name = name;
  j.type = type;
  j.parent_link = parent;
  j.child_link = child;
  j.X_PJ = X_PJ;
  j.axis_J = axis;
  j.limits.lower = lower;
  j.limits.upper = upper;
  return j;
}

/// A model whose root is the single link `name` carrying `shapes` (its pose is the root pose).
inline std::shared_ptr<Model> SingleLinkModel(const std::string& name, std::vector<Shape> shapes) {
  auto model = std::make_shared<Model>(name);
  Link link;
  link.name = name;
  link.collisions = std::move(shapes);
  model->AddLink(link);
  model->Finalize();
  return model;
}

/// Adds a VKC-like virtual base (prismatic x, y, z; revolute about x, y, z) from a new root link
/// "world" and returns the index of the last virtual link, to which the body is attached.
inline int AddVirtualBase(Model* model) {
  const int world = model->AddLink(Link{.name = "world"});
  const std::array<const char*, 6> names = {"base_x",    "base_y",     "base_z",
                                            "base_roll", "base_pitch", "base_yaw"};
  int parent = world;
  for (int i = 0; i < 5; ++i) {
    const int child = model->AddLink(Link{.name = std::string(names[i]) + "_link"});
    model->AddJoint(MakeJoint(names[i], i < 3 ? JointType::kPrismatic : JointType::kRevolute,
                              parent, child, Eigen::Isometry3d::Identity(),
                              Eigen::Vector3d::Unit(i % 3), i < 3 ? -10.0 : -M_PI,
                              i < 3 ? 10.0 : M_PI));
    parent = child;
  }
  return parent;
}

/// Joins `child` to the virtual base's last link with the sixth virtual joint (yaw).
inline void AttachToVirtualBase(Model* model, int last_virtual, int child) {
  model->AddJoint(MakeJoint("base_yaw", JointType::kRevolute, last_virtual, child,
                            Eigen::Isometry3d::Identity(), Eigen::Vector3d::UnitZ(), -M_PI, M_PI));
}

struct UamStandInOptions {
  bool virtual_base = true;   ///< Root "world" + 6 virtual joints (like the VKC).
  bool gimbals_fixed = true;  ///< Gimbal joints fixed (locked, as in the VKC) or passive revolute.
  bool held_box = false;      ///< A box held between the fingers ("toy/toy").
};

/// A stand-in for the UAM following models/'s naming contract. Links: base_link (frame box + four
/// carbon-tube capsules), gen<i>_gimbal (no geometry), gen<i>_rotor (quadcopter box), arm_link_1..3
/// (capsules), gripper_finger_left/right (boxes, the right one mimics), ee_link; optionally a
/// held box "toy/toy" fixed to ee_link.
inline std::shared_ptr<Model> UamStandIn(const UamStandInOptions& options = {}) {
  auto model = std::make_shared<Model>("uam_stand_in");
  int last_virtual = -1;
  if (options.virtual_base) last_virtual = AddVirtualBase(model.get());
  Link base{.name = "base_link"};
  base.collisions.push_back(
      MakeShape(BoxGeometry({0.10, 0.10, 0.04}), Eigen::Isometry3d::Identity(), "frame"));
  for (int i = 0; i < 4; ++i) {
    const double psi = M_PI / 4 + i * M_PI / 2;
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    // Tubes run from the frame to just inside the generators, along the arm's x axis.
    X.linear() = Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                 Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
    X.translation() =
        Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()) * Eigen::Vector3d(0.085, 0.0, 0.0);
    base.collisions.push_back(
        MakeShape(CapsuleGeometry(0.006, 0.07), X, "tube" + std::to_string(i + 1)));
  }
  const int base_link = model->AddLink(base);
  if (options.virtual_base) AttachToVirtualBase(model.get(), last_virtual, base_link);
  for (int i = 1; i <= 4; ++i) {
    const double psi = M_PI / 4 + (i - 1) * M_PI / 2;
    const std::string g = "gen" + std::to_string(i);
    const int gimbal = model->AddLink(Link{.name = g + "_gimbal"});
    Link rotor_link{.name = g + "_rotor"};
    rotor_link.collisions.push_back(
        MakeShape(BoxGeometry({0.15, 0.15, 0.035}), Eigen::Isometry3d::Identity(), "quadcopter"));
    const int rotor = model->AddLink(rotor_link);
    Eigen::Isometry3d X_tilt = planner::PoseFromXyzRpy(
        Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()) * Eigen::Vector3d(0.21, 0.0, 0.0),
        {0.0, 0.0, psi});
    const JointType type = options.gimbals_fixed ? JointType::kFixed : JointType::kRevolute;
    Joint tilt = MakeJoint(g + "_tilt", type, base_link, gimbal, X_tilt, Eigen::Vector3d::UnitX(),
                           -M_PI / 2, M_PI / 2);
    tilt.passive = true;
    model->AddJoint(tilt);
    Joint twist = MakeJoint(g + "_twist", type, gimbal, rotor, Eigen::Isometry3d::Identity(),
                            Eigen::Vector3d::UnitY(), -M_PI / 2, M_PI / 2);
    twist.passive = true;
    model->AddJoint(twist);
  }
  // Arm below the frame: yaw, then two pitch joints; links hang along −z.
  auto capsule_link = [&](const std::string& name, double length) {
    Link link{.name = name};
    link.collisions.push_back(
        MakeShape(CapsuleGeometry(0.012, length), Translation(0.0, 0.0, -0.5 * length)));
    return model->AddLink(link);
  };
  const int arm1 = capsule_link("arm_link_1", 0.03);
  const int arm2 = capsule_link("arm_link_2", 0.12);
  const int arm3 = capsule_link("arm_link_3", 0.10);
  model->AddJoint(MakeJoint("arm_1", JointType::kRevolute, base_link, arm1,
                            Translation(0.0, 0.0, -0.035), Eigen::Vector3d::UnitZ(), -M_PI, M_PI));
  model->AddJoint(MakeJoint("arm_2", JointType::kRevolute, arm1, arm2, Translation(0.0, 0.0, -0.04),
                            Eigen::Vector3d::UnitY(), -2.0, 2.0));
  model->AddJoint(MakeJoint("arm_3", JointType::kRevolute, arm2, arm3, Translation(0.0, 0.0, -0.13),
                            Eigen::Vector3d::UnitY(), -2.2, 2.2));
  // Parallel gripper at the end of arm_link_3: fingers slide along y.
  Link left{.name = "gripper_finger_left"};
  left.collisions.push_back(
      MakeShape(BoxGeometry({0.012, 0.004, 0.04}), Translation(0.0, 0.002, -0.02)));
  Link right{.name = "gripper_finger_right"};
  right.collisions.push_back(
      MakeShape(BoxGeometry({0.012, 0.004, 0.04}), Translation(0.0, -0.002, -0.02)));
  const int finger_left = model->AddLink(left);
  const int finger_right = model->AddLink(right);
  const int gripper = model->AddJoint(MakeJoint("gripper", JointType::kPrismatic, arm3, finger_left,
                                                Translation(0.0, 0.0, -0.11),
                                                Eigen::Vector3d::UnitY(), 0.002, 0.0175));
  Joint mimic = MakeJoint("gripper_mimic", JointType::kPrismatic, arm3, finger_right,
                          Translation(0.0, 0.0, -0.11), -Eigen::Vector3d::UnitY(), 0.002, 0.0175);
  mimic.mimic = planner::Mimic{gripper, 1.0, 0.0};
  model->AddJoint(mimic);
  const int ee = model->AddLink(Link{.name = "ee_link"});
  model->AddJoint(MakeJoint("ee_fixed", JointType::kFixed, arm3, ee, Translation(0.0, 0.0, -0.15),
                            Eigen::Vector3d::UnitX(), 0.0, 0.0));
  if (options.held_box) {
    Link toy{.name = "toy/toy"};
    toy.collisions.push_back(MakeShape(BoxGeometry({0.03, 0.03, 0.03})));
    const int toy_link = model->AddLink(toy);
    model->AddJoint(MakeJoint("attach/toy", JointType::kFixed, ee, toy_link,
                              Translation(0.0, 0.0, 0.0), Eigen::Vector3d::UnitX(), 0.0, 0.0));
  }
  model->Finalize();
  return model;
}

/// A stand-in cabinet (root "cabinet": a carcass of five boards, revolute door_hinge to "door",
/// fixed "door_handle" with "door_handle_grasp", fixed "shelf"), 0.5 m wide, 0.4 m deep, 0.7 m
/// tall, front facing −x, bottom at z = 0 of its root frame.
inline std::shared_ptr<Model> CabinetStandIn() {
  auto model = std::make_shared<Model>("cabinet_stand_in");
  const double w = 0.5, d = 0.4, h = 0.7, t = 0.02;
  Link body{.name = "cabinet"};
  body.collisions.push_back(
      MakeShape(BoxGeometry({t, w, h}), Translation(d - t / 2, 0, h / 2), "back"));
  body.collisions.push_back(
      MakeShape(BoxGeometry({d, t, h}), Translation(d / 2, w / 2 - t / 2, h / 2), "left"));
  body.collisions.push_back(
      MakeShape(BoxGeometry({d, t, h}), Translation(d / 2, -w / 2 + t / 2, h / 2), "right"));
  body.collisions.push_back(
      MakeShape(BoxGeometry({d, w, t}), Translation(d / 2, 0, h - t / 2), "top"));
  body.collisions.push_back(
      MakeShape(BoxGeometry({d, w, t}), Translation(d / 2, 0, t / 2), "bottom"));
  const int root = model->AddLink(body);
  Link door{.name = "door"};
  door.collisions.push_back(MakeShape(BoxGeometry({t, w, h}), Translation(-t / 2, w / 2, h / 2)));
  const int door_link = model->AddLink(door);
  // Hinge on the right edge of the front (y = −w/2), door extends along +y when closed.
  model->AddJoint(MakeJoint("door_hinge", JointType::kRevolute, root, door_link,
                            Translation(0.0, -w / 2, 0.0), Eigen::Vector3d::UnitZ(), 0.0, 1.8));
  Link handle{.name = "door_handle"};
  handle.collisions.push_back(MakeShape(CapsuleGeometry(0.008, 0.12)));
  const int handle_link = model->AddLink(handle);
  model->AddJoint(MakeJoint("door_handle_joint", JointType::kFixed, door_link, handle_link,
                            Translation(-t - 0.03, w - 0.06, h / 2), Eigen::Vector3d::UnitX(), 0,
                            0));
  const int grasp = model->AddLink(Link{.name = "door_handle_grasp"});
  model->AddJoint(MakeJoint("door_handle_grasp_joint", JointType::kFixed, handle_link, grasp,
                            planner::PoseFromXyzRpy({-0.1, 0, 0}, {0, M_PI / 2, 0}),
                            Eigen::Vector3d::UnitX(), 0, 0));
  Link shelf{.name = "shelf"};
  shelf.collisions.push_back(MakeShape(BoxGeometry({d - 2 * t, w - 2 * t, t})));
  const int shelf_link = model->AddLink(shelf);
  model->AddJoint(MakeJoint("shelf_joint", JointType::kFixed, root, shelf_link,
                            Translation(d / 2, 0.0, h / 2), Eigen::Vector3d::UnitX(), 0, 0));
  model->Finalize();
  return model;
}

/// The UAM stand-in in front of the cabinet stand-in, which stands on a floor (a 4 m × 4 m slab
/// whose top is z = 0) with its open front at x = 1.0 facing −x, door at `door_angle`.
struct CabinetScene {
  std::shared_ptr<Model> uam;
  std::vector<planner::StaticBody> statics;
};

inline CabinetScene MakeCabinetScene(double door_angle = 0.0, bool held_box = false) {
  CabinetScene scene;
  scene.uam = UamStandIn({.held_box = held_box});
  Eigen::VectorXd q(1);
  q << door_angle;
  scene.statics.push_back(
      planner::MakeStaticBody("cabinet", *CabinetStandIn(), Translation(1.0, 0.0, 0.0), q));
  scene.statics.push_back(
      planner::MakeStaticBody("floor", BoxGeometry({4.0, 4.0, 0.1}), Translation(0.0, 0.0, -0.05)));
  return scene;
}

/// A random configuration of the UAM stand-in near the cabinet: base in [0.3, 1.2] × [−0.5, 0.5]
/// × [0.1, 0.9] m, roll and pitch within ±0.3 rad, any yaw; arm and gripper uniform in limits.
inline Eigen::VectorXd RandomUamConfiguration(const Model& uam, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::VectorXd q(uam.num_positions());
  const Eigen::VectorXd lo = uam.PositionLowerLimits(), hi = uam.PositionUpperLimits();
  for (int i = 0; i < q.size(); ++i) q[i] = lo[i] + (hi[i] - lo[i]) * u(rng);
  q[0] = 0.3 + 0.9 * u(rng);
  q[1] = -0.5 + u(rng);
  q[2] = 0.1 + 0.8 * u(rng);
  q[3] = 0.3 * (2 * u(rng) - 1);
  q[4] = 0.3 * (2 * u(rng) - 1);
  q[5] = M_PI * (2 * u(rng) - 1);
  return q;
}

}  // namespace uamp::test
