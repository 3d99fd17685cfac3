#pragma once

/// @file
/// Low-level loops, one per generator at 500 Hz: PID on the tilt α_i and twist β_i through the
/// tilting torques that the generator's own quadcopter makes by differential thrust, mixed with
/// the thrust command T_i into its four motor thrusts, saturated at motor_max_thrust.
///
/// Quadcopter geometry (rotor frame: z = thrust axis; the twist axis is its y axis): motor j = 0..3
/// at angle 45° + 90° j in the xy plane at radius l (QuadcopterParameters::motor_arm_length),
/// thrust t_j along +z, drag torque spin_j k t_j about +z with spin = (+1, −1, +1, −1) and
/// k = yaw_moment_coefficient. Hence, with a = l/√2,
///   [T; τ_x; τ_y; τ_z] = [Σ t_j; a(t0 + t1 − t2 − t3); −a(t0 − t1 − t2 + t3); k(t0 − t1 + t2 − t3)].
/// The tilt axis (the arm's x axis) is (cos β, 0, sin β) in the rotor frame and the twist axis is
/// (0, 1, 0): the loop asks τ_y = τ_β and splits τ_α over τ_x and τ_z with the least motor effort,
///   τ_x = τ_α cos β a² / D,  τ_z = τ_α sin β k² / D,  D = a² cos²β + k² sin²β.
/// The rest of the rotor torque is taken by the gimbal bearings (the passive joints transmit no
/// torque about their axes).
///
/// PID (acceleration form, derivative on the measured rate so that 100 Hz set-point steps give no
/// kick): τ_α = I_α(β) (k2 e_α − k1 α̇ + k3 ∫e_α), τ_β = I_β (k2 e_β − k1 β̇ + k3 ∫e_β), with I_α, I_β
/// the quadcopter's inertia about the two axes. Saturation keeps the torques and moves the
/// collective thrust first; if the torques alone exceed the motors' range, they are scaled down.
/// Integrators hold while saturated. A continuous tilt joint (limits spanning 2π, as the bundled
/// gimbals) takes the tilt error the shorter way round: α and α ± 2π are the same attitude.

#include <Eigen/Core>
#include <array>

#include "uamp/control/allocation.h"
#include "uamp/control/gains.h"
#include "uamp/control/platform.h"

namespace uamp::control {

using MotorThrusts = std::array<double, kMotorsPerGenerator>;

/// Motor j's position in the rotor frame [m] and its drag-torque sign.
Eigen::Vector3d MotorPosition(const QuadcopterParameters& quad, int motor);
double MotorSpin(int motor);

/// [T; τ_x; τ_y; τ_z] in the rotor frame [N, N·m] from the motor thrusts.
Eigen::Vector4d RotorWrenchFromMotors(const QuadcopterParameters& quad, const MotorThrusts& t);

struct MixResult {
  MotorThrusts motor_thrust{};  ///< [N], each in [0, motor_max_thrust].
  Eigen::Vector4d achieved = Eigen::Vector4d::Zero();  ///< [T; τ_x; τ_y; τ_z] of motor_thrust.
  bool saturated = false;
};

/// Motor thrusts for thrust T and rotor-frame torques τ_x, τ_y, τ_z (torques first, see above).
MixResult MixMotors(const QuadcopterParameters& quad, double thrust, double tau_x, double tau_y,
                    double tau_z);

struct GimbalOptions {
  /// Default poles: −15 and −20 ± 15i rad/s (well above the attitude loop's −4…−8).
  ThirdOrderGains tilt = GainsFromPoles(15.0, 25.0, 0.8);
  ThirdOrderGains twist = GainsFromPoles(15.0, 25.0, 0.8);
  double max_integral = 0.1;  ///< [rad·s]
};

/// Measured gimbal angles and rates of one generator.
struct GimbalMeasurement {
  double alpha = 0.0;       ///< [rad]
  double beta = 0.0;        ///< [rad]
  double alpha_rate = 0.0;  ///< [rad/s]
  double beta_rate = 0.0;   ///< [rad/s]
};

struct GimbalWorkspace {
  double alpha_integral = 0.0;  ///< [rad·s]
  double beta_integral = 0.0;
};

struct GimbalOutput {
  MotorThrusts motor_thrust{};      ///< [N] per motor, within [0, motor_max_thrust].
  double thrust = 0.0;              ///< Σ t_j [N].
  double tilt_torque = 0.0;         ///< Achieved torque about the tilt axis [N·m].
  double twist_torque = 0.0;        ///< Achieved torque about the twist axis [N·m].
  double tilt_torque_command = 0.0; ///< What the PID asked [N·m].
  double twist_torque_command = 0.0;
  bool saturated = false;
};

class GimbalController {
 public:
  /// The loop of generator `generator` (0..3). Throws std::invalid_argument on unstable gains.
  GimbalController(const PlatformModel& platform, int generator, const GimbalOptions& options = {});

  GimbalWorkspace MakeWorkspace() const { return {}; }
  void Reset(GimbalWorkspace* workspace) const { *workspace = {}; }

  /// One step: the allocation's command (T, α, β), the measured gimbal state, dt [s] > 0.
  void Update(const GeneratorCommand& command, const GimbalMeasurement& measured, double dt,
              GimbalWorkspace* workspace, GimbalOutput* output) const;

  /// The quadcopter's inertia about the tilt axis at twist β, and about the twist axis [kg·m²].
  double TiltInertia(double beta) const;
  double TwistInertia() const;
  const QuadcopterParameters& quadcopter() const { return quad_; }

 private:
  QuadcopterParameters quad_;
  Eigen::Matrix3d I_rotor_;  // About the gimbal centre, rotor axes.
  GimbalOptions options_;
  double max_thrust_ = 0.0;
  bool tilt_continuous_ = false;  // The tilt joint turns all the way round: errors wrap.
};

}  // namespace uamp::control
