#pragma once

/// @file
/// The seed paper's high-level vehicle controller (eq. 4–6), run at 100 Hz: feedback
/// linearisation of the platform dynamics (dynamics.h) with the arm-dependent inertia J(q_M) and
/// gravity torque τ_g(q_M) from the PlatformModel, third-order (PID) error dynamics on position and
/// on SO(3), then control allocation (allocation.h, method selectable) to every generator's
/// (T_i, α_i, β_i).
///
///   e_p = p_r − p,  e_v = v_r − v                                   (world axes)
///   e_R = ½ [R_WBᵀ R_r − R_rᵀ R_WB]∨,  e_ω = R_WBᵀ R_r ω_r − ω         (body axes)
///   u_v = a_r + K_v1 e_v + K_v2 e_p + K_v3 ∫e_p
///   u_ω = R_WBᵀ R_r ω̇_r − ω × (R_WBᵀ R_r ω_r) + K_ω1 e_ω + K_ω2 e_R + K_ω3 ∫e_R
/// (the feed-forward is d/dt(R_WBᵀ R_r ω_r), equal to the paper's ω̇_r at zero error). The
/// commanded body wrench makes p̈ = u_v, ω̇ = u_ω under the chosen model:
///   kSimplified: u_d = [m R_WBᵀ(u_v + g ẑ); J u_ω + ω × J ω − τ_g]   (the paper's eq. 6)
///   kRigidBody:  also compensates the centre-of-mass coupling (exact for the frozen-arm body).
/// On the model it linearises, each error axis obeys ë + K1 ė + K2 e + K3 ∫e = 0 (position
/// exactly, attitude to first order in e_R): the closed-loop poles are those placed by gains.h.
///
/// State: the integrators ∫e_p, ∫e_R and the allocator's previous solution live in the
/// VehicleControllerWorkspace (one per control loop); the controller itself is immutable and may be
/// shared between threads. Integrators are clamped and frozen while the allocation is saturated
/// (conditional integration, anti-windup).

#include <Eigen/Core>
#include <optional>

#include "uamp/control/allocation.h"
#include "uamp/control/dynamics.h"
#include "uamp/control/gains.h"
#include "uamp/control/platform.h"

namespace uamp::control {

/// Measured state of the platform body B (its origin O = the `base_link` frame).
struct VehicleState {
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();      ///< Position of O in W [m].
  Eigen::Vector3d v_WB = Eigen::Vector3d::Zero();      ///< Velocity of O in W's axes [m/s].
  Eigen::Matrix3d R_WB = Eigen::Matrix3d::Identity();  ///< Attitude (a rotation matrix).
  Eigen::Vector3d w_BB = Eigen::Vector3d::Zero();      ///< Angular velocity in B's axes [rad/s].
};

/// Reference pose of B and its derivatives (from the timed trajectory, see reference.h).
struct VehicleReference {
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();      ///< [m]
  Eigen::Vector3d v_WB = Eigen::Vector3d::Zero();      ///< [m/s], W's axes.
  Eigen::Vector3d a_WB = Eigen::Vector3d::Zero();      ///< [m/s²], W's axes.
  Eigen::Matrix3d R_WB = Eigen::Matrix3d::Identity();  ///< Reference attitude R_r.
  Eigen::Vector3d w_BB = Eigen::Vector3d::Zero();      ///< ω_r [rad/s], reference body axes.
  Eigen::Vector3d dw_BB = Eigen::Vector3d::Zero();     ///< ω̇_r [rad/s²], reference body axes.
};

struct VehicleControllerOptions {
  /// Position loop, per world axis. Default poles: −2 and −2.4 ± 1.8i rad/s
  /// (K1, K2, K3 = 6.8, 18.6, 18).
  AxisGains position = AxisGains::Uniform(GainsFromPoles(2.0, 3.0, 0.8));
  /// Attitude loop, per body axis. Default poles: −4 and −6.4 ± 4.8i rad/s
  /// (K1, K2, K3 = 16.8, 115.2, 256).
  AxisGains attitude = AxisGains::Uniform(GainsFromPoles(4.0, 8.0, 0.8));
  /// Attitude gains for the axes whose torque the generators can only make by swinging their
  /// gimbals (tilting the thrust sideways), when set; unset, `attitude` holds at every attitude.
  /// Thrust differences between generators in the body's x–y plane, all thrusting along the unit
  /// direction n (B's axes), make the torque Σ d_i × n δT_i: its roll and pitch parts scale with
  /// n_z, its yaw part with √(n_x² + n_y²). Upright or inverted (n = ±z_B) roll and pitch come from
  /// thrust differences (behind the motor lag only) and yaw only from tilting; on its side (n in
  /// the x–y plane, mid-way through a roll to inverted flight) it is the other way round. Torque
  /// made by tilting also passes through the gimbal loops, whose lag may need slower poles (see the
  /// simulator's defaults). With n the commanded force's direction, each body axis's gains are
  /// blended per gain: roll and pitch k = k_tilt + n_z² (k_attitude − k_tilt), yaw
  /// k = k_tilt + (1 − n_z²) (k_attitude − k_tilt). The integrator ∫e_R is kept in rad·s, so a gain
  /// change does not move its state.
  std::optional<AxisGains> attitude_through_tilt;
  Eigen::Vector3d max_position_integral = Eigen::Vector3d::Constant(0.5);  ///< |∫e_p| [m·s]
  Eigen::Vector3d max_attitude_integral = Eigen::Vector3d::Constant(0.3);  ///< |∫e_R| [rad·s]
  /// The dynamics the wrench linearises (kSimplified: the paper's eq. 1–2).
  PlatformDynamicsModel model = PlatformDynamicsModel::kSimplified;
  /// The allocation method (downwash-aware by default) and its parameters.
  AllocationOptions allocation;
};

/// Controller state of one control loop: integrators and the allocator's previous solution (warm
/// start, rate limits). Create with VehicleController::MakeWorkspace(); not thread-safe.
struct VehicleControllerWorkspace {
  Eigen::Vector3d position_integral = Eigen::Vector3d::Zero();  ///< ∫e_p [m·s], W's axes.
  Eigen::Vector3d attitude_integral = Eigen::Vector3d::Zero();  ///< ∫e_R [rad·s], B's axes.
  AllocationWorkspace allocation;
  AllocationResult allocation_result;  ///< Scratch (also readable after Update).
};

/// Output of one update.
struct VehicleCommand {
  /// Commanded body wrench u_d = [force; torque about O] [N, N·m], in B's axes.
  Vector6d wrench_B = Vector6d::Zero();
  /// Per generator (index i = gen<i+1>): thrust T_i [N], tilt α_i and twist β_i [rad].
  GeneratorCommands generators{};
  /// kExact unless the allocation had to give something up (allocation.h).
  AllocationStatus status = AllocationStatus::kExact;
  /// The wrench the generator commands produce [N, N·m], B's axes (= wrench_B unless kSaturated).
  Vector6d wrench_achieved_B = Vector6d::Zero();
  double total_thrust = 0.0;        ///< Σ T_i [N].
  double downwash_clearance = 0.0;  ///< [rad], ≥ 0: every flow misses every other generator.
  // Diagnostics: the errors and virtual inputs as defined in the file comment.
  Eigen::Vector3d e_p = Eigen::Vector3d::Zero();  ///< [m], W.
  Eigen::Vector3d e_v = Eigen::Vector3d::Zero();  ///< [m/s], W.
  Eigen::Vector3d e_R = Eigen::Vector3d::Zero();  ///< [rad], B.
  Eigen::Vector3d e_w = Eigen::Vector3d::Zero();  ///< [rad/s], B.
  Eigen::Vector3d u_v = Eigen::Vector3d::Zero();  ///< Commanded p̈ [m/s²], W.
  Eigen::Vector3d u_w = Eigen::Vector3d::Zero();  ///< Commanded ω̇ [rad/s²], B.
  Eigen::Vector3d p_BC = Eigen::Vector3d::Zero(); ///< Centre of mass used [m], B.
};

class VehicleController {
 public:
  /// Throws std::invalid_argument on gains that are not stable (Routh–Hurwitz; for a blend of
  /// `attitude` and `attitude_through_tilt`, at every blend weight in [0, 1]), negative integral
  /// bounds, and whatever ControlAllocator throws for the allocation options. Copies the platform.
  explicit VehicleController(const PlatformModel& platform,
                             const VehicleControllerOptions& options = {});

  VehicleControllerWorkspace MakeWorkspace() const;
  /// Zeroes the integrators and forgets the allocator's previous solution.
  void Reset(VehicleControllerWorkspace* workspace) const;
  /// Starts the allocator's rate limits and warm start from measured actuator angles and thrusts.
  void SetActuatorState(const GeneratorCommands& measured,
                        VehicleControllerWorkspace* workspace) const;

  /// One control step: measured state, reference, arm configuration q_arm (num_arm_joints entries;
  /// gives J(q_M) and τ_g(q_M)), dt_s [s] > 0 since the previous step (integrators, rate limits).
  /// Never allocates. Aborts (UAMP_DEMAND) on non-finite input or a wrong q_arm size: validate at
  /// the boundary.
  VehicleCommand Update(const VehicleState& state, const VehicleReference& reference,
                        const Eigen::Ref<const Eigen::VectorXd>& q_arm, double dt_s,
                        VehicleControllerWorkspace* workspace) const;

  /// The attitude gains Update uses when the commanded force is `force_B` (B's axes, any length):
  /// `attitude`, or its blend with `attitude_through_tilt` by the force's direction (see the
  /// option).
  AxisGains AttitudeGains(const Eigen::Vector3d& force_B) const;

  const PlatformModel& platform() const { return allocator_.platform(); }
  const ControlAllocator& allocator() const { return allocator_; }
  const VehicleControllerOptions& options() const { return options_; }

 private:
  ControlAllocator allocator_;
  VehicleControllerOptions options_;
};

}  // namespace uamp::control
