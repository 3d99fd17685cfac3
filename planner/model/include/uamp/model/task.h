#pragma once

/// @file
/// A manipulation task as the planner executes it: the robot, its start state, the scene, the
/// sequence of steps and the planner and simulation options. These are the domain types of the task
/// document
/// (`uamp.task/1`, proto/README.md); proto/ parses and validates the JSON into them, so a Task that
/// reaches the planner has every default applied, every path resolved to an existing file and every
/// name checked.
///
/// Frames: W is the world (z up); B the robot's base (body) frame; E the end-effector frame; O an
/// object's root link frame; L a link of an object. Units: SI and radians.
///
/// Every default lives in this header, as the default member initialisers below and the k*
/// constants.

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "uamp/model/mesh_asset.h"
#include "uamp/model/model.h"

namespace uamp::planner {

// ---------------------------------------------------------------------------------------------------------
// Names the planner accepts. The task document, the server's `server.info` and the CLI read these
// lists.

/// OMPL geometric planners the sampling stage can use; the first is the default.
inline constexpr std::array<std::string_view, 9> kSamplerNames = {
    "RRTConnect", "RRT", "RRTstar", "BITstar", "PRM", "LazyPRM", "KPIECE1", "BKPIECE1", "EST"};
inline constexpr std::string_view kDefaultSampler = kSamplerNames[0];

/// Trajectory optimisers (NLopt algorithms); the first is the default. "none" turns the
/// optimisation stage off: the sampled path, time-parameterised, is the result.
inline constexpr std::array<std::string_view, 4> kOptimizerNames = {"AUGLAG", "SLSQP", "CCSAQ",
                                                                    "none"};
inline constexpr std::string_view kDefaultOptimizer = kOptimizerNames[0];

/// Planning modes: "vkc" plans base, arm and object as one virtual kinematic chain (the seed
/// paper's method); "decoupled" is the baseline that moves the base first, then the arm.
inline constexpr std::array<std::string_view, 2> kPlanningModeNames = {"vkc", "decoupled"};
/// The control allocation methods a simulation may use (uamp/control/allocation.h).
inline constexpr std::array<std::string_view, 3> kAllocationMethodNames = {
    "pseudo_inverse", "nullspace", "downwash_aware"};

/// Robots built into uamp, by name, and the bundled URDF each one loads.
struct BuiltinRobot {
  std::string_view name;
  std::string_view urdf_uri;
};
inline constexpr std::array<BuiltinRobot, 1> kBuiltinRobots = {
    BuiltinRobot{"uam", "package://uamp/models/uam.urdf"}};

inline bool IsSamplerName(std::string_view name) {
  for (const std::string_view s : kSamplerNames) {
    if (s == name) return true;
  }
  return false;
}
inline bool IsOptimizerName(std::string_view name) {
  for (const std::string_view s : kOptimizerNames) {
    if (s == name) return true;
  }
  return false;
}

// ---------------------------------------------------------------------------------------------------------
// Defaults of the task document (uamp.task/1).

inline constexpr double kDefaultPositionTolerance = 0.01;     ///< [m] pose goals.
inline constexpr double kDefaultOrientationTolerance = 0.02;  ///< [rad] pose goals.
inline constexpr double kDefaultJointTolerance = 0.02;        ///< [rad or m] joint goals.
inline constexpr double kDefaultRetreat = 0.05;               ///< [m] back-off after a release.

/// Bounds that keep one request from asking for unbounded work.
inline constexpr int kMaxWaypoints = 1000;           ///< Per step.
inline constexpr double kMinPhysicsStep = 1e-5;      ///< [s]
inline constexpr double kMaxPhysicsStep = 0.01;      ///< [s]
inline constexpr double kMaxDurationMargin = 600.0;  ///< [s]
inline constexpr double kMaxSamplingTime = 3600.0;   ///< [s] per step.
inline constexpr double kMaxTimeLimit = 86400.0;     ///< [s] for the whole task.
/// Bounds that keep numbers where the planner's and the simulator's arithmetic stays meaningful
/// (a 1e300 s budget overflows a clock; a 1e300 m box is no obstacle anyone means).
inline constexpr double kMaxSafetyDistance = 1.0;        ///< [m]
inline constexpr double kMaxCostWeight = 1e6;            ///< velocity and acceleration weights.
inline constexpr double kMaxDelay = 1.0;                 ///< [s] simulated sensing delay.
inline constexpr double kMaxWind = 100.0;                ///< [N] each world-frame component.
inline constexpr double kMaxWindSpeed = 50.0;            ///< [m/s] each wind velocity component.
inline constexpr double kMaxGustTime = 86400.0;          ///< [s] a gust's start and duration.
inline constexpr double kMaxTurbulenceLength = 10000.0;  ///< [m] Dryden length scales.
inline constexpr double kMinMismatchScale = 0.1;         ///< mass, inertia, thrust scales.
inline constexpr double kMaxMismatchScale = 10.0;
inline constexpr double kMaxComOffset = 0.1;  ///< [m] each component.
inline constexpr double kMaxNoiseScale = 100.0;
/// The platform's thrust generators (control::kNumGenerators): a degraded generator's index < this.
inline constexpr int kNumThrustGenerators = 4;
inline constexpr double kMaxObjectSize = 100.0;  ///< [m] box extents, radii, lengths.
inline constexpr double kMaxMeshScale = 1000.0;  ///< each component.
/// [m] The largest |coordinate| of a workspace box (planner.workspace): ±100 km, where double
/// arithmetic still resolves a micrometre.
inline constexpr double kMaxWorkspaceCoordinate = 1e5;
/// [m] How far beyond the scene's extent, the start and the goals the derived workspace reaches
/// (TaskWorkspace, workspace.h): room to fly around every object with the arm stretched out.
inline constexpr double kWorkspaceMargin = 5.0;

/// Tolerance of a pose goal: the goal is reached when the position error is at most `position` and
/// the rotation angle between the reached and the target orientation is at most `orientation`.
struct PoseTolerance {
  double position = kDefaultPositionTolerance;        ///< [m], > 0.
  double orientation = kDefaultOrientationTolerance;  ///< [rad], > 0.
};

// ---------------------------------------------------------------------------------------------------------
// Robot, start state and scene.

/// The robot model. `urdf_path` is always set (a built-in robot resolves to its bundled URDF). The
/// end-effector link, the gripper joint and the arm joints are those the model declares with its
/// `<uamp end_effector=... gripper_joint=... arm_joints=.../>` element, unless the document
/// overrides the first two. Together with `model` they make a ChainRobot (vkc.h).
struct RobotSpec {
  std::string builtin_name;  ///< "uam" for a built-in robot; empty for a user URDF.
  std::string urdf_path;     ///< Absolute path of the robot's URDF.
  std::string
      end_effector;  ///< End-effector link (a link of `model`); never empty in a valid Task.
  std::string
      gripper_joint;  ///< Gripper joint (non-fixed, non-mimic); empty if the robot has none.
  std::vector<std::string> arm_joints;  ///< The model's declared arm joints, base to tip.
  /// The imported model (finalized).
  std::shared_ptr<const Model> model;
};

/// The robot's state before the first step.
struct StartState {
  Eigen::Isometry3d X_WB =
      Eigen::Isometry3d::Identity();  ///< Floating base pose (default: identity).
  /// Joint values [rad or m] by joint name; every joint not named takes the model's home value
  /// (Model::HomePositions). Only non-fixed, non-mimic joints; values within the joint's limits.
  std::map<std::string, double> joints;
};

enum class ObjectKind { kUrdf, kBox, kCylinder, kSphere, kMesh };

/// Returns "urdf", "box", "cylinder", "sphere" or "mesh".
inline const char* ObjectKindName(ObjectKind kind) {
  switch (kind) {
    case ObjectKind::kUrdf:
      return "urdf";
    case ObjectKind::kBox:
      return "box";
    case ObjectKind::kCylinder:
      return "cylinder";
    case ObjectKind::kSphere:
      return "sphere";
    case ObjectKind::kMesh:
      return "mesh";
  }
  return "unknown";
}

/// A link of a scene object that other objects can be put inside (a shelf, a drawer, a socket), as
/// a task with goals knows it (goal_planner.h). Every field but `link` may be left to its default,
/// derived from the object's model: see ContainerSpec's fields.
struct ContainerSpec {
  std::string link;  ///< A link of the object.
  /// The joint that closes it ("door_hinge"); empty: the object's only non-fixed, non-mimic joint
  /// if it has exactly one, else none (always reachable).
  std::string joint;
  /// The link grasped to move `joint`; empty: the first link moved by the joint whose name contains
  /// "handle", else the joint's child link.
  std::string handle;
  /// X_LE of the handle's grasp (as PickStep::X_LE); unset: the declared grasp frame.
  std::optional<Eigen::Isometry3d> X_HE;
  /// [rad or m] the joint value at which it is closed; unset: the joint's lower limit.
  std::optional<double> closed;
  /// [rad or m] the value from which on (away from `closed`) it counts as open, and the first
  /// opening value tried; unset: it counts as open from half-way between `closed` and the far
  /// limit.
  std::optional<double> open;
  int capacity = 0;  ///< Objects it holds at once, >= 0; 0: unlimited.
  /// [m] height above the link's top surface (its collision geometry's bounding box, in the link
  /// frame) within which an object counts as inside.
  double height = 0.3;
};

/// One object of the scene. A primitive or mesh object is a single rigid link whose name is the
/// object's name and whose frame is the object frame O (a cylinder's axis is O's z axis, a
/// primitive is centred on O's origin). A URDF object's frame O is its root link's frame.
struct SceneObject {
  std::string name;  ///< Unique in the scene, non-empty, no '/'.
  ObjectKind kind = ObjectKind::kBox;
  std::string urdf_path;                                 ///< kUrdf: absolute path of the URDF.
  Eigen::Vector3d box_size = Eigen::Vector3d::Zero();    ///< kBox: full extents [m], each > 0.
  double radius = 0.0;                                   ///< kCylinder, kSphere [m], > 0.
  double length = 0.0;                                   ///< kCylinder [m], > 0, along O's z.
  std::string mesh_path;                                 ///< kMesh: absolute path of the mesh file.
  Eigen::Vector3d mesh_scale = Eigen::Vector3d::Ones();  ///< kMesh: per-axis scale, each > 0.
  /// kMesh: the loaded mesh (scale applied, convex pieces computed; mesh.h); null for other kinds.
  std::shared_ptr<const MeshAsset> mesh;
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();  ///< Root pose in the world.
  /// kUrdf: initial joint values by name; joints not named start at the model's home value.
  std::map<std::string, double> joints;
  /// Can the robot pick it? URDF objects default to true (unless "fixed": true), primitives and
  /// meshes to false (unless "movable": true).
  bool movable = false;
  /// kUrdf: the imported model (finalized); null for primitives and meshes.
  std::shared_ptr<const Model> model;
  /// Links declared as containers (ContainerSpec; the task's goals use them). Empty for most.
  std::vector<ContainerSpec> containers;
};

// ---------------------------------------------------------------------------------------------------------
// Steps. Each starts from the state the previous one ended in (robot, object poses and joints, what
// is held).

/// Free motion to a base pose, an end-effector pose, or both at once (the arm must reach X_WE from
/// the base at X_WB). At least one is set.
struct GotoStep {
  std::optional<Eigen::Isometry3d> X_WB;  ///< Base goal.
  std::optional<Eigen::Isometry3d> X_WE;  ///< End-effector goal.
  PoseTolerance tolerance;
};

/// Approach, reach the grasp pose, close the gripper, attach `link` of `object` to the end
/// effector. Nothing may be held before it.
struct PickStep {
  std::string object;
  /// The link grasped; the document's default (the object's root link; for a primitive, the
  /// object's name) is already applied.
  std::string link;
  /// X_LE: the end-effector pose relative to `link`. Unset: the declared grasp frame, i.e. the
  /// frame of the link `<link>_grasp` if the object has one fixed to `link`, else `link`'s own
  /// frame.
  std::optional<Eigen::Isometry3d> X_LE;
};

/// Move the held free object so that its root reaches X_WO, then (by default) release it there.
struct PlaceStep {
  std::string object;  ///< Must be the held object.
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  PoseTolerance tolerance;
  /// The new parent after release ("object/link"); unset: the world. Only with release == true.
  std::optional<std::string> into_object;
  std::optional<std::string> into_link;  ///< Set iff into_object is; the default is its root link.
  bool release = true;                   ///< false: the object stays held after the step.
  bool straight = false;  ///< true: the last segment moves the object along a straight line.
};

/// Operate an articulated object through the inverted chain: the object's base stays fixed while
/// `joint` reaches `to`; the grasp is kept. The object must be held through a link that `joint`
/// moves.
struct MoveJointStep {
  std::string object;
  std::string
      joint;  ///< A non-fixed, non-mimic joint between the object's root and the grasped link.
  double to = 0.0;                            ///< [rad or m], within the joint's limits.
  double tolerance = kDefaultJointTolerance;  ///< [rad or m], > 0.
};

/// Open the gripper, detach, back off by `retreat` along the approach direction (E's −z). Something
/// must be held.
struct ReleaseStep {
  double retreat = kDefaultRetreat;  ///< [m], >= 0.
};

using Step = std::variant<GotoStep, PickStep, PlaceStep, MoveJointStep, ReleaseStep>;

/// Returns the document's action name of a step: "goto", "pick", "place", "move_joint" or
/// "release".
inline const char* StepActionName(const Step& step) {
  static constexpr const char* kNames[] = {"goto", "pick", "place", "move_joint", "release"};
  return kNames[step.index()];
}

// ---------------------------------------------------------------------------------------------------------
// Goals: an alternative to steps. The task states facts; the goal planner (goal_planner.h) finds
// the steps. Object and link names are checked by the task parser.

/// One fact of the goal conjunction.
struct GoalFact {
  enum class Kind { kInside, kOn, kJoint, kHeld, kAt };
  Kind kind = Kind::kInside;
  std::string object;  ///< kInside, kOn, kHeld: the free object; kJoint: the articulated object.
  /// kInside: the container "object/link"; kOn: the supporting object (its root link).
  std::string target_object;
  std::string target_link;  ///< kInside, kOn: never empty in a valid Task.
  std::string joint;        ///< kJoint: a non-fixed, non-mimic joint of `object`.
  double value = 0.0;       ///< kJoint [rad or m], within the joint's limits.
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();  ///< kAt: the base pose.
};

/// Where a free object goes when the goal puts it inside or on something: a pose, or a region of
/// positions of its root (world-frame box) sampled by the goal planner; unset both: sampled on the
/// target's top surface.
struct PlaceHint {
  std::string object;
  std::optional<Eigen::Isometry3d> X_WO;
  std::optional<Eigen::Vector3d> region_min_W;  ///< Set iff region_max_W is; componentwise <=.
  std::optional<Eigen::Vector3d> region_max_W;
  PoseTolerance tolerance;
  bool straight = false;  ///< As PlaceStep::straight.
};

inline constexpr std::array<std::string_view, 2> kSymbolicSearchNames = {"greedy", "breadth_first"};
inline constexpr int kMaxGoalAttempts = 100;

// ---------------------------------------------------------------------------------------------------------
// Options.

/// An axis-aligned box of the world [m]: where the vehicle's base frame may go (planner.workspace).
struct WorkspaceBox {
  Eigen::Vector3d min_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d max_W = Eigen::Vector3d::Zero();
  /// Whether p_W lies in the box (faces included).
  bool Contains(const Eigen::Vector3d& p_W) const {
    return (p_W.array() >= min_W.array()).all() && (p_W.array() <= max_W.array()).all();
  }
};

struct PlannerOptions {
  std::uint32_t seed = 0;                              ///< Same seed + same input = same result.
  std::string sampler = std::string(kDefaultSampler);  ///< One of kSamplerNames.
  /// Budget of one sampling attempt (OMPL seed path) in seconds of the reference machine, > 0:
  /// counted in work (SamplingWork, sampling.h), so that the plan does not depend on the
  /// machine's speed or load; the wall clock only caps it (SamplingWallCap: a timeout).
  double sampling_time_s = 2.0;
  std::string optimizer = std::string(kDefaultOptimizer);  ///< One of kOptimizerNames.
  int waypoints = 30;                                      ///< Per step, in [2, kMaxWaypoints].
  double time_limit_s = 120.0;       ///< Wall-clock cap [s] of the whole task (> 0): a timeout.
  double safety_distance = 0.005;    ///< [m] clearance kept from obstacles, >= 0.
  double velocity_weight = 5.0;      ///< Weight of Σ‖x_{t+1} − x_t‖², >= 0.
  double acceleration_weight = 5.0;  ///< Weight of Σ‖x_{t+1} − 2x_t + x_{t−1}‖², >= 0.
  std::string mode = "vkc";          ///< One of kPlanningModeNames.
  /// Goal tasks: the symbolic search (one of kSymbolicSearchNames) and how many symbolic plans
  /// (with their place poses and opening values) may be motion-planned before giving up, in [1,
  /// kMaxGoalAttempts].
  std::string symbolic_search = "greedy";
  int goal_attempts = 8;
  /// The box the base frame stays in (the translation bounds of the virtual base). Unset: derived
  /// from the scene (TaskWorkspace, workspace.h). When set it contains the start, every object's
  /// origin and every goal position (the task parser checks), min_W < max_W on every axis.
  std::optional<WorkspaceBox> workspace;
};

/// A 1-cosine gust (`simulation.wind_velocity.gust`): the wind velocity gains
///   v_g(t) = (A / 2) (1 − cos(2π (t − t₀) / d)) · n̂   for t₀ ≤ t ≤ t₀ + d, zero otherwise,
/// peaking at A when t = t₀ + d/2 (the "1-cosine" discrete gust of aircraft loads, up and back).
struct WindGust {
  double start_s = 0.0;        ///< t₀ [s], in [0, kMaxGustTime].
  double duration_s = 1.0;     ///< d [s], in (0, kMaxGustTime].
  double amplitude_m_s = 0.0;  ///< A [m/s], in [0, kMaxWindSpeed].
  /// n̂: world axes, normalised when parsed (a zero vector is an error).
  Eigen::Vector3d direction_W = Eigen::Vector3d::UnitX();
};

/// Dryden turbulence (`simulation.wind_velocity.turbulence`), MIL-F-8785C's continuous forms
/// (uamp/sim/wind.h), frozen turbulence swept past the vehicle at `airspeed_m_s`.
/// Components u, v, w: u along the mean wind's horizontal direction (world x when it has none),
/// w along world z, v = w × u.
struct WindTurbulence {
  /// σ_u, σ_v, σ_w [m/s], each in [0, kMaxWindSpeed].
  Eigen::Vector3d sigma_m_s = Eigen::Vector3d::Zero();
  /// L_u, L_v, L_w [m], each in (0, kMaxTurbulenceLength]. Default: MIL-F-8785C's low-altitude
  /// scales at its lowest altitude, h = 10 ft (L_u = L_v = h / (0.177 + 0.000823 h)^1.2, L_w = h).
  Eigen::Vector3d length_scale_m = Eigen::Vector3d(23.0, 23.0, 3.05);
  /// V [m/s] in (0, kMaxWindSpeed]; 0 (the default): the mean wind's speed, at least 1 m/s.
  double airspeed_m_s = 0.0;
  std::uint32_t seed = 0;  ///< Seed of the turbulence's white noise (not the sensors').
};

/// The wind as a velocity field (`simulation.wind_velocity`), uniform over the vehicle: the mean, a
/// gust and turbulence, summed. It acts through drag on the robot's bodies and through each rotor's
/// inflow (uamp/sim/wind.h has the model and its parameters).
struct WindVelocity {
  /// [m/s], each component within ±kMaxWindSpeed.
  Eigen::Vector3d mean_W = Eigen::Vector3d::Zero();
  std::optional<WindGust> gust;
  std::optional<WindTurbulence> turbulence;
};

/// The physics' vehicle against the controller's model (`simulation.mismatch`): the controller
/// keeps its nominal model; only the simulated vehicle changes. 1 (0 offset) everywhere: none.
struct ModelMismatch {
  /// Every robot body's mass (frame, quadcopters, arm links), with its inertia scaled alike.
  double mass_scale = 1.0;  ///< In [kMinMismatchScale, kMaxMismatchScale].
  /// Every robot body's rotational inertia about its own centre of mass, on top of mass_scale.
  double inertia_scale = 1.0;  ///< In [kMinMismatchScale, kMaxMismatchScale].
  /// [m] Shift of the vehicle's centre of mass, B axes (made by moving the frame body's centre of
  /// mass by com_offset · m_vehicle / m_frame); each component within ±kMaxComOffset.
  Eigen::Vector3d com_offset_B = Eigen::Vector3d::Zero();
  /// Every motor's thrust coefficient (its maximum too), in [kMinMismatchScale, kMaxMismatchScale].
  double thrust_scale = 1.0;
  double drag_torque_scale = 1.0;  ///< Rotor drag torque per thrust, in [0, kMaxMismatchScale].
  /// Both motor time constants (rising, falling), in [kMinMismatchScale, kMaxMismatchScale].
  double motor_time_constant_scale = 1.0;
  /// When set: the gimbals physically turn at most this times the rate limit the controller
  /// assumes (control::AngleLimits::rate), enforced at the physics step (a rate may pass the limit
  /// by one step's change before it is pulled back); unset (the default): no physical rate limit.
  std::optional<double> gimbal_rate_scale;  ///< In [kMinMismatchScale, kMaxMismatchScale].
  bool operator==(const ModelMismatch&) const = default;
};

/// One generator that makes less thrust than commanded (`simulation.degraded_generator`).
struct DegradedGenerator {
  int index = 0;              ///< 0..3 (gen1..gen4, the time series' T_1..T_4).
  double thrust_scale = 1.0;  ///< Its motors' thrust factor, in [0, 1].
};

/// What a fault (`simulation.faults`) does to the simulated world (sim/README.md, "Faults"). It
/// acts on the physics only, between two physics steps; the plan and the controllers do not know of
/// it.
enum class FaultType {
  kObjectPoseOffset,  ///< A free object's root moved by `translation_m` (world axes) and turned by
                      ///< `yaw_rad` about the world z axis through its root, at rest afterwards.
  kObjectJointValue,  ///< An articulated object's joint set to `value` (a door pushed), at rest.
  kJointFriction,     ///< An object joint's Coulomb friction and damping scaled (a stiffer door).
  kGripForce,   ///< The grasp's holding force scaled by `scale` for `duration_s`: a held object
                ///< whose grasp load exceeds it slips out of the hand.
  kWindGust,    ///< A 1-cosine gust (WindGust's model) starting at the trigger.
  kObjectMass,  ///< An object's mass (and inertia) scaled by `scale`.
};

/// "object_pose_offset", "object_joint_value", "joint_friction", "grip_force", "wind_gust",
/// "object_mass": the `type` names of the task document, in FaultType order.
inline constexpr std::array<std::string_view, 6> kFaultTypeNames = {
    "object_pose_offset", "object_joint_value", "joint_friction",
    "grip_force",         "wind_gust",          "object_mass"};

inline constexpr double kMaxFaultTranslation = 10.0;  ///< [m] each component.
inline constexpr double kMaxFaultScale = 100.0;       ///< friction, damping, mass, grip scales.
inline constexpr int kMaxFaults = 64;

/// One fault of `simulation.faults`. Exactly one trigger: `at_s` (simulated time) or `before_step`
/// (just before the flight of that task step starts, the first time; for a goal task, an index
/// into the derived steps).
struct Fault {
  FaultType type = FaultType::kObjectPoseOffset;
  std::optional<double> at_s;      ///< [s], in [0, kMaxGustTime].
  std::optional<int> before_step;  ///< A step index of the task.
  std::string object;              ///< Every type but grip_force and wind_gust.
  std::string joint;               ///< object_joint_value, joint_friction: a joint of `object`.
  Eigen::Vector3d translation_m = Eigen::Vector3d::Zero();  ///< object_pose_offset [m, W].
  double yaw_rad = 0.0;                                     ///< object_pose_offset [rad].
  double value = 0.0;           ///< object_joint_value [rad or m], within the joint's limits.
  double friction_scale = 1.0;  ///< joint_friction, in [0, kMaxFaultScale].
  double damping_scale = 1.0;   ///< joint_friction, in [0, kMaxFaultScale].
  double scale =
      1.0;  ///< grip_force in [0, 1]; object_mass in [kMinMismatchScale, kMaxFaultScale].
  double duration_s = 1.0;     ///< grip_force: how long [s] (> 0); wind_gust: the gust's d.
  double amplitude_m_s = 0.0;  ///< wind_gust: A [m/s], in [0, kMaxWindSpeed].
  Eigen::Vector3d direction_W = Eigen::Vector3d::UnitX();  ///< wind_gust: n̂ (unit).
};

struct SimulationOptions {
  std::uint32_t seed = 0;  ///< Seed of the sensor noise.
  double duration_margin_s =
      2.0;                ///< [s] simulated after the plan's end, in [0, kMaxDurationMargin].
  bool noise = true;      ///< false turns sensor noise off.
  double delay_s = 0.02;  ///< [s] sensing-to-actuation delay, >= 0.
  Eigen::Vector3d wind_W =
      Eigen::Vector3d::Zero();    ///< [N] constant world-frame force on the vehicle.
  double physics_step_s = 0.001;  ///< [s] ODE step, in [kMinPhysicsStep, kMaxPhysicsStep].
  /// How the controller distributes its wrench over the generators: one of kAllocationMethodNames.
  std::string allocation = "downwash_aware";
  /// The generators' wakes in the physics (uamp/sim/downwash.h): a generator inside another's wake
  /// loses thrust, and the wakes push on the frame. false (the default, as before the wake model):
  /// every generator in still air.
  bool downwash = false;
  /// The wind as a velocity field, on top of `wind_W`; unset: still air (as before).
  std::optional<WindVelocity> wind_velocity;
  ModelMismatch mismatch;
  std::optional<DegradedGenerator> degraded_generator;
  /// Factor on every sensor noise's standard deviation, in [0, kMaxNoiseScale] (with `noise` on).
  double noise_scale = 1.0;
  /// Faults injected into the simulated world (at most kMaxFaults); empty: none.
  std::vector<Fault> faults;
};

// ---------------------------------------------------------------------------------------------------------

/// A validated task document.
struct Task {
  std::string name = "task";
  RobotSpec robot;
  StartState start;
  std::vector<SceneObject> scene;
  std::vector<Step> steps;
  /// Goal facts (a conjunction), an alternative to `steps`: at most one of the two is non-empty.
  std::vector<GoalFact> goals;
  std::vector<PlaceHint> places;  ///< At most one per object.
  PlannerOptions planner;
  SimulationOptions simulation;
  /// Findings of loading the document that do not stop planning (a missing visual mesh), as
  /// sentences; the plan result repeats them in its warnings.
  std::vector<std::string> warnings;
  /// The document's "extensions" object as JSON text ("{}" when absent); opaque to the planner.
  std::string extensions_json = "{}";

  /// The object named `name`, or null.
  const SceneObject* FindObject(std::string_view object_name) const {
    for (const SceneObject& object : scene) {
      if (object.name == object_name) return &object;
    }
    return nullptr;
  }
};

}  // namespace uamp::planner
