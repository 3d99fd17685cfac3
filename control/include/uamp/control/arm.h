#pragma once

/// @file
/// The arm as a serial chain on the platform body B (PlatformModel::arm()): recursive Newton–Euler
/// inverse dynamics, the mass matrix (composite rigid bodies), the Coriolis matrix (with Ṁ − 2C
/// skew-symmetric), gravity and potential energy; and the seed paper's computed-torque controller
///   τ = M(q) q̈_d + C(q, q̇) q̇ + G(q),   q̈_d = q̈_r + k1 ė + k2 e + k3 ∫e,   e = q_r − q.
/// Gravity is a vector in B's axes (g_B = R_WBᵀ (0, 0, −g)), so G follows the platform's attitude.
/// Sizes: q, q̇, q̈, τ have num_joints() entries (≤ kMaxArmJoints); matrices are n × n. Nothing here
/// allocates; every object is immutable except the controller's workspace.

#include <Eigen/Core>
#include <vector>

#include "uamp/control/gains.h"
#include "uamp/control/platform.h"

namespace uamp::control {

/// Motion of the arm's base (the platform body B), in B's axes. Zero for a fixed base.
struct ArmBaseMotion {
  Eigen::Vector3d w_B = Eigen::Vector3d::Zero();   ///< Angular velocity [rad/s].
  Eigen::Vector3d dw_B = Eigen::Vector3d::Zero();  ///< Angular acceleration [rad/s²].
  Eigen::Vector3d v_O = Eigen::Vector3d::Zero();   ///< Velocity of O [m/s].
  Eigen::Vector3d a_O = Eigen::Vector3d::Zero();   ///< Acceleration of O, gravity excluded [m/s²].
};

class ArmDynamics {
 public:
  explicit ArmDynamics(const PlatformModel& platform);
  /// Any serial chain of bodies (base first); at most kMaxArmJoints, unit axes.
  explicit ArmDynamics(std::vector<ArmBody> bodies);

  int num_joints() const { return static_cast<int>(bodies_.size()); }

  /// τ = M q̈ + C q̇ + G for gravity g_B (and an optionally moving base).
  void InverseDynamics(const Eigen::Ref<const Eigen::VectorXd>& q,
                       const Eigen::Ref<const Eigen::VectorXd>& v,
                       const Eigen::Ref<const Eigen::VectorXd>& a, const Eigen::Vector3d& g_B,
                       Eigen::Ref<Eigen::VectorXd> tau, const ArmBaseMotion& base = {}) const;
  /// Joint-space inertia M(q), symmetric positive definite.
  void MassMatrix(const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::Ref<Eigen::MatrixXd> M) const;
  /// C(q, q̇) q̇ (fixed base, no gravity).
  void CoriolisVector(const Eigen::Ref<const Eigen::VectorXd>& q,
                      const Eigen::Ref<const Eigen::VectorXd>& v,
                      Eigen::Ref<Eigen::VectorXd> c) const;
  /// A Coriolis matrix with C(q, q̇) q̇ = CoriolisVector and Ṁ − 2C skew-symmetric:
  /// C = Σ_k J_kᵀ (I_k J̇_k + B(I_k v_k) J_k) with body Jacobians J_k and B(h) w = w ×* h.
  void CoriolisMatrix(const Eigen::Ref<const Eigen::VectorXd>& q,
                      const Eigen::Ref<const Eigen::VectorXd>& v,
                      Eigen::Ref<Eigen::MatrixXd> C) const;
  /// G(q) = ∂V/∂q for gravity g_B.
  void Gravity(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Vector3d& g_B,
               Eigen::Ref<Eigen::VectorXd> G) const;
  /// V(q) = −Σ m_k g_Bᵀ p_BCk(q) [J].
  double PotentialEnergy(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Vector3d& g_B) const;
  /// ½ q̇ᵀ M q̇ [J].
  double KineticEnergy(const Eigen::Ref<const Eigen::VectorXd>& q,
                       const Eigen::Ref<const Eigen::VectorXd>& v) const;

  const std::vector<ArmBody>& bodies() const { return bodies_; }

 private:
  std::vector<ArmBody> bodies_;
};

struct ArmControllerOptions {
  /// Per-joint gains (one entry, or one per joint). Default poles: −30 and −35 ± 19.4i rad/s.
  /// The stiffness against a force at the hand is M(q)·k2, and the arm's inertia is tiny: with the
  /// earlier −12, −15 ± 9i the ~1 N a drawer resists with bent the arm by ~6° (≈ 1 cm at the hand,
  /// measured in the simulator); these poles cut the arm's tracking error three-fold and stay far
  /// inside the explicit-integration bound at 500 Hz (h·k1 = 0.2, h²·k2 = 0.015).
  std::vector<ThirdOrderGains> gains = {GainsFromPoles(30.0, 40.0, 0.875)};
  /// Bound of each joint's error integral [rad·s].
  double max_integral = 0.2;
  /// Torque bound per joint [N·m] when the model gives no effort limit.
  double default_max_torque = 0.6;
};

/// Integrator state of the arm controller; one per control loop.
struct ArmControllerWorkspace {
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxArmJoints, 1> integral;  ///< ∫e [rad·s].
};

struct ArmControllerOutput {
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxArmJoints, 1> tau;  ///< [N·m or N], saturated.
  bool saturated = false;  ///< Some joint hit its torque bound (the integrators held).
};

class ArmController {
 public:
  /// Throws std::invalid_argument for a gain list of the wrong length or unstable gains.
  explicit ArmController(const PlatformModel& platform, const ArmControllerOptions& options = {});

  ArmControllerWorkspace MakeWorkspace() const;
  void Reset(ArmControllerWorkspace* workspace) const;

  /// One step at the arm rate: measured q, q̇; reference q_r, q̇_r, q̈_r; gravity in B. dt [s] > 0.
  void Update(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& v,
              const Eigen::Ref<const Eigen::VectorXd>& q_r,
              const Eigen::Ref<const Eigen::VectorXd>& v_r,
              const Eigen::Ref<const Eigen::VectorXd>& a_r, const Eigen::Vector3d& g_B, double dt,
              ArmControllerWorkspace* workspace, ArmControllerOutput* output) const;

  const ArmDynamics& dynamics() const { return dynamics_; }
  const ThirdOrderGains& gains(int joint) const { return gains_.at(joint); }
  double max_torque(int joint) const { return max_torque_.at(joint); }

 private:
  ArmDynamics dynamics_;
  ArmControllerOptions options_;
  std::vector<ThirdOrderGains> gains_;
  std::vector<double> max_torque_;
};

}  // namespace uamp::control
