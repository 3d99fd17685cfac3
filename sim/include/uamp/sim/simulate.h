#pragma once

/// @file
/// Closed-loop simulation of a plan (the simulator is how a user checks a plan before flying it).
///
/// The physics is the multibody world of physics.h (ODE, 1 kHz by default). The flight stack is the
/// control library's, at the seed paper's rates: the high-level vehicle controller (feedback linearisation
/// + downwash-aware allocation, control/vehicle_controller.h) at 100 Hz from motion capture (100 Hz, with
/// noise), its generator commands (T_i, α_i, β_i) reaching the vehicle after the task's delay (20 ms by
/// default); each generator's gimbal loop (control/gimbal.h) at 500 Hz from its own gimbal encoders, mixing
/// to the four motors (first-order lag, saturation at 2.6 N); the arm's computed-torque controller
/// (control/arm.h) at 500 Hz from its servos. The reference is each step's timed trajectory, steps back to
/// back, then the last pose held for the task's duration margin.
///
/// Plan events act on the physics at their time: `attach` grasps (a fixed joint) when the end effector is
/// within SimulatorOptions' grasp tolerances of the grasp frame, else the step fails; `detach` releases,
/// and a release into a container link L that declares a seat frame `L_seat` (the ceiling socket) fixes the
/// object there when its root is within the step's tolerance of the seat — anything else rests by contact
/// (a toy on a shelf or in a drawer).
///
/// Physical success of a step, checked at the step's end on the simulated world: pick — the object is held;
/// move_joint — the object joint is within the step's tolerance of its target (door angle, drawer
/// extension); place — the object's root is within the step's position tolerance (and the task's
/// orientation tolerance) of its target pose, resting or seated in its container; release — nothing is
/// held; goto — the base is within the goto tolerance of the trajectory's final pose.
///
/// Determinism: the same task, plan and options give the same result (the sensor noise comes from a
/// std::mt19937 seeded with the task's simulation seed; ODE is deterministic in one thread).
/// Thread safety: Simulate may run in several threads at once, each simulation in its own ODE world.
/// Never throws for a bad plan or a diverging simulation: both are statuses of the result.

#include <Eigen/Core>
#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "uamp/control/arm.h"
#include "uamp/control/gimbal.h"
#include "uamp/control/vehicle_controller.h"
#include "uamp/model/plan.h"
#include "uamp/model/task.h"
#include "uamp/sim/physics.h"

namespace uamp::sim {

/// The simulator's settings beyond the task's `simulation` options (seed, noise on/off, delay, wind,
/// physics step and duration margin come from the task).
struct SimulatorOptions {
  double high_level_rate_hz = 100.0;  ///< Vehicle controller.
  double low_level_rate_hz = 500.0;   ///< Gimbal loops.
  double arm_rate_hz = 500.0;         ///< Arm controller.
  double mocap_rate_hz = 100.0;       ///< Motion capture (pose measurement).
  double record_rate_hz = 100.0;      ///< Time series and tracking errors.
  // Sensor noise (standard deviations; applied when the task's noise is on).
  double position_noise_m = 0.0005;          ///< Motion-capture position.
  double attitude_noise_rad = 0.002;         ///< Motion-capture attitude (per axis).
  double velocity_noise_m_s = 0.01;          ///< State-estimate velocity.
  double angular_velocity_noise_rad_s = 0.01;  ///< Gyro.
  double encoder_noise_rad = 0.0005;         ///< Gimbal and arm encoders.
  /// Grasp tolerances: the end effector must be this close to the grasp frame when the gripper closes.
  double grasp_position_tolerance_m = 0.01;
  double grasp_orientation_tolerance_rad = 0.15;
  /// Tracking runaway: a position error beyond this counts as divergence [m].
  double max_position_error_m = 1.0;
  /// The grasp's nominal holding force [N] (the fingers' squeeze, 1.125 N, times the friction of
  /// both pads, 2 × 0.8): a grip_force fault scales it, and while one is active a held object
  /// whose grasp load exceeds it slips out, once (the fault ends with that slip). Without one the
  /// grasp holds any load (a fixed joint), as before. The bundled toy's load peaks at ~1.3 N as it
  /// is lifted, ~0.6 N while carried.
  double grasp_holding_force_n = 1.8;
  /// Execution monitoring (SimulationContext::on_checkpoint set): a step is cut short when the base
  /// is farther than this from its reference [m], ...
  double monitor_position_error_m = 0.15;
  /// ... when an object the step does not manipulate moves farther than this from where it was at
  /// the step's start [m] (or turns by more than monitor_object_angle_rad) — unless it stayed
  /// within those limits on a link of an articulated object that moved (a toy inside a drawer
  /// being closed is carried, not moved), ...
  double monitor_object_offset_m = 0.03;
  double monitor_object_angle_rad = 0.2;
  /// ... or when an object joint the step does not move changes by more than this [rad or m].
  double monitor_joint_offset = 0.15;
  /// Physics settings (step_s and wind_W are overwritten from the task).
  PhysicsOptions physics;
  /// The flight stack's settings. Torque the generators make by tilting their thrust passes through
  /// the gimbal loops (poles −15, −20 ± 15i), the 20 ms delay and the motor lag: ~100° of extra
  /// phase lag near the control library's attitude crossover (~17 rad/s), and such an axis
  /// oscillates at ~3 Hz and diverges (measured, sim/README.md "Controller settings"). Yaw's torque
  /// always comes that way when upright or inverted: yaw gets −2.5 and −4 ± 3i (holds up to a 40 ms
  /// delay). Roll and pitch keep the library's −4, −6.4 ± 4.8i where thrust differences make their
  /// torque (upright, inverted) and blend towards −3, −4.8 ± 3.6i where only tilting does (the
  /// vehicle on its side, mid-way through the light-bulb task's flip; VehicleControllerOptions::
  /// attitude_through_tilt).
  control::VehicleControllerOptions vehicle = [] {
    control::VehicleControllerOptions o;
    const control::ThirdOrderGains yaw = control::GainsFromPoles(2.5, 5.0, 0.8);
    const control::ThirdOrderGains tilted = control::GainsFromPoles(3.0, 6.0, 0.8);
    o.attitude.k1.z() = yaw.k1;
    o.attitude.k2.z() = yaw.k2;
    o.attitude.k3.z() = yaw.k3;
    control::AxisGains through_tilt = control::AxisGains::Uniform(tilted);
    through_tilt.k1.z() = yaw.k1;
    through_tilt.k2.z() = yaw.k2;
    through_tilt.k3.z() = yaw.k3;
    o.attitude_through_tilt = through_tilt;
    return o;
  }();
  control::GimbalOptions gimbal;
  control::ArmControllerOptions arm;
};

enum class SimulationStatus {
  kSuccess,         ///< Every step physically succeeded.
  kStepFailed,      ///< Some step did not physically succeed (failed_step); the simulation ran to the end.
  kIncompletePlan,  ///< The plan failed at some step: the steps before it were simulated (and succeeded).
  kDiverged,        ///< Non-finite or runaway state: stopped at that moment.
  kCancelled,
  kInvalidPlan,     ///< The plan does not fit the task (step count, variables, non-finite values).
  kInvalidTask,     ///< The world cannot be built from the task (e.g. a model that fails to load).
};

/// "success", "step_failed", "incomplete_plan", "diverged", "cancelled", "invalid_plan", "invalid_task".
const char* SimulationStatusName(SimulationStatus status);

/// Tracking errors over a time span, sampled at the record rate; true (noise-free) state vs reference.
struct TrackingErrors {
  double position_rmse_m = 0.0;    ///< √mean ‖p_r − p‖².
  double position_max_m = 0.0;
  double attitude_rmse_rad = 0.0;  ///< √mean θ², θ = angle of R_rᵀ R.
  double attitude_max_rad = 0.0;
  double arm_rmse_rad = 0.0;       ///< √mean over samples and arm joints of (q_r − q)².
  double arm_max_rad = 0.0;        ///< max |q_r − q|.
  int samples = 0;
};

/// A generator whose thrust factor (PhysicsWorld::GeneratorWakeFactor) is below this counts as in a
/// wake (a 1 % loss).
inline constexpr double kInWakeThrustFactor = 0.99;

struct StepSimulation {
  int index = 0;
  std::string action;   ///< As in the plan.
  bool success = false;
  std::string message;  ///< What was checked and measured, or why the step failed.
  double start_time_s = 0.0;  ///< Simulated time the step's trajectory starts.
  double end_time_s = 0.0;
  TrackingErrors tracking;
  double max_contact_force_n = 0.0;  ///< Largest robot contact force during the step.
  double max_grasp_force_n = 0.0;    ///< Largest force in the grasp joint during the step.
  /// Downwash exposure [generator·s]: Σ over the generators of the time each one spent in another's
  /// wake (its thrust factor below kInWakeThrustFactor), during the step.
  double wake_exposure_s = 0.0;
  double min_wake_thrust_factor = 1.0;  ///< The lowest thrust factor of any generator in the step.
  /// The wind as a velocity field during the step (SimulationResult::wind_velocity): its largest
  /// speed [m/s], the largest drag on the robot [N] and the lowest inflow thrust factor of any
  /// generator (PhysicsWorld::GeneratorInflowFactor).
  double max_wind_speed_m_s = 0.0;
  double max_wind_drag_n = 0.0;
  double min_inflow_thrust_factor = 1.0;
  /// The checked quantity ("door_hinge", "object_position", ...; empty when none): measured value, target,
  /// |error| and tolerance [m or rad].
  std::string checked;
  double measured = 0.0;
  double target = 0.0;
  double error = 0.0;
  double tolerance = 0.0;
};

/// Samples at `rate_hz`, row-major: data[row * columns.size() + column].
/// Columns: t, step, ref_x, ref_y, ref_z, ref_roll, ref_pitch, ref_yaw, x, y, z, roll, pitch, yaw,
/// ref_arm_1.., arm_1.., T_1..T_4, alpha_1..alpha_4, beta_1..beta_4, then one per object joint
/// ("<object>/<joint>"). Angles roll, pitch, yaw: the plan's intrinsic x-y-z base angles (vkc.h), measured
/// ones unwrapped next to the reference. T_i: the generator's actual thrust (after the motor lag) [N].
struct TimeSeries {
  double rate_hz = 100.0;
  std::vector<std::string> columns;
  std::vector<double> data;
  int num_rows() const {
    return columns.empty() ? 0 : static_cast<int>(data.size() / columns.size());
  }
  double at(int row, int column) const { return data[row * columns.size() + column]; }
};

/// A fault of the task's `simulation.faults` that acted (or could not).
struct AppliedFault {
  int index = 0;         ///< In simulation.faults.
  std::string type;      ///< planner::kFaultTypeNames.
  double time_s = 0.0;   ///< Simulated time it acted.
  int step = -1;         ///< The flown step (SimulationResult::steps index) it acted in, or -1.
  bool applied = false;  ///< false: it could not act (e.g. the object was held); see message.
  std::string message;
};

/// What the simulation measures of the world at a moment (the monitor's view): the base and arm
/// from the robot's sensors (motion capture, encoders: with their noise), the objects and their
/// joints as a perception system would report them (true poses), and the grasp.
struct WorldObservation {
  double time_s = 0.0;
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();  ///< Measured base pose.
  std::vector<std::string> arm_joint_names;                ///< platform().arm() order.
  Eigen::VectorXd arm_q;                                   ///< Measured [rad or m].
  double gripper_q = 0.0;                                  ///< [m]
  std::vector<std::string> object_names;                   ///< Scene order.
  std::vector<Eigen::Isometry3d> X_WO;                     ///< Each object's root pose.
  std::vector<std::string> object_joint_names;             ///< "<object>/<joint>".
  Eigen::VectorXd object_joint_values;
  std::string held_object;  ///< Empty when nothing is held.
  std::string held_link;
  /// The held link's pose in the end-effector frame (when something is held).
  Eigen::Isometry3d X_EL = Eigen::Isometry3d::Identity();
  double position_error_m = 0.0;  ///< Base tracking error now (true state vs reference).
};

/// A moment at which an execution may change its plan: step `flown` has just ended (or was cut
/// short by the monitor).
struct Checkpoint {
  int flown = 0;           ///< Index into SimulationResult::steps.
  int task_step = 0;       ///< The step of the task it flew (Continuation::task_steps).
  bool succeeded = false;  ///< The step's physical check (StepSimulation::success).
  std::string message;     ///< The check's message.
  bool cut_short = false;  ///< The monitor stopped it before its end.
  std::string monitor;     ///< Why the monitor stopped it (empty when not cut short).
  bool last = false;       ///< No step is left to fly.
  WorldObservation world;
};

/// What to fly after a checkpoint: the given steps in place of every step not yet flown (the
/// reference continues from now), or stop.
struct Continuation {
  bool stop = false;                     ///< End the flight now (the steps not flown are dropped).
  std::vector<planner::Step> steps;      ///< The steps to fly next, in order (as in a task).
  std::vector<planner::StepPlan> plans;  ///< One successful plan per step.
  std::vector<int> task_steps;           ///< For each, the task step it stands for (reports).
};

struct SimulationResult {
  SimulationStatus status = SimulationStatus::kSuccess;
  std::string message;
  int failed_step = -1;  ///< First step that did not succeed physically (or the plan's failed step).
  std::vector<StepSimulation> steps;
  TrackingErrors tracking;  ///< Over the whole simulation.
  TimeSeries timeseries;
  double simulated_time_s = 0.0;
  double wall_time_s = 0.0;
  double real_time_factor = 0.0;  ///< Simulated seconds per wall second.
  // The settings used.
  std::uint32_t seed = 0;
  bool noise = true;
  double delay_s = 0.0;
  double physics_step_s = 0.0;
  bool wind_velocity =
      false;  ///< The task's wind_velocity was set (the steps' wind fields mean something).
  std::vector<std::string> warnings;
  /// The task's faults, in the order they acted (empty without faults).
  std::vector<AppliedFault> faults;
  /// For each entry of `steps`, the task step it flew (0, 1, ... without an execution).
  std::vector<int> task_steps;
};

struct SimulationContext {
  /// Set to true from another thread to stop; the result is then kCancelled.
  const std::atomic<bool>* cancel = nullptr;
  /// Called about once per simulated second: (simulated time, total time to simulate) [s]. May be empty.
  std::function<void(double simulated_s, double total_s)> on_progress;
  /// Execution (uamp/exec/execute.h): when set, the monitor runs (SimulatorOptions' monitor_*:
  /// a step is also cut short when its grasp fails or slips) and this is called, with the physics
  /// paused, after every step ends or is cut short; its answer replaces the steps not yet flown or
  /// stops the flight (nullopt: go on as planned). A step's start at a step boundary is checked
  /// by the caller (it knows the plan's expected state). Unset: the plain simulation, unchanged.
  std::function<std::optional<Continuation>(const Checkpoint&)> on_checkpoint;
  /// Called when a flown step starts (index into SimulationResult::steps, its task step, the
  /// simulated time [s]). May be empty.
  std::function<void(int flown, int task_step, double time_s)> on_step_start;
  SimulatorOptions options;
};

/// Simulates `plan` (made for `task`) in closed loop. Never throws for plan or simulation outcomes.
SimulationResult Simulate(const planner::Task& task, const planner::PlanResult& plan,
                          const SimulationContext& context = {});

}  // namespace uamp::sim
