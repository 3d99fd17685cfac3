#pragma once

/// @file
/// The controller's view of the over-actuated aerial manipulator, built once from the planner's
/// Model: total mass, the four thrust generators (gimbal centre d_i, arm frame A_i, gimbal limits,
/// quadcopter parameters) and the arm as a serial chain of rigid bodies with their inertia.
///
/// Frames and conventions (see control/README.md):
///   - W: world, z up, gravity −g ẑ_W.
///   - B: body frame = the root link `base_link` (the frame's geometric centre, x forward, z up).
///     The point O is B's origin; every wrench torque and the platform inertia J(q_M) are about O.
///   - A_i: the arm frame of generator i, the frame of joint `gen<i>_tilt` at α_i = 0 (origin at the
///     gimbal centre d_i; for the bundled X layout R_BA_i = Rz(ψ_i)).
///   - Generator i's rotor frame is R_BA_i Rx(α_i) Ry(β_i); the thrust T_i acts along its z axis at
///     d_i, so in A_i: f_i = T_i [sin β_i, −sin α_i cos β_i, cos α_i cos β_i].
/// Units: SI, radians. A PlatformModel is immutable and safe to share between threads.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

#include "uamp/model/model.h"

namespace uamp::control {

using Vector6d = Eigen::Matrix<double, 6, 1>;

/// Number of thrust generators of the platform (the X layout of the seed paper).
inline constexpr int kNumGenerators = 4;
/// Motors per generator (each generator is a quadcopter).
inline constexpr int kMotorsPerGenerator = 4;
/// Largest arm the controllers accept (fixed-size workspaces, no allocation in the loop).
inline constexpr int kMaxArmJoints = 8;
/// Standard gravity [m/s²]; the simulator must use the same value.
inline constexpr double kGravity = 9.81;

/// Physical parameters of one thrust generator (a 3-inch-prop quadcopter). Not in URDF: kept here,
/// in one place. Motor j (0..3) sits at angle 45° + 90° j in the rotor frame's xy plane, at
/// `motor_arm_length` from the centre; its rotor drag torque about +z is
/// spin_j · yaw_moment_coefficient · t_j with spin = (+1, −1, +1, −1).
struct QuadcopterParameters {
  double motor_max_thrust = 2.6;           ///< [N] per motor.
  double motor_arm_length = 0.065;         ///< [m] centre to motor axis (3-inch props, ~130 mm).
  double yaw_moment_coefficient = 0.012;   ///< [m] rotor drag torque per unit thrust.
  double downwash_radius = 0.08;           ///< [m] radius of the airflow cylinder of a generator.
};

struct PlatformOptions {
  std::string base_link = "base_link";
  /// Arm joints from the base outwards (revolute or prismatic, not mimic).
  std::vector<std::string> arm_joints = {"arm_1", "arm_2", "arm_3"};
  QuadcopterParameters quadcopter;
  /// Gimbal rate limit [rad/s] used when a gimbal joint has no URDF velocity limit.
  double default_gimbal_rate = 6.0;
  /// Thrust rate limit per generator [N/s] (first-order motor lag of ~20 ms over the full range).
  double thrust_rate = 200.0;
  /// Smallest thrust per generator [N]; 0 lets a generator switch off.
  double min_thrust = 0.0;
};

/// Position and rate limits of one gimbal angle. lower ≤ 0 ≤ upper; ±∞ for a continuous joint.
struct AngleLimits {
  double lower = 0.0;  ///< [rad]
  double upper = 0.0;  ///< [rad]
  double rate = 0.0;   ///< [rad/s], > 0
  /// True when the range covers every angle (span ≥ 2π): no position limit applies.
  bool unbounded() const;
};

/// Mass properties: mass, centre of mass and inertia about the centre of mass, in some frame F.
struct MassProperties {
  double mass = 0.0;                                 ///< [kg]
  Eigen::Vector3d p_FCm = Eigen::Vector3d::Zero();   ///< [m]
  Eigen::Matrix3d I_Cm_F = Eigen::Matrix3d::Zero();  ///< [kg·m²] about Cm, F's axes.
  /// Adds a body given in the same frame (parallel-axis theorem).
  void Add(const MassProperties& other);
  /// The same body expressed in frame G, given X_GF.
  MassProperties Transformed(const Eigen::Isometry3d& X_GF) const;
  /// Inertia about F's origin, F's axes.
  Eigen::Matrix3d InertiaAboutOrigin() const;
};

struct Generator {
  std::string name;          ///< "gen1" … "gen4".
  int tilt_joint = -1;       ///< Index of `gen<i>_tilt` in the Model.
  int twist_joint = -1;      ///< Index of `gen<i>_twist` in the Model.
  Eigen::Vector3d p_BG = Eigen::Vector3d::Zero();       ///< Gimbal centre d_i in B [m].
  Eigen::Matrix3d R_BA = Eigen::Matrix3d::Identity();   ///< Arm frame A_i in B.
  double psi = 0.0;          ///< Yaw of A_i's x axis in B [rad] (ψ_i).
  AngleLimits tilt;          ///< α_i.
  AngleLimits twist;         ///< β_i, within [−π/2, π/2].
  double min_thrust = 0.0;   ///< [N]
  double max_thrust = 0.0;   ///< [N] = 4 × motor_max_thrust.
  double thrust_rate = 0.0;  ///< [N/s]
  /// The quadcopter (rotor link and everything rigidly attached), in the rotor frame at the gimbal
  /// centre.
  MassProperties rotor;
};

/// One body of the arm's serial chain: the moving frame of arm joint k and every link rigidly
/// carried by it (fingers lumped at the model's home gripper value). Body k's frame K is the joint
/// frame after the joint's motion: X_{K−1,K}(q) = X_PJ · M(q), body 0 = B.
struct ArmBody {
  std::string joint_name;
  bool prismatic = false;                                 ///< Revolute otherwise.
  Eigen::Isometry3d X_PJ = Eigen::Isometry3d::Identity(); ///< Joint frame in the previous body.
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();        ///< Unit axis in the joint frame.
  MassProperties inertia;                                 ///< In K.
  planner::JointLimits limits;
};

class PlatformModel {
 public:
  /// Builds the controller model from a finalized planner Model that follows the naming contract
  /// (root `base_link`, joints gen<i>_tilt about x and gen<i>_twist about y, i = 1..4, with
  /// intersecting axes; serial arm joints). Throws std::invalid_argument naming the problem.
  static PlatformModel FromModel(const planner::Model& model, const PlatformOptions& options = {});

  double mass() const { return mass_; }
  const std::array<Generator, kNumGenerators>& generators() const { return generators_; }
  const Generator& generator(int i) const { return generators_.at(i); }
  const std::vector<ArmBody>& arm() const { return arm_; }
  int num_arm_joints() const { return static_cast<int>(arm_.size()); }
  /// Everything that is not carried by the arm (frame, generators at zero gimbal angles), in B.
  const MassProperties& fixed_part() const { return fixed_part_; }
  const QuadcopterParameters& quadcopter() const { return quadcopter_; }
  const PlatformOptions& options() const { return options_; }
  /// Model indices of the arm joints, in chain order.
  const std::vector<int>& arm_joint_indices() const { return arm_joint_indices_; }

  /// Centre of mass p_BC and inertia about O (B's axes) of the whole platform at arm
  /// configuration q_arm (size num_arm_joints). Does not allocate.
  void CalcMassProperties(const Eigen::Ref<const Eigen::VectorXd>& q_arm, Eigen::Vector3d* p_BC,
                          Eigen::Matrix3d* I_BO) const;

  /// Gravity torque about O in B: τ_g = m p_BC × (R_WBᵀ (−g ẑ_W)).
  Eigen::Vector3d GravityTorque(const Eigen::Vector3d& p_BC, const Eigen::Matrix3d& R_WB) const;

  /// The 6 × 12 allocation matrix: u = A F with F = [f_1; …; f_4], f_i in A_i, u = [force; torque
  /// about O] in B. Block i is [R_BA_i; [d_i]× R_BA_i].
  Eigen::Matrix<double, 6, 12> AllocationMatrix() const;

 private:
  PlatformModel() = default;

  double mass_ = 0.0;
  std::array<Generator, kNumGenerators> generators_;
  std::vector<ArmBody> arm_;
  std::vector<int> arm_joint_indices_;
  MassProperties fixed_part_;
  QuadcopterParameters quadcopter_;
  PlatformOptions options_;
};

/// Thrust direction of a generator in its arm frame for gimbal angles (α, β), unit length.
Eigen::Vector3d ThrustDirection(double alpha, double beta);

/// The body wrench [force; torque about O] in B produced by thrusts T_i and angles α_i, β_i.
Vector6d WrenchFromActuators(const PlatformModel& platform, const std::array<double, 4>& thrust,
                             const std::array<double, 4>& alpha, const std::array<double, 4>& beta);

}  // namespace uamp::control
