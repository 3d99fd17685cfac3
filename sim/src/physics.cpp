#include "uamp/sim/physics.h"

#include <ode/ode.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <optional>
#include <stdexcept>

#include "ode_runtime.h"
#include "uamp/model/geometry_box.h"
#include "uamp/model/kinematics.h"
#include "uamp/model/math.h"
#include "uamp/model_io/scene.h"

namespace uamp::sim {
namespace {

using planner::Joint;
using planner::JointType;
using planner::Model;

constexpr double kMinBodyMass = 1e-3;     // [kg] for groups without inertia (pure frames).
// [kg/m³] A link group without <inertial> (imported assets often have none) gets the mass of its
// collision geometry's bounding box filled at this density (wood, fibreboard), not 1 g: a door leaf
// of 1 g against dozens of convex contact pieces spins up to thousands of rad/s when touched.
constexpr double kUnknownDensity = 500.0;
constexpr double kMinBodyInertia = 1e-7;  // [kg·m²]
constexpr int kMaxContactFeedback = 512;
constexpr double kSleepSpeed = 1e-3;  // [m/s] and [rad/s]: a resting scene object falls asleep...
constexpr int kSleepSteps = 50;       // ...after this many steps below it.

// Motor j at 45° + 90° j in the quadcopter's xy plane, drag-torque sign (+1, −1, +1, −1): the geometry of
// control/gimbal.h and platform.h's QuadcopterParameters.
Eigen::Vector3d MotorOffset(const control::QuadcopterParameters& quad, int motor) {
  const double angle = M_PI / 4.0 + M_PI / 2.0 * motor;
  return {quad.motor_arm_length * std::cos(angle), quad.motor_arm_length * std::sin(angle), 0.0};
}
double MotorSpinSign(int motor) { return motor % 2 == 0 ? 1.0 : -1.0; }

void ToOde(const Eigen::Matrix3d& R, dMatrix3 out) {
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) out[4 * i + j] = R(i, j);
    out[4 * i + 3] = 0.0;
  }
}

Eigen::Isometry3d BodyPose(dBodyID body) {
  const dReal* p = dBodyGetPosition(body);
  const dReal* R = dBodyGetRotation(body);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) X.linear()(i, j) = R[4 * i + j];
  }
  X.translation() = Eigen::Vector3d(p[0], p[1], p[2]);
  return X;
}

void SetBodyPose(dBodyID body, const Eigen::Isometry3d& X) {
  dMatrix3 R;
  ToOde(X.linear(), R);
  dBodySetRotation(body, R);
  dBodySetPosition(body, X.translation().x(), X.translation().y(), X.translation().z());
}

Eigen::Vector3d ToEigen(const dReal* v) { return {v[0], v[1], v[2]}; }

// Throws std::invalid_argument for mismatch values outside planner::ModelMismatch's bounds.
void ValidateMismatch(const PhysicsOptions& options) {
  const planner::ModelMismatch& m = options.mismatch;
  auto scale_ok = [](double x) {
    return std::isfinite(x) && x >= planner::kMinMismatchScale && x <= planner::kMaxMismatchScale;
  };
  auto require = [](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument("model mismatch: " + what);
  };
  const std::string range = " must be in [" + std::to_string(planner::kMinMismatchScale) + ", " +
                            std::to_string(planner::kMaxMismatchScale) + "]";
  require(scale_ok(m.mass_scale), "mass_scale" + range);
  require(scale_ok(m.inertia_scale), "inertia_scale" + range);
  require(scale_ok(m.thrust_scale), "thrust_scale" + range);
  require(scale_ok(m.motor_time_constant_scale), "motor_time_constant_scale" + range);
  require(!m.gimbal_rate_scale || scale_ok(*m.gimbal_rate_scale), "gimbal_rate_scale" + range);
  require(std::isfinite(m.drag_torque_scale) && m.drag_torque_scale >= 0.0 &&
              m.drag_torque_scale <= planner::kMaxMismatchScale,
          "drag_torque_scale must be in [0, " + std::to_string(planner::kMaxMismatchScale) + "]");
  require(
      m.com_offset_B.allFinite() && m.com_offset_B.cwiseAbs().maxCoeff() <= planner::kMaxComOffset,
      "each com_offset component must be within +-" + std::to_string(planner::kMaxComOffset) +
          " m");
  if (options.degraded_generator) {
    const planner::DegradedGenerator& d = *options.degraded_generator;
    require(d.index >= 0 && d.index < control::kNumGenerators,
            "the degraded generator's index must be in [0, 3]");
    require(std::isfinite(d.thrust_scale) && d.thrust_scale >= 0.0 && d.thrust_scale <= 1.0,
            "the degraded generator's thrust_scale must be in [0, 1]");
  }
}

}  // namespace

// Who a geom belongs to, for contact filtering.
struct GeomOwner {
  int instance = 0;  // 0: the robot; 1 + k: scene object k.
  int link = -1;     // Link index in the instance's model.
  bool hand = false;
  bool is_static = false;
};

// A group of links joined by fixed joints: one ODE body (or static geoms).
struct Group {
  int root_link = -1;
  dBodyID body = nullptr;  // null: static (or a gimbal ring, which has no body).
  bool ring = false;
  // Body frame (at the centre of mass, the root link's axes) in the root link frame.
  Eigen::Isometry3d X_RootBody = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_W_root_static = Eigen::Isometry3d::Identity();
};

struct ModelInstance {
  std::string name;
  std::shared_ptr<const Model> model;
  std::vector<int> group_of_link;
  std::vector<Eigen::Isometry3d> X_Root_L;  // link in its group root's frame
  std::vector<Group> groups;
  bool movable = false;
  // ODE joints by model joint index (null for fixed joints or joints inside static parts).
  std::vector<dJointID> joints;
  std::vector<bool> joint_is_slider;
  // Geoms of each link with their offset in the body frame (links of bodies only).
  std::vector<std::vector<std::pair<dGeomID, Eigen::Isometry3d>>> link_geoms;
};

struct DampedJoint {
  dJointID joint = nullptr;
  bool slider = false;
  double damping = 0.0;
};

struct GeneratorBody {
  dBodyID rotor = nullptr;
  int rotor_instance_group = -1;
  int rotor_link = -1;
  dJointID gimbal = nullptr;
  double tilt_damping = 0.0, twist_damping = 0.0;
  std::array<double, 4> command{};
  std::array<double, 4> thrust{};
  double wake_factor = 1.0;  // Of the last step: the thrust kept in the others' wakes.
  double inflow_factor = 1.0;  // Of the last step: the wind's axial inflow (wind.h).
  double thrust_factor = 1.0;  // The mismatch: thrust_scale, times the degraded generator's scale.
  // Physical gimbal rate limits [rad/s] (mismatch.gimbal_rate_scale), 0: none.
  double twist_rate_limit = 0.0, tilt_rate_limit = 0.0;
  // In the rotor body's frame (origin at its centre of mass): the thrust axis and each motor's
  // position, fixed at construction (ApplyForces then needs no world transform per motor).
  Eigen::Vector3d z_body = Eigen::Vector3d::UnitZ();
  std::array<Eigen::Vector3d, 4> p_body_motor{};
};

struct PhysicsWorld::Impl {
  PhysicsOptions options;
  std::optional<control::PlatformModel> platform;
  dWorldID world = nullptr;
  dSpaceID space = nullptr;  // holds the three below
  dSpaceID robot_space = nullptr, object_space = nullptr, static_space = nullptr;
  dJointGroupID contacts = nullptr;
  std::vector<std::unique_ptr<GeomOwner>> owners;
  std::vector<dTriMeshDataID> trimesh_data;
  std::vector<std::vector<dReal>> trimesh_vertices;
  std::vector<std::vector<dTriIndex>> trimesh_indices;
  std::vector<ModelInstance> instances;  // [0] robot, then the scene objects
  std::vector<DampedJoint> damped;
  std::array<GeneratorBody, control::kNumGenerators> generators;
  std::vector<dJointID> arm_joints;
  std::vector<bool> arm_slider;
  Eigen::VectorXd arm_torque;
  // The fingers move kinematically: their links are lumped into the gripper body and their geoms slide
  // with the servo's position (5 g fingers as ODE bodies would cost two sliders in every step).
  struct Finger {
    int link = -1;
    double multiplier = 1.0, offset = 0.0;
    Eigen::Vector3d axis_root = Eigen::Vector3d::UnitY();  // in the group root's frame
    double applied = 0.0;
  };
  std::vector<Finger> fingers;
  std::vector<int> finger_of_link;  // robot link -> finger index or -1
  double gripper_q = 0.0;
  double gripper_lower = 0.0, gripper_upper = 0.0, gripper_velocity = 0.05;
  double gripper_target = 0.0;
  bool has_gripper = false;
  int ee_link = -1;
  dBodyID frame_body = nullptr;
  Eigen::Vector3d wind_W = Eigen::Vector3d::Zero();
  std::optional<DownwashModel> downwash_model;  // Set when options.downwash.
  // The wind as a velocity field and the momentum-theory model its inflow uses (v_h): set when
  // options.wind_velocity.
  std::optional<WindField> wind_field;
  std::optional<DownwashModel> inflow_model;
  Eigen::Vector3d wind_velocity_W = Eigen::Vector3d::Zero();  // Of the last step.
  Eigen::Vector3d wind_drag_W = Eigen::Vector3d::Zero();      // Of the last step.
  double yaw_moment_coefficient = 0.0;  // The physics' rotor drag torque per thrust [m].
  std::vector<dBodyID> bodies;
  std::vector<dBodyID> object_bodies;  // The scene objects' bodies (they may sleep).
  std::vector<std::string> body_names;
  std::vector<std::string> object_joint_names;
  std::vector<std::pair<int, int>> object_joints;  // (instance, joint index)
  std::map<std::string, int> instance_by_name;
  // Faults: the grasp's holding force (none: rigid), a slip in the last step, gusts added at run
  // time.
  std::optional<double> grasp_holding_force;
  bool slipped = false;
  std::vector<planner::WindGust> added_gusts;
  // Grasp.
  dJointID grasp_joint = nullptr;
  dJointFeedback grasp_feedback{};
  std::string held_object;
  int exclusion_instance = -1;
  int exclusion_link = -1;
  std::vector<dJointID> seats;  // per instance: its seat joint, or null
  std::vector<int> seated_in;   // per instance: the container instance, or -1
  // Contacts.
  std::vector<dJointFeedback> feedback;
  // Per feedback slot: the robot's geom owner and the other side's.
  std::vector<std::pair<const GeomOwner*, const GeomOwner*>> feedback_owners;
  int feedback_used = 0;
  int last_contact_slot = -1;  // The feedback slot of the largest robot contact, or -1.
  std::vector<dContact> contact_buffer;
  double last_contact_force = 0.0;
  double last_grasp_force = 0.0;
  double lag_up = 0.0, lag_down = 0.0;  // 1 − exp(−h/τ) of the motor lag, rising and falling.
  double time = 0.0;
  bool diverged = false;
  bool checked_once = false;
  std::string divergence;

  ~Impl() {
    const std::lock_guard<std::mutex> lock(OdeMutex());
    if (contacts) dJointGroupDestroy(contacts);
    if (space) dSpaceDestroy(space);
    if (world) dWorldDestroy(world);
    for (dTriMeshDataID d : trimesh_data) dGeomTriMeshDataDestroy(d);
  }

  // --- Building.

  dGeomID MakeGeom(const planner::Geometry& g) {
    switch (g.type) {
      case planner::GeometryType::kBox:
        return dCreateBox(nullptr, g.box_size.x(), g.box_size.y(), g.box_size.z());
      case planner::GeometryType::kCylinder:
        return dCreateCylinder(nullptr, g.radius, g.length);
      case planner::GeometryType::kSphere:
        return dCreateSphere(nullptr, g.radius);
      case planner::GeometryType::kCapsule:
        return dCreateCapsule(nullptr, g.radius, g.length);
      case planner::GeometryType::kMesh: {
        if (!g.mesh || g.mesh->triangles.empty()) return nullptr;
        std::vector<dReal> vertices;
        for (const Eigen::Vector3d& v : g.mesh->vertices) {
          vertices.insert(vertices.end(), {v.x(), v.y(), v.z()});
        }
        std::vector<dTriIndex> indices;
        for (const Eigen::Vector3i& t : g.mesh->triangles) {
          indices.insert(indices.end(), {static_cast<dTriIndex>(t[0]), static_cast<dTriIndex>(t[1]),
                                         static_cast<dTriIndex>(t[2])});
        }
        trimesh_vertices.push_back(std::move(vertices));
        trimesh_indices.push_back(std::move(indices));
        dTriMeshDataID data = dGeomTriMeshDataCreate();
        dGeomTriMeshDataBuildDouble(data, trimesh_vertices.back().data(), 3 * sizeof(dReal),
                                    static_cast<int>(g.mesh->vertices.size()),
                                    trimesh_indices.back().data(),
                                    static_cast<int>(trimesh_indices.back().size()),
                                    3 * sizeof(dTriIndex));
        trimesh_data.push_back(data);
        return dCreateTriMesh(nullptr, data, nullptr, nullptr, nullptr);
      }
    }
    return nullptr;
  }

  // The mass of link group gi of `instance` when none of its links has an inertial: its collision
  // geometry's bounding box (in the group root's frame) filled at kUnknownDensity, a solid box's
  // inertia, at least kMinBodyMass; a 1 cm sphere of kMinBodyMass when it has no collision geometry
  // either (a pure frame).
  static void MassFromCollisionBox(const Model& model, const ModelInstance& instance, int gi,
                                   dMass* total) {
    Eigen::AlignedBox3d box;
    for (int l = 0; l < model.num_links(); ++l) {
      if (instance.group_of_link[l] != gi) continue;
      for (const planner::Shape& shape : model.link(l).collisions) {
        box.extend(planner::TransformedBox(planner::GeometryBox_G(shape.geometry),
                                           instance.X_Root_L[l] * shape.X_LG));
      }
    }
    if (box.isEmpty()) {
      dMassSetSphereTotal(total, kMinBodyMass, 0.01);
      return;
    }
    const Eigen::Vector3d size = box.sizes().cwiseMax(1e-3);
    const double mass = std::max(kMinBodyMass, kUnknownDensity * size.prod());
    dMassSetBoxTotal(total, mass, size.x(), size.y(), size.z());
    const Eigen::Vector3d c = box.center();
    dMassTranslate(total, c.x(), c.y(), c.z());
  }

  // Builds the bodies and geoms of one model placed at configuration q (link poses `data`), and its
  // joints. Static links (static_root: the root's group; all_static: every link) become body-less
  // geoms.
  void BuildInstance(ModelInstance* instance, int instance_index, const Eigen::Isometry3d& X_WR,
                     const Eigen::VectorXd& q_build, bool static_root, bool all_static,
                     const std::vector<int>& ring_links, const std::vector<int>& hand_links,
                     const std::vector<int>& kinematic_joints = {}) {
    const Model& model = *instance->model;
    planner::KinematicsData data = planner::MakeKinematicsData(model);
    // Built at q_build: zero for anything with joints (ODE's joint zero is the configuration at
    // creation), the current configuration for an all-static object.
    planner::CalcForwardKinematics(model, X_WR, q_build, &data);
    const int n = model.num_links();
    instance->group_of_link.assign(n, -1);
    instance->link_geoms.assign(n, {});
    instance->X_Root_L.assign(n, Eigen::Isometry3d::Identity());
    // Group roots: the root link and every child of a non-fixed joint (unless all static).
    std::vector<int> order;  // links parents first
    order.push_back(model.root_link());
    for (int j : model.joint_order()) order.push_back(model.joint(j).child_link);
    for (int l : order) {
      const int pj = model.link(l).parent_joint;
      const bool kinematic =
          pj >= 0 && std::find(kinematic_joints.begin(), kinematic_joints.end(), pj) !=
                         kinematic_joints.end();
      const bool starts_group =
          pj < 0 || (!all_static && model.joint(pj).type != JointType::kFixed && !kinematic);
      if (starts_group) {
        instance->group_of_link[l] = static_cast<int>(instance->groups.size());
        Group g;
        g.root_link = l;
        g.ring = std::find(ring_links.begin(), ring_links.end(), l) != ring_links.end();
        instance->groups.push_back(g);
      } else {
        instance->group_of_link[l] = instance->group_of_link[model.joint(pj).parent_link];
      }
      const Group& g = instance->groups[instance->group_of_link[l]];
      instance->X_Root_L[l] = data.X_WL[g.root_link].inverse() * data.X_WL[l];
    }
    // Bodies.
    for (int gi = 0; gi < static_cast<int>(instance->groups.size()); ++gi) {
      Group& g = instance->groups[gi];
      const bool is_static = all_static || (static_root && g.root_link == model.root_link());
      g.X_W_root_static = data.X_WL[g.root_link];
      if (g.ring) continue;
      if (!is_static) {
        dMass total;
        dMassSetZero(&total);
        for (int l = 0; l < n; ++l) {
          if (instance->group_of_link[l] != gi) continue;
          const planner::Inertial& in = model.link(l).inertial;
          if (in.mass <= 0.0) continue;
          const Eigen::Isometry3d& X = instance->X_Root_L[l];
          // Inertia about the link's centre of mass, in the root's axes, then shifted.
          const Eigen::Matrix3d I = X.linear() * in.I_Cm_L * X.linear().transpose();
          const Eigen::Vector3d c = X * in.p_LCm;
          dMass m;
          dMassSetParameters(&m, in.mass, 0, 0, 0, std::max(I(0, 0), kMinBodyInertia),
                             std::max(I(1, 1), kMinBodyInertia), std::max(I(2, 2), kMinBodyInertia),
                             I(0, 1), I(0, 2), I(1, 2));
          dMassTranslate(&m, c.x(), c.y(), c.z());
          dMassAdd(&total, &m);
        }
        if (total.mass < kMinBodyMass) MassFromCollisionBox(model, *instance, gi, &total);
        const Eigen::Vector3d c(total.c[0], total.c[1], total.c[2]);
        dMassTranslate(&total, -c.x(), -c.y(), -c.z());
        g.X_RootBody = Eigen::Isometry3d::Identity();
        g.X_RootBody.translation() = c;
        if (instance_index == 0) ApplyMassMismatch(g.root_link == model.root_link(), &total, &g);
        g.body = dBodyCreate(world);
        dBodySetMass(g.body, &total);
        if (instance_index > 0) {
          // A scene object at rest sleeps (ODE's auto-disable: below 1 mm/s and 1 mrad/s for 50
          // steps) until an enabled body touches it or a joint ties it to one (a grasp): a resting
          // toy or a closed door then costs no LCP in the step.
          dBodySetAutoDisableFlag(g.body, 1);
          dBodySetAutoDisableLinearThreshold(g.body, kSleepSpeed);
          dBodySetAutoDisableAngularThreshold(g.body, kSleepSpeed);
          dBodySetAutoDisableSteps(g.body, kSleepSteps);
          dBodySetAutoDisableTime(g.body, 0.0);
          dBodySetAutoDisableAverageSamplesCount(g.body, 1);
          object_bodies.push_back(g.body);
        }
        SetBodyPose(g.body, data.X_WL[g.root_link] * g.X_RootBody);
        bodies.push_back(g.body);
        body_names.push_back(instance->name + "/" + model.link(g.root_link).name);
      }
      // Geoms of every link of the group.
      for (int l = 0; l < n; ++l) {
        if (instance->group_of_link[l] != gi) continue;
        for (const planner::Shape& shape : model.link(l).collisions) {
          dGeomID geom = MakeGeom(shape.geometry);
          if (!geom) continue;
          auto owner = std::make_unique<GeomOwner>();
          owner->instance = instance_index;
          owner->link = l;
          owner->hand = std::find(hand_links.begin(), hand_links.end(), l) != hand_links.end();
          owner->is_static = is_static;
          dGeomSetData(geom, owner.get());
          if (instance_index == 0) {
            // The robot never collides with itself.
            dGeomSetCategoryBits(geom, 2u);
            dGeomSetCollideBits(geom, ~2u);
          }
          owners.push_back(std::move(owner));
          dSpaceAdd(instance_index == 0 ? robot_space : (is_static ? static_space : object_space), geom);
          const Eigen::Isometry3d X_RootG = instance->X_Root_L[l] * shape.X_LG;
          if (g.body) {
            dGeomSetBody(geom, g.body);
            const Eigen::Isometry3d X_BodyG = g.X_RootBody.inverse() * X_RootG;
            dMatrix3 R;
            ToOde(X_BodyG.linear(), R);
            dGeomSetOffsetRotation(geom, R);
            dGeomSetOffsetPosition(geom, X_BodyG.translation().x(), X_BodyG.translation().y(),
                                   X_BodyG.translation().z());
            instance->link_geoms[l].emplace_back(geom, X_BodyG);
          } else {
            const Eigen::Isometry3d X_WG = data.X_WL[g.root_link] * X_RootG;
            dMatrix3 R;
            ToOde(X_WG.linear(), R);
            dGeomSetRotation(geom, R);
            dGeomSetPosition(geom, X_WG.translation().x(), X_WG.translation().y(),
                             X_WG.translation().z());
            // Static geoms collide with bodies only.
            dGeomSetCategoryBits(geom, 1u);
            dGeomSetCollideBits(geom, ~1u);
          }
        }
      }
    }
    // Joints (not for rings: the generators' universal joints are made by the caller).
    instance->joints.assign(model.num_joints(), nullptr);
    instance->joint_is_slider.assign(model.num_joints(), false);
    if (all_static) return;
    for (int j = 0; j < model.num_joints(); ++j) {
      const Joint& joint = model.joint(j);
      if (joint.type == JointType::kFixed) continue;
      if (std::find(kinematic_joints.begin(), kinematic_joints.end(), j) != kinematic_joints.end()) continue;
      const Group& child = instance->groups[instance->group_of_link[joint.child_link]];
      const Group& parent = instance->groups[instance->group_of_link[joint.parent_link]];
      if (child.ring || parent.ring) continue;
      const Eigen::Isometry3d X_WJ = data.X_WL[joint.parent_link] * joint.X_PJ;
      const Eigen::Vector3d axis_W = X_WJ.linear() * joint.axis_J;
      dJointID id = nullptr;
      if (joint.type == JointType::kPrismatic) {
        id = dJointCreateSlider(world, nullptr);
        dJointAttach(id, child.body, parent.body);
        dJointSetSliderAxis(id, axis_W.x(), axis_W.y(), axis_W.z());
        instance->joint_is_slider[j] = true;
      } else {
        id = dJointCreateHinge(world, nullptr);
        dJointAttach(id, child.body, parent.body);
        dJointSetHingeAnchor(id, X_WJ.translation().x(), X_WJ.translation().y(),
                             X_WJ.translation().z());
        dJointSetHingeAxis(id, axis_W.x(), axis_W.y(), axis_W.z());
      }
      instance->joints[j] = id;
    }
  }

  // The robot body's mass properties against the nominal (planner::ModelMismatch): the mass (its
  // inertia alike), the inertia about its centre of mass, and for the frame (root) body the shift
  // of its centre of mass that moves the vehicle's by com_offset_B. `mass` is about the body's
  // origin.
  void ApplyMassMismatch(bool frame, dMass* mass, Group* group) const {
    const planner::ModelMismatch& m = options.mismatch;
    if (m.mass_scale != 1.0) dMassAdjust(mass, mass->mass * m.mass_scale);
    if (m.inertia_scale != 1.0) {
      for (int k = 0; k < 12; ++k) mass->I[k] *= m.inertia_scale;
    }
    if (frame && m.com_offset_B.squaredNorm() > 0.0) {
      // The vehicle's centre of mass moves by δ when the frame body's (mass m_f of the vehicle's
      // M) moves by δ M / m_f; its inertia about its own centre of mass is kept.
      const double vehicle_mass = platform->mass() * m.mass_scale;
      group->X_RootBody.translation() += m.com_offset_B * (vehicle_mass / mass->mass);
    }
  }

  void SetLimits(dJointID id, bool slider, const planner::JointLimits& limits) {
    const double span = limits.upper - limits.lower;
    if (!std::isfinite(limits.lower) || !std::isfinite(limits.upper)) return;
    if (!slider && (span >= 2.0 * M_PI - 1e-9 || limits.lower < -M_PI || limits.upper > M_PI)) return;
    if (slider) {
      dJointSetSliderParam(id, dParamLoStop, limits.lower);
      dJointSetSliderParam(id, dParamHiStop, limits.upper);
    } else {
      dJointSetHingeParam(id, dParamLoStop, limits.lower);
      dJointSetHingeParam(id, dParamHiStop, limits.upper);
    }
  }

  void SetFriction(dJointID id, bool slider, double friction) {
    if (friction <= 0.0) return;
    SetFrictionBound(id, slider, friction);
  }

  // The joint motor with zero target velocity and `friction` as its force bound (0: none).
  static void SetFrictionBound(dJointID id, bool slider, double friction) {
    if (slider) {
      dJointSetSliderParam(id, dParamVel, 0.0);
      dJointSetSliderParam(id, dParamFMax, friction);
    } else {
      dJointSetHingeParam(id, dParamVel, 0.0);
      dJointSetHingeParam(id, dParamFMax, friction);
    }
  }

  // Places the bodies of an instance at configuration q (velocities zero).
  void PlaceInstance(const ModelInstance& instance, const Eigen::Isometry3d& X_WR,
                     const Eigen::VectorXd& q) {
    planner::KinematicsData data = planner::MakeKinematicsData(*instance.model);
    planner::CalcForwardKinematics(*instance.model, X_WR, q, &data);
    for (const Group& g : instance.groups) {
      if (!g.body) continue;
      SetBodyPose(g.body, data.X_WL[g.root_link] * g.X_RootBody);
      dBodySetLinearVel(g.body, 0, 0, 0);
      dBodySetAngularVel(g.body, 0, 0, 0);
    }
  }

  Eigen::Isometry3d LinkPose(const ModelInstance& instance, int link) const {
    const Group& g = instance.groups[instance.group_of_link[link]];
    if (!g.body) return g.X_W_root_static * instance.X_Root_L[link];
    Eigen::Isometry3d X_W_root = BodyPose(g.body) * g.X_RootBody.inverse();
    if (&instance == &instances[0] && finger_of_link[link] >= 0) {
      const Finger& f = fingers[finger_of_link[link]];
      X_W_root.translate(f.axis_root * (f.multiplier * gripper_q + f.offset));
    }
    return X_W_root * instance.X_Root_L[link];
  }

  // Moves the finger geoms to the servo's position.
  void PlaceFingers() {
    for (Finger& f : fingers) {
      const double d = f.multiplier * gripper_q + f.offset;
      if (std::abs(d - f.applied) < 1e-12) continue;
      f.applied = d;
      for (const auto& [geom, X_BodyG] : instances[0].link_geoms[f.link]) {
        const Eigen::Vector3d p = X_BodyG.translation() + f.axis_root * d;
        dGeomSetOffsetPosition(geom, p.x(), p.y(), p.z());
      }
    }
  }

  dBodyID LinkBody(const ModelInstance& instance, int link) const {
    return instance.groups[instance.group_of_link[link]].body;
  }

  double JointValue(const ModelInstance& instance, int j) const {
    dJointID id = instance.joints[j];
    if (!id) return 0.0;
    return instance.joint_is_slider[j] ? dJointGetSliderPosition(id) : dJointGetHingeAngle(id);
  }

  // --- Stepping.

  static void NearCallback(void* data, dGeomID a, dGeomID b) {
    static_cast<Impl*>(data)->Collide(a, b);
  }

  void Collide(dGeomID a, dGeomID b) {
    const auto* oa = static_cast<const GeomOwner*>(dGeomGetData(a));
    const auto* ob = static_cast<const GeomOwner*>(dGeomGetData(b));
    if (oa->instance == ob->instance) return;  // never within the robot or within one object
    if (oa->is_static && ob->is_static) return;
    dBodyID ba = dGeomGetBody(a);
    dBodyID bb = dGeomGetBody(b);
    // Two sleeping bodies (or one on something static) stay as they are: no contact is needed to
    // hold them (ODE does not integrate a disabled body). An awake body that touches a sleeping one
    // gets its contact, which wakes it.
    if ((!ba || !dBodyIsEnabled(ba)) && (!bb || !dBodyIsEnabled(bb))) return;
    if (ba && bb && dAreConnectedExcluding(ba, bb, dJointTypeContact)) return;
    if (exclusion_instance >= 0) {
      if ((oa->hand && ob->instance == exclusion_instance && ob->link == exclusion_link) ||
          (ob->hand && oa->instance == exclusion_instance && oa->link == exclusion_link)) {
        return;
      }
    }
    if (seated_in[oa->instance] == ob->instance || seated_in[ob->instance] == oa->instance) return;
    const int max = options.max_contacts_per_pair;
    const int count = dCollide(a, b, max, &contact_buffer[0].geom, sizeof(dContact));
    const bool robot = oa->instance == 0 || ob->instance == 0;
    for (int k = 0; k < count; ++k) {
      dContact& c = contact_buffer[k];
      c.surface.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM;
      c.surface.mu = options.friction;
      c.surface.soft_erp = options.contact_erp;
      c.surface.soft_cfm = options.contact_cfm;
      dJointID joint = dJointCreateContact(world, contacts, &c);
      dJointAttach(joint, ba, bb);
      if (robot && feedback_used < kMaxContactFeedback) {
        feedback_owners[feedback_used] =
            oa->instance == 0 ? std::make_pair(oa, ob) : std::make_pair(ob, oa);
        dJointSetFeedback(joint, &feedback[feedback_used++]);
      }
    }
  }

  // Every geom of `geoms` whose bounding box meets the overall box of `others`, against the geoms
  // of `others`. ODE's dSpaceCollide2 of two spaces tests every geom of one against every geom of the
  // other (15 robot geoms × 12 static ones in the cabinet scene, most far apart): one box test per
  // geom against the robot's overall box first leaves only the few near the robot.
  void CollideWithBoxOf(dSpaceID geoms, dSpaceID others) {
    dReal box[6];
    dGeomGetAABB(reinterpret_cast<dGeomID>(others), box);  // [min x, max x, min y, max y, min z, max z]
    const int n = dSpaceGetNumGeoms(geoms);
    for (int i = 0; i < n; ++i) {
      dGeomID g = dSpaceGetGeom(geoms, i);
      dReal b[6];
      dGeomGetAABB(g, b);
      if (b[0] > box[1] || b[1] < box[0] || b[2] > box[3] || b[3] < box[2] || b[4] > box[5] ||
          b[5] < box[4]) {
        continue;
      }
      dSpaceCollide2(g, reinterpret_cast<dGeomID>(others), this, &Impl::NearCallback);
    }
  }

  // True when every body's state is finite and within the runaway bounds: the check after every
  // step, on squared norms (a NaN or an infinity fails every comparison), without building a message.
  bool StateWithinBounds() const {
    const double max_d2 = options.max_distance * options.max_distance;
    const double max_v2 = options.max_speed * options.max_speed;
    const double max_w2 = options.max_angular_speed * options.max_angular_speed;
    for (dBodyID body : bodies) {
      const dReal* p_W = dBodyGetPosition(body);
      const dReal* v = dBodyGetLinearVel(body);
      const dReal* w = dBodyGetAngularVel(body);
      const dReal* q = dBodyGetQuaternion(body);
      const double p[3] = {p_W[0] - options.runaway_centre_W.x(), p_W[1] - options.runaway_centre_W.y(),
                           p_W[2] - options.runaway_centre_W.z()};
      const double p2 = p[0] * p[0] + p[1] * p[1] + p[2] * p[2];
      const double v2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
      const double w2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
      const double q2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
      if (!(p2 <= max_d2 && v2 <= max_v2 && w2 <= max_w2 && std::isfinite(q2))) return false;
    }
    return true;
  }

  // Non-finite or runaway state: the reason, or empty.
  std::string CheckState() const {
    for (std::size_t b = 0; b < bodies.size(); ++b) {
      dBodyID body = bodies[b];
      const std::string& name = body_names[b];
      const Eigen::Vector3d p = ToEigen(dBodyGetPosition(body)) - options.runaway_centre_W;
      const Eigen::Vector3d v = ToEigen(dBodyGetLinearVel(body));
      const Eigen::Vector3d w = ToEigen(dBodyGetAngularVel(body));
      const dReal* quat = dBodyGetQuaternion(body);
      const bool finite = p.allFinite() && v.allFinite() && w.allFinite() &&
                          std::isfinite(quat[0]) && std::isfinite(quat[1]) &&
                          std::isfinite(quat[2]) && std::isfinite(quat[3]);
      if (!finite) return "the state of '" + name + "' is not finite";
      if (p.norm() > options.max_distance) {
        return "'" + name + "' is " + std::to_string(p.norm()) + " m from the scene's centre";
      }
      if (v.norm() > options.max_speed) {
        return "'" + name + "' moves at " + std::to_string(v.norm()) + " m/s";
      }
      if (w.norm() > options.max_angular_speed) {
        return "'" + name + "' spins at " + std::to_string(w.norm()) + " rad/s";
      }
    }
    return "";
  }

  // The generators as wake sources (rotor centre, thrust axis in W, lagged thrust), the factor of
  // each one's thrust in the others' wakes, and the wakes' force on the frame.
  void ApplyDownwash() {
    std::array<WakeSource, control::kNumGenerators> sources;
    for (std::size_t i = 0; i < generators.size(); ++i) {
      const GeneratorBody& g = generators[i];
      dVector3 axis;
      dBodyVectorToWorld(g.rotor, g.z_body.x(), g.z_body.y(), g.z_body.z(), axis);
      sources[i].p_W = ToEigen(dBodyGetPosition(g.rotor));
      sources[i].thrust_axis_W = ToEigen(axis).normalized();
      sources[i].thrust = g.thrust[0] + g.thrust[1] + g.thrust[2] + g.thrust[3];
    }
    for (std::size_t i = 0; i < generators.size(); ++i) {
      generators[i].wake_factor = downwash_model->ThrustFactor(sources, i);
    }
    if (frame_body) {
      const double area = M_PI * options.frame_drag_radius * options.frame_drag_radius;
      const Eigen::Vector3d f_W = downwash_model->BodyForce(
          sources, ToEigen(dBodyGetPosition(frame_body)), area, sources.size());
      if (f_W.squaredNorm() > 0.0) dBodyAddForce(frame_body, f_W.x(), f_W.y(), f_W.z());
    }
  }

  // The wind's velocity now, its drag on the frame and the quadcopters, and each rotor's inflow
  // factor (wind.h).
  void ApplyWind() {
    wind_velocity_W = wind_field->Velocity();
    for (const planner::WindGust& gust : added_gusts) {
      wind_velocity_W += WindField::GustVelocity(gust, time);
    }
    const double rho = inflow_model->parameters().air_density;
    const WindDragParameters& drag = options.wind_drag;
    auto add_drag = [&](dBodyID body, double area) {
      const Eigen::Vector3d v_rel = wind_velocity_W - ToEigen(dBodyGetLinearVel(body));
      const Eigen::Vector3d f = 0.5 * rho * drag.drag_coefficient * area * v_rel.norm() * v_rel;
      dBodyAddForce(body, f.x(), f.y(), f.z());
      wind_drag_W += f;
      return v_rel;
    };
    wind_drag_W.setZero();
    if (frame_body) add_drag(frame_body, drag.frame_area);
    for (GeneratorBody& g : generators) {
      const Eigen::Vector3d v_rel = add_drag(g.rotor, drag.quadcopter_area);
      dVector3 axis;
      dBodyVectorToWorld(g.rotor, g.z_body.x(), g.z_body.y(), g.z_body.z(), axis);
      const double inflow = -v_rel.dot(ToEigen(axis));
      const double thrust = g.thrust[0] + g.thrust[1] + g.thrust[2] + g.thrust[3];
      g.inflow_factor = AxialInflowThrustFactor(inflow_model->HoverInducedVelocity(thrust), inflow,
                                                drag.max_inflow_gain);
    }
  }

  // A gimbal turning faster than its physical limit is held at it (a joint motor at the limit's
  // speed with a large force bound, on only while the limit binds).
  void LimitGimbalRates(const GeneratorBody& g) const {
    constexpr double kMaxLimitTorque = 100.0;  // [N·m]: far above anything the rotor can make
    const double twist_rate = dJointGetUniversalAngle1Rate(g.gimbal);
    const double tilt_rate = dJointGetUniversalAngle2Rate(g.gimbal);
    const bool twist_binds = std::abs(twist_rate) > g.twist_rate_limit;
    const bool tilt_binds = std::abs(tilt_rate) > g.tilt_rate_limit;
    dJointSetUniversalParam(g.gimbal, dParamVel, std::copysign(g.twist_rate_limit, twist_rate));
    dJointSetUniversalParam(g.gimbal, dParamFMax, twist_binds ? kMaxLimitTorque : 0.0);
    dJointSetUniversalParam(g.gimbal, dParamVel2, std::copysign(g.tilt_rate_limit, tilt_rate));
    dJointSetUniversalParam(g.gimbal, dParamFMax2, tilt_binds ? kMaxLimitTorque : 0.0);
  }

  void ApplyForces() {
    const double h = options.step_s;
    for (GeneratorBody& g : generators) {
      for (int m = 0; m < 4; ++m) {
        const double target = g.command[m];
        g.thrust[m] += (target - g.thrust[m]) * (target > g.thrust[m] ? lag_up : lag_down);
      }
    }
    if (downwash_model) ApplyDownwash();
    if (wind_field) ApplyWind();
    for (GeneratorBody& g : generators) {
      // Every motor's thrust along the rotor's z axis at the motor, its drag torque about z: summed
      // in the rotor body's frame, about its centre of mass. In a wake every motor's inflow is the
      // same, so its thrust and drag torque scale alike.
      double total = 0.0;
      Eigen::Vector3d torque = Eigen::Vector3d::Zero();
      for (int m = 0; m < 4; ++m) {
        const double thrust = g.wake_factor * g.inflow_factor * g.thrust_factor * g.thrust[m];
        total += thrust;
        torque += thrust * (g.p_body_motor[m].cross(g.z_body) +
                            MotorSpinSign(m) * yaw_moment_coefficient * g.z_body);
      }
      const Eigen::Vector3d f = total * g.z_body;
      dBodyAddRelForce(g.rotor, f.x(), f.y(), f.z());
      dBodyAddRelTorque(g.rotor, torque.x(), torque.y(), torque.z());
      if (g.tilt_damping > 0.0 || g.twist_damping > 0.0) {
        dJointAddUniversalTorques(g.gimbal, -g.twist_damping * dJointGetUniversalAngle1Rate(g.gimbal),
                                  -g.tilt_damping * dJointGetUniversalAngle2Rate(g.gimbal));
      }
      if (g.twist_rate_limit > 0.0) LimitGimbalRates(g);
    }
    for (int k = 0; k < static_cast<int>(arm_joints.size()); ++k) {
      if (arm_slider[k]) {
        dJointAddSliderForce(arm_joints[k], arm_torque[k]);
      } else {
        dJointAddHingeTorque(arm_joints[k], arm_torque[k]);
      }
    }
    for (const DampedJoint& d : damped) {
      if (d.slider) {
        dJointAddSliderForce(d.joint, -d.damping * dJointGetSliderPositionRate(d.joint));
      } else {
        dJointAddHingeTorque(d.joint, -d.damping * dJointGetHingeAngleRate(d.joint));
      }
    }
    // The gripper servo: velocity towards the target, bounded by the joint's speed.
    if (has_gripper) {
      const double velocity = std::clamp(options.gripper_gain * (gripper_target - gripper_q),
                                         -gripper_velocity, gripper_velocity);
      gripper_q = std::clamp(gripper_q + velocity * h, gripper_lower, gripper_upper);
      PlaceFingers();
    }
    if (frame_body && wind_W.squaredNorm() > 0.0) {
      dBodyAddForce(frame_body, wind_W.x(), wind_W.y(), wind_W.z());
    }
  }

  bool Step() {
    if (diverged) return false;
    // The state is checked after every step and every input is checked when it is set, so only the
    // first step needs a check before it.
    std::string problem = checked_once ? std::string() : CheckState();
    checked_once = true;
    if (!problem.empty()) {
      diverged = true;
      divergence = problem + " at t = " + std::to_string(time) + " s";
      return false;
    }
    ApplyForces();
    feedback_used = 0;
    try {
      const std::lock_guard<std::mutex> lock(OdeMutex());
      dJointGroupEmpty(contacts);
      CollideWithBoxOf(static_space, robot_space);
      CollideWithBoxOf(object_space, robot_space);
      // Objects against the scene and each other only while one of them is awake.
      if (std::any_of(object_bodies.begin(), object_bodies.end(),
                      [](dBodyID b) { return dBodyIsEnabled(b) != 0; })) {
        dSpaceCollide2(reinterpret_cast<dGeomID>(object_space),
                       reinterpret_cast<dGeomID>(static_space), this, &Impl::NearCallback);
        dSpaceCollide(object_space, this, &Impl::NearCallback);
      }
      dWorldStep(world, options.step_s);
    } catch (const OdeError& e) {
      diverged = true;
      divergence = std::string(e.what()) + " at t = " + std::to_string(time) + " s";
      return false;
    }
    time += options.step_s;
    if (wind_field) wind_field->Advance();
    last_contact_force = 0.0;
    last_contact_slot = -1;
    for (int k = 0; k < feedback_used; ++k) {
      const double f = ToEigen(feedback[k].f1).norm();
      if (f > last_contact_force) {
        last_contact_force = f;
        last_contact_slot = k;
      }
    }
    last_grasp_force = grasp_joint ? ToEigen(grasp_feedback.f1).norm() : 0.0;
    slipped = false;
    if (grasp_joint && grasp_holding_force && last_grasp_force > *grasp_holding_force) {
      // The grasp cannot carry the load: the object slips out of the hand.
      dJointDestroy(grasp_joint);
      grasp_joint = nullptr;
      held_object.clear();
      slipped = true;
    }
    if (!StateWithinBounds()) problem = CheckState();
    if (!problem.empty()) {
      diverged = true;
      divergence = problem + " at t = " + std::to_string(time) + " s";
      return false;
    }
    return true;
  }
};

PhysicsWorld::PhysicsWorld(const planner::Task& task, const PhysicsOptions& options)
    : PhysicsWorld(planner::InstantiateScene(task), options) {}

PhysicsWorld::PhysicsWorld(const planner::SceneInstance& scene, const PhysicsOptions& options)
    : impl_(std::make_unique<Impl>()) {
  if (!(options.step_s > 0.0) || !(options.motor_time_constant_up_s > 0.0) ||
      !(options.motor_time_constant_down_s > 0.0) || !(options.friction >= 0.0) ||
      options.max_contacts_per_pair < 1 || !options.wind_W.allFinite()) {
    throw std::invalid_argument("physics options out of range (step, motor time constants > 0, "
                                "friction >= 0, contacts >= 1, finite wind)");
  }
  EnsureOdeForThisThread();
  const std::lock_guard<std::mutex> lock(OdeMutex());
  Impl& s = *impl_;
  s.options = options;
  s.wind_W = options.wind_W;
  if (options.downwash) {
    if (!(options.frame_drag_radius >= 0.0) || !std::isfinite(options.frame_drag_radius)) {
      throw std::invalid_argument("the frame's drag radius must be finite and >= 0");
    }
    s.downwash_model.emplace(options.downwash_parameters);  // throws for bad parameters
  }
  ValidateMismatch(options);
  if (options.wind_velocity) {
    s.wind_field.emplace(*options.wind_velocity, options.step_s);  // throws for bad values
    s.inflow_model.emplace(options.downwash_parameters);
  }
  const double tau_scale = options.mismatch.motor_time_constant_scale;
  s.lag_up = 1.0 - std::exp(-options.step_s / (options.motor_time_constant_up_s * tau_scale));
  s.lag_down = 1.0 - std::exp(-options.step_s / (options.motor_time_constant_down_s * tau_scale));
  const planner::ChainRobot& chain_robot = scene.robot;
  const std::shared_ptr<const Model>& robot_model = chain_robot.model;
  const Eigen::Isometry3d& X_WB_start = scene.start.X_W_base;
  control::PlatformOptions platform_options;
  if (!chain_robot.arm_joints.empty()) platform_options.arm_joints = chain_robot.arm_joints;
  s.platform = control::PlatformModel::FromModel(*robot_model, platform_options);
  const Model& robot = *robot_model;
  s.yaw_moment_coefficient =
      s.platform->quadcopter().yaw_moment_coefficient * options.mismatch.drag_torque_scale;

  s.world = dWorldCreate();
  dWorldSetGravity(s.world, 0, 0, -options.gravity);
  dWorldSetERP(s.world, 0.2);
  dWorldSetCFM(s.world, 1e-9);
  s.space = dSimpleSpaceCreate(nullptr);
  s.robot_space = dSimpleSpaceCreate(s.space);
  s.object_space = dSimpleSpaceCreate(s.space);
  s.static_space = dHashSpaceCreate(s.space);
  s.contacts = dJointGroupCreate(0);
  s.feedback.resize(kMaxContactFeedback);
  s.feedback_owners.resize(kMaxContactFeedback);
  s.contact_buffer.resize(options.max_contacts_per_pair);

  // --- Robot.
  std::vector<int> rings;
  for (const control::Generator& g : s.platform->generators()) {
    rings.push_back(robot.joint(g.tilt_joint).child_link);
  }
  std::vector<int> hand;
  {
    int top = -1;
    if (!chain_robot.arm_joints.empty()) {
      top = robot.joint(*robot.FindJoint(chain_robot.arm_joints.back())).child_link;
    } else if (!chain_robot.gripper_joint.empty()) {
      top = robot.joint(*robot.FindJoint(chain_robot.gripper_joint)).parent_link;
    }
    for (int l = 0; l < robot.num_links() && top >= 0; ++l) {
      if (robot.IsAncestorOrSelf(top, l)) hand.push_back(l);
    }
  }
  // The gripper joint and its mimics move kinematically (see Impl::Finger).
  int gripper_index = -1;
  if (!chain_robot.gripper_joint.empty()) {
    if (auto g = robot.FindJoint(chain_robot.gripper_joint)) gripper_index = *g;
  }
  std::vector<int> kinematic;
  for (int j = 0; j < robot.num_joints() && gripper_index >= 0; ++j) {
    const Joint& joint = robot.joint(j);
    const bool is_gripper =
        j == gripper_index || (joint.mimic && joint.mimic->source_joint == gripper_index);
    if (is_gripper && joint.type == JointType::kPrismatic) kinematic.push_back(j);
  }
  ModelInstance robot_instance;
  robot_instance.name = "robot";
  robot_instance.model = robot_model;
  robot_instance.movable = true;
  s.instances.push_back(std::move(robot_instance));
  s.BuildInstance(&s.instances[0], 0, X_WB_start, Eigen::VectorXd::Zero(robot.num_positions()),
                  false, false, rings, hand, kinematic);
  ModelInstance& ri = s.instances[0];
  s.frame_body = ri.groups[ri.group_of_link[robot.root_link()]].body;
  {
    planner::KinematicsData data = planner::MakeKinematicsData(robot);
    planner::CalcForwardKinematics(robot, X_WB_start, Eigen::VectorXd::Zero(robot.num_positions()),
                                   &data);
    for (int i = 0; i < control::kNumGenerators; ++i) {
      const control::Generator& g = s.platform->generator(i);
      const Joint& tilt = robot.joint(g.tilt_joint);
      const Joint& twist = robot.joint(g.twist_joint);
      GeneratorBody& gb = s.generators[i];
      gb.rotor_link = twist.child_link;
      gb.rotor = s.LinkBody(ri, twist.child_link);
      {
        const Group& rg = ri.groups[ri.group_of_link[gb.rotor_link]];
        const Eigen::Isometry3d X_Body_rotor = rg.X_RootBody.inverse() * ri.X_Root_L[gb.rotor_link];
        gb.z_body = X_Body_rotor.linear().col(2);
        for (int m = 0; m < 4; ++m) {
          gb.p_body_motor[m] = X_Body_rotor * MotorOffset(s.platform->quadcopter(), m);
        }
      }
      dBodyID parent = s.LinkBody(ri, tilt.parent_link);
      const Eigen::Isometry3d X_W_tilt = data.X_WL[tilt.parent_link] * tilt.X_PJ;
      const Eigen::Isometry3d X_W_twist = data.X_WL[twist.parent_link] * twist.X_PJ;
      const Eigen::Vector3d tilt_axis = X_W_tilt.linear() * tilt.axis_J;
      const Eigen::Vector3d twist_axis = X_W_twist.linear() * twist.axis_J;
      gb.gimbal = dJointCreateUniversal(s.world, nullptr);
      // Body 1 = the quadcopter, so angle 1 = β (twist, fixed in the quadcopter) and angle 2 = α.
      dJointAttach(gb.gimbal, gb.rotor, parent);
      dJointSetUniversalAnchor(gb.gimbal, X_W_tilt.translation().x(), X_W_tilt.translation().y(),
                               X_W_tilt.translation().z());
      dJointSetUniversalAxis1(gb.gimbal, twist_axis.x(), twist_axis.y(), twist_axis.z());
      dJointSetUniversalAxis2(gb.gimbal, tilt_axis.x(), tilt_axis.y(), tilt_axis.z());
      gb.tilt_damping = tilt.damping;
      gb.twist_damping = twist.damping;
      gb.thrust_factor = options.mismatch.thrust_scale;
      if (options.degraded_generator && options.degraded_generator->index == i) {
        gb.thrust_factor *= options.degraded_generator->thrust_scale;
      }
      if (options.mismatch.gimbal_rate_scale) {
        gb.twist_rate_limit = g.twist.rate * *options.mismatch.gimbal_rate_scale;
        gb.tilt_rate_limit = g.tilt.rate * *options.mismatch.gimbal_rate_scale;
      }
    }
  }
  for (int k = 0; k < s.platform->num_arm_joints(); ++k) {
    const int j = s.platform->arm_joint_indices()[k];
    if (!ri.joints[j]) throw std::invalid_argument("arm joint '" + robot.joint(j).name + "' is not simulated");
    s.arm_joints.push_back(ri.joints[j]);
    s.arm_slider.push_back(ri.joint_is_slider[j]);
    s.SetLimits(ri.joints[j], ri.joint_is_slider[j], robot.joint(j).limits);
    if (robot.joint(j).damping > 0.0) {
      s.damped.push_back({ri.joints[j], ri.joint_is_slider[j], robot.joint(j).damping});
    }
  }
  s.arm_torque = Eigen::VectorXd::Zero(s.platform->num_arm_joints());
  s.finger_of_link.assign(robot.num_links(), -1);
  for (int j : kinematic) {
    const Joint& joint = robot.joint(j);
    Impl::Finger f;
    f.link = joint.child_link;
    f.multiplier = joint.mimic ? joint.mimic->multiplier : 1.0;
    f.offset = joint.mimic ? joint.mimic->offset : 0.0;
    f.axis_root = ri.X_Root_L[joint.parent_link].linear() * joint.X_PJ.linear() * joint.axis_J;
    s.finger_of_link[f.link] = static_cast<int>(s.fingers.size());
    s.fingers.push_back(f);
    if (j == gripper_index) {
      s.has_gripper = true;
      s.gripper_lower = joint.limits.lower;
      s.gripper_upper = joint.limits.upper;
      if (joint.limits.velocity > 0.0) s.gripper_velocity = joint.limits.velocity;
    }
  }
  if (auto ee = robot.FindLink(chain_robot.end_effector_link)) s.ee_link = *ee;
  // The start configuration.
  const Eigen::VectorXd& q_robot = scene.start.robot_q;
  if (s.has_gripper) {
    s.gripper_target = q_robot[robot.joint(gripper_index).q_index];
    s.gripper_q = s.gripper_target;
    s.PlaceFingers();
  }
  s.PlaceInstance(ri, X_WB_start, q_robot);

  // --- Scene objects.
  // At the start every object's parent is the world: X_P_root is X_WO.
  for (const planner::ObjectState& object : scene.start.objects) {
    ModelInstance instance;
    instance.name = object.name;
    instance.model = object.model;
    instance.movable = object.movable;
    const Model& model = *instance.model;
    const Eigen::VectorXd& q = object.q;
    const int index = static_cast<int>(s.instances.size());
    s.instance_by_name[object.name] = index;
    s.instances.push_back(std::move(instance));
    ModelInstance& inst = s.instances.back();
    const bool articulated = model.num_positions() > 0;
    // A fixed object is static; one with joints keeps them (it can still be operated: its root is
    // static like every articulated object's).
    const bool all_static = !object.movable && !articulated;
    s.BuildInstance(&inst, index, object.X_P_root,
                    all_static ? q : Eigen::VectorXd::Zero(model.num_positions()), articulated,
                    all_static, {}, {});
    if (!all_static) {
      for (int j = 0; j < model.num_joints(); ++j) {
        if (!inst.joints[j]) continue;
        const Joint& joint = model.joint(j);
        s.SetLimits(inst.joints[j], inst.joint_is_slider[j], joint.limits);
        s.SetFriction(inst.joints[j], inst.joint_is_slider[j], joint.friction);
        if (joint.damping > 0.0) s.damped.push_back({inst.joints[j], inst.joint_is_slider[j], joint.damping});
        if (!joint.mimic) {
          s.object_joint_names.push_back(object.name + "/" + joint.name);
          s.object_joints.push_back({index, j});
        }
      }
      s.PlaceInstance(inst, object.X_P_root, q);
    }
  }
  s.seated_in.assign(s.instances.size(), -1);
  s.seats.assign(s.instances.size(), nullptr);
}

PhysicsWorld::~PhysicsWorld() = default;

const control::PlatformModel& PhysicsWorld::platform() const { return *impl_->platform; }
const PhysicsOptions& PhysicsWorld::options() const { return impl_->options; }

void PhysicsWorld::SetMotorCommands(int generator, const std::array<double, 4>& thrust) {
  GeneratorBody& g = impl_->generators.at(generator);
  const double max = impl_->platform->quadcopter().motor_max_thrust;
  for (int m = 0; m < 4; ++m) {
    if (!std::isfinite(thrust[m])) {
      impl_->diverged = true;
      impl_->divergence = "a non-finite motor command at t = " + std::to_string(impl_->time) + " s";
      return;
    }
    g.command[m] = std::clamp(thrust[m], 0.0, max);
  }
}

void PhysicsWorld::SetMotorThrusts(int generator, const std::array<double, 4>& thrust) {
  SetMotorCommands(generator, thrust);
  impl_->generators.at(generator).thrust = impl_->generators.at(generator).command;
}

void PhysicsWorld::SetArmTorques(const Eigen::Ref<const Eigen::VectorXd>& tau) {
  if (tau.size() != impl_->arm_torque.size()) {
    throw std::invalid_argument("SetArmTorques: " + std::to_string(tau.size()) + " torques for " +
                                std::to_string(impl_->arm_torque.size()) + " arm joints");
  }
  if (!tau.allFinite()) {
    impl_->diverged = true;
    impl_->divergence = "a non-finite arm torque at t = " + std::to_string(impl_->time) + " s";
    return;
  }
  impl_->arm_torque = tau;
}

void PhysicsWorld::SetGripperTarget(double q) {
  if (!std::isfinite(q)) return;
  impl_->gripper_target = std::clamp(q, impl_->gripper_lower, impl_->gripper_upper);
}

void PhysicsWorld::SetWind(const Eigen::Vector3d& wind_W) {
  if (wind_W.allFinite()) impl_->wind_W = wind_W;
}

bool PhysicsWorld::Step() { return impl_->Step(); }
bool PhysicsWorld::diverged() const { return impl_->diverged; }
const std::string& PhysicsWorld::divergence() const { return impl_->divergence; }
double PhysicsWorld::time_s() const { return impl_->time; }

Eigen::Isometry3d PhysicsWorld::BasePose() const {
  return impl_->LinkPose(impl_->instances[0], impl_->instances[0].model->root_link());
}

Eigen::Vector3d PhysicsWorld::BaseVelocity() const {
  const Eigen::Vector3d p = BasePose().translation();
  dVector3 v;
  dBodyGetPointVel(impl_->frame_body, p.x(), p.y(), p.z(), v);
  return ToEigen(v);
}

Eigen::Vector3d PhysicsWorld::BaseAngularVelocity() const {
  // The frame body has the root link's axes.
  const Eigen::Vector3d w_W = ToEigen(dBodyGetAngularVel(impl_->frame_body));
  return BasePose().linear().transpose() * w_W;
}

GimbalState PhysicsWorld::Gimbal(int generator) const {
  const GeneratorBody& g = impl_->generators.at(generator);
  GimbalState state;
  dJointGetUniversalAngles(g.gimbal, &state.beta, &state.alpha);  // One relative-pose evaluation.
  state.beta_rate = dJointGetUniversalAngle1Rate(g.gimbal);
  state.alpha_rate = dJointGetUniversalAngle2Rate(g.gimbal);
  return state;
}

void PhysicsWorld::ArmState(Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> v) const {
  for (int k = 0; k < static_cast<int>(impl_->arm_joints.size()); ++k) {
    dJointID id = impl_->arm_joints[k];
    if (impl_->arm_slider[k]) {
      q[k] = dJointGetSliderPosition(id);
      v[k] = dJointGetSliderPositionRate(id);
    } else {
      q[k] = dJointGetHingeAngle(id);
      v[k] = dJointGetHingeAngleRate(id);
    }
  }
}

double PhysicsWorld::GripperPosition() const { return impl_->gripper_q; }

std::array<double, 4> PhysicsWorld::MotorThrusts(int generator) const {
  return impl_->generators.at(generator).thrust;
}

double PhysicsWorld::GeneratorThrust(int generator) const {
  const GeneratorBody& g = impl_->generators.at(generator);
  return g.wake_factor * g.inflow_factor * g.thrust_factor *
         (g.thrust[0] + g.thrust[1] + g.thrust[2] + g.thrust[3]);
}

double PhysicsWorld::GeneratorInflowFactor(int generator) const {
  return impl_->generators.at(generator).inflow_factor;
}

Eigen::Vector3d PhysicsWorld::WindVelocity() const { return impl_->wind_velocity_W; }
Eigen::Vector3d PhysicsWorld::WindDragForce() const { return impl_->wind_drag_W; }

double PhysicsWorld::GeneratorWakeFactor(int generator) const {
  return impl_->generators.at(generator).wake_factor;
}

Eigen::Isometry3d PhysicsWorld::RobotLinkPose(const std::string& link) const {
  const ModelInstance& ri = impl_->instances[0];
  const auto l = ri.model->FindLink(link);
  if (!l) throw std::invalid_argument("the robot has no link '" + link + "'");
  if (ri.groups[ri.group_of_link[*l]].ring) {
    throw std::invalid_argument("link '" + link + "' is a gimbal ring, not simulated as a body");
  }
  return impl_->LinkPose(ri, *l);
}

const std::vector<std::string>& PhysicsWorld::object_joint_names() const {
  return impl_->object_joint_names;
}

void PhysicsWorld::ObjectJointValues(Eigen::Ref<Eigen::VectorXd> values) const {
  for (std::size_t k = 0; k < impl_->object_joints.size(); ++k) {
    const auto& [instance, joint] = impl_->object_joints[k];
    values[static_cast<int>(k)] = impl_->JointValue(impl_->instances[instance], joint);
  }
}

std::optional<double> PhysicsWorld::ObjectJoint(const std::string& object_joint) const {
  for (std::size_t k = 0; k < impl_->object_joints.size(); ++k) {
    if (impl_->object_joint_names[k] == object_joint) {
      const auto& [instance, joint] = impl_->object_joints[k];
      return impl_->JointValue(impl_->instances[instance], joint);
    }
  }
  return std::nullopt;
}

Eigen::Isometry3d PhysicsWorld::ObjectLinkPose(const std::string& object,
                                               const std::string& link) const {
  const auto it = impl_->instance_by_name.find(object);
  if (it == impl_->instance_by_name.end()) {
    throw std::invalid_argument("the scene has no object '" + object + "'");
  }
  const ModelInstance& instance = impl_->instances[it->second];
  int l = instance.model->root_link();
  if (!link.empty()) {
    const auto found = instance.model->FindLink(link);
    if (!found) throw std::invalid_argument("object '" + object + "' has no link '" + link + "'");
    l = *found;
  }
  return impl_->LinkPose(instance, l);
}

Eigen::Isometry3d PhysicsWorld::GraspFrame(const std::string& object, const std::string& link) const {
  const auto it = impl_->instance_by_name.find(object);
  if (it == impl_->instance_by_name.end()) {
    throw std::invalid_argument("the scene has no object '" + object + "'");
  }
  const Model& model = *impl_->instances[it->second].model;
  const auto l = model.FindLink(link);
  if (!l) throw std::invalid_argument("object '" + object + "' has no link '" + link + "'");
  if (const auto grasp = model.FindLink(link + "_grasp")) {
    const Joint& j = model.joint(model.link(*grasp).parent_joint);
    if (j.parent_link == *l && j.type == JointType::kFixed) return planner::JointTransform(j, 0.0);
  }
  return Eigen::Isometry3d::Identity();
}

GraspOutcome PhysicsWorld::Grasp(const std::string& object, const std::string& link,
                                 const Eigen::Isometry3d& X_LE, double position_tolerance,
                                 double orientation_tolerance) {
  Impl& s = *impl_;
  if (s.grasp_joint) {
    throw std::invalid_argument("cannot grasp '" + object + "': '" + s.held_object + "' is held");
  }
  const auto it = s.instance_by_name.find(object);
  if (it == s.instance_by_name.end()) {
    throw std::invalid_argument("the scene has no object '" + object + "'");
  }
  const ModelInstance& instance = s.instances[it->second];
  const auto l = instance.model->FindLink(link);
  if (!l) throw std::invalid_argument("object '" + object + "' has no link '" + link + "'");
  if (s.ee_link < 0) throw std::invalid_argument("the robot has no end-effector link");
  const Eigen::Isometry3d X_WE = s.LinkPose(s.instances[0], s.ee_link);
  const Eigen::Isometry3d X_W_target = s.LinkPose(instance, *l) * X_LE;
  GraspOutcome outcome;
  outcome.position_error_m = (X_WE.translation() - X_W_target.translation()).norm();
  outcome.orientation_error_rad =
      Eigen::AngleAxisd(X_WE.linear().transpose() * X_W_target.linear()).angle();
  if (outcome.position_error_m > position_tolerance ||
      outcome.orientation_error_rad > orientation_tolerance) {
    outcome.message = "the end effector is " + std::to_string(outcome.position_error_m * 1000.0) +
                      " mm and " + std::to_string(outcome.orientation_error_rad) +
                      " rad from the grasp frame of '" + object + "/" + link + "' (tolerance " +
                      std::to_string(position_tolerance * 1000.0) + " mm, " +
                      std::to_string(orientation_tolerance) + " rad)";
    return outcome;
  }
  dBodyID ee_body = s.LinkBody(s.instances[0], s.ee_link);
  dBodyID object_body = s.LinkBody(instance, *l);
  s.grasp_joint = dJointCreateFixed(s.world, nullptr);
  dJointAttach(s.grasp_joint, ee_body, object_body);
  dJointSetFixed(s.grasp_joint);
  dJointSetFeedback(s.grasp_joint, &s.grasp_feedback);
  s.held_object = object;
  s.exclusion_instance = it->second;
  s.exclusion_link = *l;
  // A seated object that is picked again leaves its seat.
  if (s.seats[it->second]) {
    dJointDestroy(s.seats[it->second]);
    s.seats[it->second] = nullptr;
  }
  s.seated_in[it->second] = -1;
  outcome.grasped = true;
  return outcome;
}

void PhysicsWorld::Release() {
  Impl& s = *impl_;
  if (!s.grasp_joint) return;
  dJointDestroy(s.grasp_joint);
  s.grasp_joint = nullptr;
  s.held_object.clear();
  s.last_grasp_force = 0.0;
}

void PhysicsWorld::Seat(const std::string& object, const std::string& container,
                        const std::string& container_link) {
  Impl& s = *impl_;
  const auto it = s.instance_by_name.find(object);
  const auto ct = s.instance_by_name.find(container);
  if (it == s.instance_by_name.end() || ct == s.instance_by_name.end()) {
    throw std::invalid_argument("Seat: unknown object '" + object + "' or '" + container + "'");
  }
  const ModelInstance& c = s.instances[ct->second];
  int l = c.model->root_link();
  if (!container_link.empty()) {
    const auto found = c.model->FindLink(container_link);
    if (!found) throw std::invalid_argument("object '" + container + "' has no link '" + container_link + "'");
    l = *found;
  }
  const ModelInstance& o = s.instances[it->second];
  dBodyID body = s.LinkBody(o, o.model->root_link());
  if (!body) return;
  if (s.seats[it->second]) dJointDestroy(s.seats[it->second]);
  dJointID joint = dJointCreateFixed(s.world, nullptr);
  dJointAttach(joint, body, s.LinkBody(c, l));
  dJointSetFixed(joint);
  s.seats[it->second] = joint;
  s.seated_in[it->second] = ct->second;
}

namespace {

// The instance index of "<object>/<joint>" and the joint's model index, or throws.
std::pair<int, int> FindObjectJoint(const std::vector<std::string>& names,
                                    const std::vector<std::pair<int, int>>& joints,
                                    const std::string& object_joint) {
  for (std::size_t k = 0; k < names.size(); ++k) {
    if (names[k] == object_joint) return joints[k];
  }
  throw std::invalid_argument("the scene has no object joint '" + object_joint + "'");
}

}  // namespace

void PhysicsWorld::SetObjectPose(const std::string& object, const Eigen::Isometry3d& X_WO) {
  Impl& s = *impl_;
  const auto it = s.instance_by_name.find(object);
  if (it == s.instance_by_name.end()) {
    throw std::invalid_argument("the scene has no object '" + object + "'");
  }
  const ModelInstance& instance = s.instances[it->second];
  if (!instance.movable || instance.model->num_positions() > 0) {
    throw std::invalid_argument("'" + object + "' is not a free movable object");
  }
  if (s.held_object == object) throw std::invalid_argument("'" + object + "' is held");
  if (s.seats[it->second]) {
    dJointDestroy(s.seats[it->second]);
    s.seats[it->second] = nullptr;
    s.seated_in[it->second] = -1;
  }
  s.PlaceInstance(instance, X_WO, Eigen::VectorXd::Zero(0));
  for (const Group& g : instance.groups) {
    if (g.body) dBodyEnable(g.body);
  }
}

void PhysicsWorld::SetObjectJoint(const std::string& object_joint, double value) {
  Impl& s = *impl_;
  const auto [index, joint] = FindObjectJoint(s.object_joint_names, s.object_joints, object_joint);
  const ModelInstance& instance = s.instances[index];
  if (s.held_object == instance.name) {
    throw std::invalid_argument("'" + instance.name + "' is held");
  }
  const Model& model = *instance.model;
  Eigen::VectorXd q = Eigen::VectorXd::Zero(model.num_positions());
  for (int j = 0; j < model.num_joints(); ++j) {
    if (instance.joints[j] && !model.joint(j).mimic)
      q[model.joint(j).q_index] = s.JointValue(instance, j);
  }
  q[model.joint(joint).q_index] = value;
  const Group& root = instance.groups[instance.group_of_link[model.root_link()]];
  const Eigen::Isometry3d X_WR =
      root.body ? Eigen::Isometry3d(BodyPose(root.body) * root.X_RootBody.inverse())
                : root.X_W_root_static;
  s.PlaceInstance(instance, X_WR, q);
  for (const Group& g : instance.groups) {
    if (g.body) dBodyEnable(g.body);
  }
}

void PhysicsWorld::ScaleObjectJointFriction(const std::string& object_joint, double friction_scale,
                                            double damping_scale) {
  Impl& s = *impl_;
  if (!(friction_scale >= 0.0) || !(damping_scale >= 0.0) || !std::isfinite(friction_scale) ||
      !std::isfinite(damping_scale)) {
    throw std::invalid_argument("joint friction and damping scales must be finite and >= 0");
  }
  const auto [index, joint] = FindObjectJoint(s.object_joint_names, s.object_joints, object_joint);
  const ModelInstance& instance = s.instances[index];
  const Joint& model_joint = instance.model->joint(joint);
  dJointID id = instance.joints[joint];
  const bool slider = instance.joint_is_slider[joint];
  Impl::SetFrictionBound(id, slider, model_joint.friction * friction_scale);
  const double damping = model_joint.damping * damping_scale;
  bool found = false;
  for (DampedJoint& d : s.damped) {
    if (d.joint == id) {
      d.damping = damping;
      found = true;
    }
  }
  if (!found && damping > 0.0) s.damped.push_back({id, slider, damping});
  for (const Group& g : instance.groups) {
    if (g.body) dBodyEnable(g.body);
  }
}

void PhysicsWorld::ScaleObjectMass(const std::string& object, double scale) {
  Impl& s = *impl_;
  if (!(scale > 0.0) || !std::isfinite(scale)) {
    throw std::invalid_argument("a mass scale must be finite and > 0");
  }
  const auto it = s.instance_by_name.find(object);
  if (it == s.instance_by_name.end()) {
    throw std::invalid_argument("the scene has no object '" + object + "'");
  }
  for (const Group& g : s.instances[it->second].groups) {
    if (!g.body) continue;
    dMass mass;
    dBodyGetMass(g.body, &mass);
    dMassAdjust(&mass, mass.mass * scale);  // inertia scales with the mass
    dBodySetMass(g.body, &mass);
    dBodyEnable(g.body);
  }
}

void PhysicsWorld::SetGraspHoldingForce(std::optional<double> newtons) {
  impl_->grasp_holding_force = newtons;
}

bool PhysicsWorld::slipped() const { return impl_->slipped; }

void PhysicsWorld::AddWindGust(const planner::WindGust& gust) {
  Impl& s = *impl_;
  if (!s.wind_field) {
    s.wind_field.emplace(planner::WindVelocity{}, s.options.step_s);
    s.inflow_model.emplace(s.options.downwash_parameters);
  }
  s.added_gusts.push_back(gust);
}

bool PhysicsWorld::holding() const { return impl_->grasp_joint != nullptr; }
const std::string& PhysicsWorld::held_object() const { return impl_->held_object; }

void PhysicsWorld::SetHandContactExclusion(const std::string& object, const std::string& link) {
  Impl& s = *impl_;
  if (object.empty()) {
    s.exclusion_instance = -1;
    s.exclusion_link = -1;
    return;
  }
  const auto it = s.instance_by_name.find(object);
  if (it == s.instance_by_name.end()) throw std::invalid_argument("the scene has no object '" + object + "'");
  const auto l = s.instances[it->second].model->FindLink(link);
  if (!l) throw std::invalid_argument("object '" + object + "' has no link '" + link + "'");
  s.exclusion_instance = it->second;
  s.exclusion_link = *l;
}

double PhysicsWorld::last_robot_contact_force() const { return impl_->last_contact_force; }

std::string PhysicsWorld::last_robot_contact_pair() const {
  const Impl& s = *impl_;
  if (s.last_contact_slot < 0) return "";
  const auto& [robot, other] = s.feedback_owners[s.last_contact_slot];
  const ModelInstance& o = s.instances[other->instance];
  std::string text = s.instances[0].model->link(robot->link).name + " on " + o.name;
  if (o.model->num_links() > 1) text += "/" + o.model->link(other->link).name;
  return text;
}
double PhysicsWorld::last_grasp_force() const { return impl_->last_grasp_force; }

}  // namespace uamp::sim
