#pragma once

/// @file
/// The multibody world of a simulation, in ODE (double precision), built from the planner's models:
///   - the robot: one rigid body per group of links joined by fixed joints (its frame at the
///   group's
///     centre of mass); each thrust generator's quadcopter on a universal joint (the passive
///     gimbal: axis 1 = the twist axis fixed in the quadcopter, axis 2 = the tilt axis fixed in the
///     frame); arm joints as hinges (or sliders) driven by torques; the gripper's fingers move
///     kinematically with a rate-limited position servo: their mass is lumped into the gripper body
///     and their collision geoms slide with the servo (two 5 g slider bodies would add ten
///     constraint rows to every step, and the grasp itself is a fixed joint, see Grasp());
///   - every scene object: a static part (the object's root and the links fixed to it, when the
///   object is
///     not movable or is articulated, e.g. a cabinet's carcass) and dynamic bodies on hinges /
///     sliders with the URDF limits, damping (explicit torque −d q̇) and Coulomb friction (a joint
///     motor with zero target velocity and the friction as its force bound); free movable objects
///     are free bodies;
///   - contacts between the robot and the scene and between objects (never within the robot, never
///   within
///     one object), friction pyramid μ = PhysicsOptions::friction.
/// Actuation: each of a generator's four motors has a first-order lag towards its commanded thrust
/// (time constants up / down) and saturates at QuadcopterParameters::motor_max_thrust; every
/// motor's thrust acts along the quadcopter's z axis at the motor's position, with its drag torque
/// about z (the same geometry as control/gimbal.h). A constant wind force acts on the frame body;
/// the wind as a velocity field (wind.h) drags on the frame and the quadcopters and changes each
/// rotor's thrust by its inflow. Model mismatch (PhysicsOptions::mismatch, degraded_generator)
/// changes the simulated vehicle only: platform() is always built from the nominal model, so a
/// controller built from it keeps its model. Frames: W world (z up, gravity −g ẑ); B the robot's
/// root link frame (`base_link`). Units SI, radians.
///
/// Gimbal angles: α_i (tilt) and β_i (twist) with R_BA_i Rx(α) Ry(β) the quadcopter's orientation,
/// read from the universal joint (angle 2 = α, angle 1 = β; measured on this ODE build, see
/// tests/sim).
///
/// Divergence: Step() checks the state before stepping (finite, speeds and distances bounded) and
/// refuses to step a diverged world, so ODE's NaN assertion is never reached.
///
/// One PhysicsWorld per thread; not copyable. Construction and Step() never allocate on the heap
/// after the first few steps (contact joints live in a reused joint group).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "uamp/control/platform.h"
#include "uamp/model/task.h"
#include "uamp/model_io/scene.h"
#include "uamp/sim/downwash.h"
#include "uamp/sim/wind.h"

namespace uamp::sim {

struct PhysicsOptions {
  double step_s = 0.001;                 ///< ODE step [s] (dWorldStep).
  double gravity = control::kGravity;    ///< [m/s²]
  double motor_time_constant_up_s = 0.0125;   ///< Motor lag when the thrust rises [s] (RotorS).
  double motor_time_constant_down_s = 0.025;  ///< When it falls [s].
  double friction = 0.8;                 ///< Contact friction coefficient.
  double contact_erp = 0.2;              ///< Contact error reduction.
  double contact_cfm = 1e-5;             ///< Contact softness.
  int max_contacts_per_pair = 6;
  Eigen::Vector3d wind_W = Eigen::Vector3d::Zero();  ///< [N] on the frame body.
  /// The generators' wakes (downwash.h): each generator's thrust is scaled by
  /// DownwashModel::ThrustFactor in the others' wakes, and the wakes push on the frame (a disc of
  /// radius frame_drag_radius across each wake). false: every generator in still air.
  bool downwash = false;
  DownwashParameters downwash_parameters;
  /// [m] The frame hub's cross-section as a disc (the bundled hub: 0.1 m × 0.1 m ≈ π 0.056²).
  double frame_drag_radius = 0.056;
  /// The wind as a velocity field (wind.h), on top of wind_W; unset: still air.
  std::optional<planner::WindVelocity> wind_velocity;
  WindDragParameters wind_drag;
  /// The simulated vehicle against the nominal model (planner::ModelMismatch documents each
  /// factor).
  planner::ModelMismatch mismatch;
  std::optional<planner::DegradedGenerator> degraded_generator;
  double gripper_gain = 30.0;            ///< Finger servo: velocity = gain · error [1/s], bounded.
  /// Runaway bounds: beyond these the world counts as diverged.
  double max_speed = 50.0;               ///< [m/s] any body.
  double max_angular_speed = 500.0;      ///< [rad/s] any body.
  double max_distance = 1000.0;          ///< [m] any body from `runaway_centre_W`.
  /// [m] Where max_distance is measured from: the world origin by default; the simulator sets the
  /// centre of the task's workspace (uamp/model/workspace.h), so a scene far from the origin is
  /// no runaway.
  Eigen::Vector3d runaway_centre_W = Eigen::Vector3d::Zero();
};

/// Measured gimbal angles and rates of one generator (the encoders of the passive joints).
struct GimbalState {
  double alpha = 0.0;       ///< [rad]
  double beta = 0.0;        ///< [rad]
  double alpha_rate = 0.0;  ///< [rad/s]
  double beta_rate = 0.0;   ///< [rad/s]
};

/// The outcome of a grasp attempt (PhysicsWorld::Grasp).
struct GraspOutcome {
  bool grasped = false;
  double position_error_m = 0.0;       ///< ‖p_WE − p_W(L·X_LE)‖.
  double orientation_error_rad = 0.0;  ///< Angle between the two frames.
  std::string message;                 ///< Why not, when not grasped.
};

class PhysicsWorld {
 public:
  /// Builds the robot and every scene object of `scene` at its start state (the robot's declared arm
  /// joints, or control::PlatformOptions' when it declares none). Throws std::invalid_argument when the
  /// robot does not follow the naming contract (control::PlatformModel) or an option is out of range.
  explicit PhysicsWorld(const planner::SceneInstance& scene, const PhysicsOptions& options = {});
  /// The world of InstantiateScene(task) (model_io/scene.h): models missing from the task are imported
  /// from their files. Throws as InstantiateScene does, and as above.
  explicit PhysicsWorld(const planner::Task& task, const PhysicsOptions& options = {});
  ~PhysicsWorld();
  PhysicsWorld(const PhysicsWorld&) = delete;
  PhysicsWorld& operator=(const PhysicsWorld&) = delete;

  const control::PlatformModel& platform() const;
  const PhysicsOptions& options() const;

  // --- Actuation (held until changed).
  /// Commanded thrusts [N] of generator i's four motors (control/gimbal.h's order); each is clamped into
  /// [0, motor_max_thrust] and reached through the motor lag.
  void SetMotorCommands(int generator, const std::array<double, 4>& thrust);
  /// Sets generator i's motor thrusts and commands at once (no lag): e.g. hovering at the start.
  void SetMotorThrusts(int generator, const std::array<double, 4>& thrust);
  /// Arm joint torques [N·m or N], platform().arm() order.
  void SetArmTorques(const Eigen::Ref<const Eigen::VectorXd>& tau);
  /// Gripper joint target [m] (both fingers), clamped into its limits.
  void SetGripperTarget(double q);
  void SetWind(const Eigen::Vector3d& wind_W);

  /// One physics step of options().step_s. Returns false, without stepping, when the world has diverged
  /// (non-finite state or beyond the runaway bounds); then diverged() is true and divergence() says why.
  /// Once diverged, it stays so.
  bool Step();
  bool diverged() const;
  const std::string& divergence() const;
  double time_s() const;

  // --- Truth (sensors add noise and delay on top).
  Eigen::Isometry3d BasePose() const;            ///< X_WB.
  Eigen::Vector3d BaseVelocity() const;          ///< v of B's origin, W axes [m/s].
  Eigen::Vector3d BaseAngularVelocity() const;   ///< ω of B in B's axes [rad/s].
  GimbalState Gimbal(int generator) const;
  /// Arm joint positions and velocities (platform().arm() order).
  void ArmState(Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> v) const;
  double GripperPosition() const;  ///< [m]
  /// Current (lagged) motor thrusts of generator i [N].
  std::array<double, 4> MotorThrusts(int generator) const;
  /// The thrust generator i makes [N]: Σ of its motors, times GeneratorWakeFactor(i), its inflow
  /// factor, the mismatch's thrust_scale and (when it is the degraded one) the degraded scale.
  double GeneratorThrust(int generator) const;
  /// The factor by which the wind's axial inflow changed generator i's thrust in the last step
  /// (wind.h; 1 without options().wind_velocity).
  double GeneratorInflowFactor(int generator) const;
  /// The wind's velocity [m/s, W] the last step was computed with (zero without wind_velocity).
  Eigen::Vector3d WindVelocity() const;
  /// The wind's total drag [N, W] on the frame and the quadcopters in the last step.
  Eigen::Vector3d WindDragForce() const;
  /// The factor in [0, 1] by which the other generators' wakes cut generator i's thrust in the last
  /// step (1: in clean air, or options().downwash off).
  double GeneratorWakeFactor(int generator) const;
  /// World pose of the robot link `link` (e.g. "ee_link").
  Eigen::Isometry3d RobotLinkPose(const std::string& link) const;

  // --- Scene objects.
  /// "<object>/<joint>" for every non-fixed, non-mimic joint of every URDF object, in scene order.
  const std::vector<std::string>& object_joint_names() const;
  /// Their current values [rad or m], object_joint_names() order.
  void ObjectJointValues(Eigen::Ref<Eigen::VectorXd> values) const;
  /// The value of "<object>/<joint>", or nullopt.
  std::optional<double> ObjectJoint(const std::string& object_joint) const;
  /// World pose of an object's link (its root when `link` is empty). Throws std::invalid_argument for
  /// unknown names.
  Eigen::Isometry3d ObjectLinkPose(const std::string& object, const std::string& link = "") const;
  /// The link pose L·X_LE the end effector must reach to grasp `link`: the declared `<link>_grasp` frame.
  Eigen::Isometry3d GraspFrame(const std::string& object, const std::string& link) const;

  // --- Grasping.
  /// Holds `link` of `object` with a fixed joint to the end-effector body when the end-effector frame is
  /// within the tolerances of L·X_LE; otherwise nothing is held. Hand contacts with that link are off
  /// while held. Throws std::invalid_argument for unknown names or when something is held already.
  GraspOutcome Grasp(const std::string& object, const std::string& link,
                     const Eigen::Isometry3d& X_LE, double position_tolerance,
                     double orientation_tolerance);
  /// Lets go of the held object (no-op when nothing is held).
  void Release();
  /// Fixes `object` to the link `container_link` of `container` where it is now (a bulb screwed into its
  /// socket). Throws std::invalid_argument for unknown names.
  void Seat(const std::string& object, const std::string& container,
            const std::string& container_link);
  bool holding() const;
  const std::string& held_object() const;
  /// Contacts between the hand (the last arm link and everything below it) and `link` of `object` are
  /// ignored until cleared: the gripper's fingers close around it by design. Empty names clear it.
  void SetHandContactExclusion(const std::string& object, const std::string& link);

  // --- Faults (planner::Fault; applied between two steps, the physics only).
  /// Moves the free object `object` (movable, no joints, not held) to root pose X_WO, at rest.
  /// Throws std::invalid_argument for an unknown, fixed, articulated or held object.
  void SetObjectPose(const std::string& object, const Eigen::Isometry3d& X_WO);
  /// Sets "<object>/<joint>" to `value` [rad or m], the object's other joints kept, its links at
  /// rest. Throws std::invalid_argument for an unknown joint or an object that is held.
  void SetObjectJoint(const std::string& object_joint, double value);
  /// Scales the Coulomb friction and the damping of "<object>/<joint>" (from the model's values).
  /// Throws std::invalid_argument for an unknown joint or a negative scale.
  void ScaleObjectJointFriction(const std::string& object_joint, double friction_scale,
                                double damping_scale);
  /// Scales the mass and inertia of every body of `object` by `scale` > 0. Throws
  /// std::invalid_argument for an unknown object or a bad scale.
  void ScaleObjectMass(const std::string& object, double scale);
  /// The grasp's holding force [N]: when the force the grasp joint carries exceeds it after a step,
  /// the object slips out (Release) and slipped() is true for that step. nullopt (the default): the
  /// grasp holds whatever it carries.
  void SetGraspHoldingForce(std::optional<double> newtons);
  /// True when the held object slipped out in the last step.
  bool slipped() const;
  /// Adds a 1-cosine gust (wind.h's model, its start on this world's clock) to the wind as a
  /// velocity field; creates a still-air field when options() has none.
  void AddWindGust(const planner::WindGust& gust);

  /// Largest contact force [N] between the robot and anything, in the last step.
  double last_robot_contact_force() const;
  /// What that contact was between: "<robot link> on <object>/<link>" (the other side's link name
  /// is left out for a one-link object); empty when the robot touched nothing in the last step.
  std::string last_robot_contact_pair() const;
  /// Force [N] carried by the grasp joint in the last step (0 when nothing is held).
  double last_grasp_force() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace uamp::sim
