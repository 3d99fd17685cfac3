#include "uamp/sim/simulate.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <sstream>

#include "uamp/control/arm.h"
#include "uamp/control/gimbal.h"
#include "uamp/control/reference.h"
#include "uamp/control/vehicle_controller.h"
#include "uamp/model/kinematics.h"
#include "uamp/model/math.h"
#include "uamp/model/plan_variables.h"
#include "uamp/model/vkc.h"
#include "uamp/model/workspace.h"
#include "uamp/model_io/scene.h"

namespace uamp::sim {

const char* SimulationStatusName(SimulationStatus status) {
  switch (status) {
    case SimulationStatus::kSuccess:
      return "success";
    case SimulationStatus::kStepFailed:
      return "step_failed";
    case SimulationStatus::kIncompletePlan:
      return "incomplete_plan";
    case SimulationStatus::kDiverged:
      return "diverged";
    case SimulationStatus::kCancelled:
      return "cancelled";
    case SimulationStatus::kInvalidPlan:
      return "invalid_plan";
    case SimulationStatus::kInvalidTask:
      return "invalid_task";
  }
  return "unknown";
}

namespace {

using Clock = std::chrono::steady_clock;
using control::kNumGenerators;

// Largest measured offset of a grasp frame from the plan that the reference follows [m].
constexpr double kMaxReferenceOffset = 0.05;
// Straight insertion into a seat (a bulb into its socket): the reference is carried this far past
// the seat along the insertion [m], blended in over the last kInsertionPreloadTime before the
// release and out again over as long after it [s] — see ClosedLoop::InsertionPreload.
constexpr double kInsertionPreload = 0.004;
constexpr double kInsertionPreloadTime = 0.3;

struct InvalidPlan {
  std::string message;
};

std::string Mm(double meters) {
  std::ostringstream s;
  s.precision(3);
  s << meters * 1000.0 << " mm";
  return s.str();
}

std::string Num(double value) {
  std::ostringstream s;
  s.precision(4);
  s << value;
  return s.str();
}

// One plan step as the reference of the loops.
struct StepTrack {
  const planner::StepPlan* plan = nullptr;
  std::shared_ptr<const planner::Trajectory> trajectory;
  planner::PlanVariableMap variables;  // The trajectory's variables.
  double start = 0.0;
  double end = 0.0;
  std::array<int, 6> base_index{};
  std::vector<int> arm_index;
  int gripper_index = -1;
  std::vector<bool> event_done;
  // Tracking sums.
  double sum_p2 = 0.0, sum_a2 = 0.0, sum_q2 = 0.0;
  int samples = 0, arm_samples = 0;
  TrackingErrors errors;
  double max_contact = 0.0, max_grasp = 0.0;
  double wake_exposure_s = 0.0, min_wake_factor = 1.0;
  double max_wind_speed = 0.0, max_wind_drag = 0.0, min_inflow_factor = 1.0;
  // The step's first and largest robot contacts: what they were between (PhysicsWorld's words) and
  // when [s, simulated]; first_contact_time < 0 while the robot has touched nothing.
  std::string first_contact_pair, max_contact_pair;
  double first_contact_time = -1.0, max_contact_time = 0.0;
  bool checked = false;
  // Execution monitoring: the grasp slipped or failed during the step; the world at its start.
  bool slipped = false;
  bool grasp_failed = false;
  std::optional<WorldObservation> monitor_start;
  // The articulated objects' link poses at the same time: (object, link) -> X_WL.
  std::map<std::pair<std::string, std::string>, Eigen::Isometry3d> monitor_links;
  // The planned end-effector position at the step's attach event (picks only).
  std::optional<Eigen::Vector3d> p_WE_planned_attach;
  // The reference offset (see ClosedLoop::ReferenceOffset): from offset_start (world) at the step's
  // start to its end value — offset_end_W, or the grasp offset carried in the hand frame.
  Eigen::Vector3d offset_start_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d offset_end_W = Eigen::Vector3d::Zero();
  bool offset_end_in_hand = false;
  // A straight place into a container with a seat frame: the insertion preload (world axes, its
  // length kInsertionPreload) and the release time [s, simulated].
  std::optional<Eigen::Vector3d> preload_W;
  double release_time = 0.0;
};

// Quintic blend 0 → 1 over τ ∈ [0, 1] with zero rate and acceleration at both ends: s, ds/dτ, d²s/dτ².
Eigen::Vector3d Blend(double tau) {
  tau = std::clamp(tau, 0.0, 1.0);
  const double t2 = tau * tau, t3 = t2 * tau;
  return {t3 * (10.0 - 15.0 * tau + 6.0 * t2), 30.0 * t2 * (1.0 - 2.0 * tau + t2),
          60.0 * tau * (1.0 - 3.0 * tau + 2.0 * t2)};
}

// The base's roll, pitch and yaw knots made continuous: a planner may report the same attitude as
// +π at one knot and −π at the next (the light-bulb task's inverted flight sits exactly there), and
// interpolated as written that reference would turn the vehicle a whole turn between two knots. Each
// angle is shifted by the multiple of 2π that puts it within π of the previous knot's: the same
// rotation at every knot, the short way between them. Returns `trajectory` itself when nothing moved.
// The allocation method of a task's simulation options (one of planner::kAllocationMethodNames).
control::AllocationMethod AllocationMethodNamed(const std::string& name) {
  for (const control::AllocationMethod method :
       {control::AllocationMethod::kPseudoInverse, control::AllocationMethod::kNullspace,
        control::AllocationMethod::kDownwashAware}) {
    if (name == control::AllocationMethodName(method)) return method;
  }
  throw std::invalid_argument("unknown allocation method \"" + name + "\"");
}

std::shared_ptr<const planner::Trajectory> WithContinuousBaseAngles(
    std::shared_ptr<const planner::Trajectory> trajectory, const std::array<int, 6>& base_index) {
  std::vector<Eigen::VectorXd> positions = trajectory->knot_positions();
  bool changed = false;
  for (std::size_t k = 1; k < positions.size(); ++k) {
    for (int b = 3; b < 6; ++b) {
      const int v = base_index[b];
      const double turns = std::round((positions[k - 1][v] - positions[k][v]) / (2.0 * M_PI));
      if (turns != 0.0) {
        positions[k][v] += 2.0 * M_PI * turns;
        changed = true;
      }
    }
  }
  if (!changed) return trajectory;
  return std::make_shared<planner::Trajectory>(trajectory->knot_times(), std::move(positions),
                                               trajectory->knot_velocities(),
                                               trajectory->variable_names());
}

// Accumulates squared errors into TrackingErrors.
void AddSample(double e_p, double e_a, const Eigen::VectorXd& e_q, StepTrack* track,
               TrackingErrors* overall, double* overall_sums) {
  auto add = [&](TrackingErrors* t, double* sp, double* sa, double* sq, int* n, int* nq) {
    *sp += e_p * e_p;
    *sa += e_a * e_a;
    *sq += e_q.squaredNorm();
    *n += 1;
    *nq += static_cast<int>(e_q.size());
    t->position_max_m = std::max(t->position_max_m, e_p);
    t->attitude_max_rad = std::max(t->attitude_max_rad, e_a);
    if (e_q.size() > 0) t->arm_max_rad = std::max(t->arm_max_rad, e_q.cwiseAbs().maxCoeff());
    t->samples = *n;
    t->position_rmse_m = std::sqrt(*sp / *n);
    t->attitude_rmse_rad = std::sqrt(*sa / *n);
    t->arm_rmse_rad = *nq > 0 ? std::sqrt(*sq / *nq) : 0.0;
  };
  add(&track->errors, &track->sum_p2, &track->sum_a2, &track->sum_q2, &track->samples,
      &track->arm_samples);
  int n = overall->samples;
  int nq = static_cast<int>(overall_sums[3]);
  add(overall, &overall_sums[0], &overall_sums[1], &overall_sums[2], &n, &nq);
  overall_sums[3] = nq;
}

class ClosedLoop {
 public:
  ClosedLoop(const planner::Task& task, const planner::PlanResult& plan,
             const SimulationContext& context)
      : task_(task), plan_(plan), context_(context), options_(context.options),
        rng_(task.simulation.seed) {}

  SimulationResult Run() {
    const Clock::time_point wall_start = Clock::now();
    result_.seed = task_.simulation.seed;
    result_.noise = task_.simulation.noise;
    result_.delay_s = task_.simulation.delay_s;
    result_.physics_step_s = task_.simulation.physics_step_s;
    result_.wind_velocity = task_.simulation.wind_velocity.has_value();
    try {
      SetUp();
    } catch (const InvalidPlan& e) {
      result_.status = SimulationStatus::kInvalidPlan;
      result_.message = e.message;
      return result_;
    } catch (const std::exception& e) {
      result_.status = SimulationStatus::kInvalidTask;
      result_.message = e.what();
      return result_;
    }
    Loop();
    Finish();
    result_.wall_time_s = std::chrono::duration<double>(Clock::now() - wall_start).count();
    result_.real_time_factor =
        result_.wall_time_s > 0.0 ? result_.simulated_time_s / result_.wall_time_s : 0.0;
    return result_;
  }

 private:
  void SetUp() {
    const planner::SimulationOptions& so = task_.simulation;
    if (!(so.physics_step_s > 0.0) || !std::isfinite(so.physics_step_s) || !(so.delay_s >= 0.0) ||
        !std::isfinite(so.delay_s) || !(so.duration_margin_s >= 0.0) ||
        !std::isfinite(so.duration_margin_s) || !so.wind_W.allFinite()) {
      throw std::invalid_argument("simulation options out of range");
    }
    if (plan_.steps.size() != task_.steps.size()) {
      throw InvalidPlan{"the plan has " + std::to_string(plan_.steps.size()) +
                        " steps, the task " + std::to_string(task_.steps.size())};
    }
    PhysicsOptions physics_options = options_.physics;
    physics_options.step_s = so.physics_step_s;
    physics_options.wind_W = so.wind_W;
    physics_options.downwash = so.downwash;
    // Disturbances and mismatch act on the physics only: the controllers below are built from
    // physics_->platform(), the nominal model.
    physics_options.wind_velocity = so.wind_velocity;
    physics_options.mismatch = so.mismatch;
    physics_options.degraded_generator = so.degraded_generator;
    if (!std::isfinite(so.noise_scale) || so.noise_scale < 0.0) {
      throw std::invalid_argument("the noise scale must be finite and >= 0");
    }
    faults_ = so.faults;
    fault_done_.assign(faults_.size(), false);
    scene_ = planner::InstantiateScene(task_);
    const planner::WorkspaceBox workspace = planner::TaskWorkspace(task_, scene_.start.objects);
    physics_options.runaway_centre_W = 0.5 * (workspace.min_W + workspace.max_W);
    physics_ = std::make_unique<PhysicsWorld>(scene_, physics_options);
    const control::PlatformModel& platform = physics_->platform();
    control::VehicleControllerOptions vehicle_options = options_.vehicle;
    vehicle_options.allocation.method = AllocationMethodNamed(so.allocation);
    vehicle_ = std::make_unique<control::VehicleController>(platform, vehicle_options);
    vehicle_ws_ = std::make_unique<control::VehicleControllerWorkspace>(vehicle_->MakeWorkspace());
    arm_ = std::make_unique<control::ArmController>(platform, options_.arm);
    arm_ws_ = arm_->MakeWorkspace();
    for (int i = 0; i < kNumGenerators; ++i) {
      gimbals_.emplace_back(platform, i, options_.gimbal);
      gimbal_ws_.push_back(gimbals_.back().MakeWorkspace());
    }
    const int n_arm = platform.num_arm_joints();
    std::vector<std::string> arm_names;
    for (const control::ArmBody& b : platform.arm()) arm_names.push_back(b.joint_name);

    arm_names_ = arm_names;
    // Steps: the planned prefix.
    double t = 0.0;
    for (std::size_t k = 0; k < plan_.steps.size(); ++k) {
      const planner::StepPlan& sp = plan_.steps[k];
      if (sp.status != planner::PlanStatus::kSuccess) break;
      steps_.push_back(task_.steps[k]);
      task_step_of_.push_back(static_cast<int>(k));
      tracks_.push_back(MakeTrack(sp, static_cast<int>(k), t));
      t = tracks_.back().end;
    }
    total_time_ = t + so.duration_margin_s;
    for (std::size_t k = 0; k < tracks_.size(); ++k) SetInsertionPreload(k, &tracks_[k]);
    q_ = Eigen::VectorXd::Zero(tracks_.empty() ? 1 : 1);
    q_arm_ = Eigen::VectorXd::Zero(n_arm);
    q_true_ = Eigen::VectorXd::Zero(n_arm);
    v_true_ = Eigen::VectorXd::Zero(n_arm);
    v_arm_ = Eigen::VectorXd::Zero(n_arm);
    q_arm_ref_ = Eigen::VectorXd::Zero(n_arm);
    v_arm_ref_ = Eigen::VectorXd::Zero(n_arm);
    a_arm_ref_ = Eigen::VectorXd::Zero(n_arm);
    object_q_ = Eigen::VectorXd::Zero(static_cast<int>(physics_->object_joint_names().size()));

    // Time series columns.
    TimeSeries& ts = result_.timeseries;
    ts.rate_hz = options_.record_rate_hz;
    ts.columns = {"t",       "step", "ref_x", "ref_y", "ref_z", "ref_roll", "ref_pitch",
                  "ref_yaw", "x",    "y",     "z",     "roll",  "pitch",    "yaw"};
    for (int j = 0; j < n_arm; ++j) ts.columns.push_back("ref_arm_" + std::to_string(j + 1));
    for (int j = 0; j < n_arm; ++j) ts.columns.push_back("arm_" + std::to_string(j + 1));
    for (const char* prefix : {"T_", "alpha_", "beta_"}) {
      for (int i = 0; i < kNumGenerators; ++i) ts.columns.push_back(prefix + std::to_string(i + 1));
    }
    for (const std::string& name : physics_->object_joint_names()) ts.columns.push_back(name);
    row_.assign(ts.columns.size(), 0.0);
    const int rows = static_cast<int>(total_time_ * ts.rate_hz) + 2;
    ts.data.reserve(static_cast<std::size_t>(rows) * ts.columns.size());
  }

  // The track of plan step `sp` (flown as steps_[k]) starting at simulated time `start`.
  StepTrack MakeTrack(const planner::StepPlan& sp, int k, double start) const {
    const std::vector<std::string>& arm_names = arm_names_;
    {
      if (!sp.trajectory) throw InvalidPlan{"step " + std::to_string(k) + " has no trajectory"};
      StepTrack track;
      track.plan = &sp;
      track.trajectory = std::make_shared<planner::Trajectory>(*sp.trajectory);
      track.variables = scene_.MapPlanVariables(sp.trajectory->variable_names());
      if (track.variables.num_variables() != sp.trajectory->num_variables()) {
        throw InvalidPlan{"step " + std::to_string(k) + " names " +
                          std::to_string(track.variables.num_variables()) + " joints for " +
                          std::to_string(sp.trajectory->num_variables()) + " trajectory variables"};
      }
      for (int b = 0; b < 6; ++b) {
        track.base_index[b] = track.variables.base_variables()[b];
        if (track.base_index[b] < 0) {
          throw InvalidPlan{"step " + std::to_string(k) + " has no variable '" +
                            planner::kVirtualBaseJointNames[b] + "'"};
        }
      }
      track.trajectory = WithContinuousBaseAngles(track.trajectory, track.base_index);
      for (const std::string& a : arm_names) {
        const int index = track.variables.Find(a);
        if (index < 0) throw InvalidPlan{"step " + std::to_string(k) + " has no variable '" + a + "'"};
        track.arm_index.push_back(index);
      }
      track.gripper_index = track.variables.Find(scene_.robot.gripper_joint);
      for (const planner::StepEvent& e : sp.events) {
        if (!std::isfinite(e.time_s)) throw InvalidPlan{"step " + std::to_string(k) + ": a non-finite event time"};
      }
      track.event_done.assign(sp.events.size(), false);
      track.start = start;
      track.end = start + track.trajectory->duration();
      // The planned end-effector position at a pick's attach event (robot forward kinematics at
      // the planned configuration): the measured grasp frame is compared with it when the pick
      // starts.
      const std::shared_ptr<const planner::Model>& robot_model = scene_.robot.model;
      const std::optional<int> ee_link = robot_model->FindLink(scene_.robot.end_effector_link);
      if (ee_link) {
        planner::KinematicsData fk = planner::MakeKinematicsData(*robot_model);
        for (const planner::StepEvent& e : sp.events) {
          if (e.kind != planner::StepEvent::Kind::kAttach) continue;
          const int n = track.trajectory->num_variables();
          Eigen::VectorXd q(n), qd(n), qdd(n);
          track.trajectory->Evaluate(std::clamp(e.time_s, 0.0, track.trajectory->duration()), q, qd, qdd);
          Eigen::Matrix<double, 6, 1> base;
          for (int b = 0; b < 6; ++b) base[b] = q[track.base_index[b]];
          Eigen::VectorXd q_robot = robot_model->HomePositions();
          track.variables.Apply(q, nullptr, &q_robot, nullptr);
          planner::CalcForwardKinematics(*robot_model, planner::PoseFromBaseConfiguration(base), q_robot, &fk);
          track.p_WE_planned_attach = fk.X_WL[*ee_link].translation();
        }
      }
      return track;
    }
  }

  // The reference at time t: step k's trajectory (clamped), or the last step's end.
  int StepAt(double t) const {
    for (int k = 0; k < static_cast<int>(tracks_.size()); ++k) {
      if (t < tracks_[k].end) return k;
    }
    return static_cast<int>(tracks_.size()) - 1;
  }

  void EvaluateReference(double t) {
    // The loops at one tick (vehicle, arm, recording) share one evaluation.
    if (t == reference_time_ && physics_->time_s() == reference_physics_time_) return;
    reference_time_ = t;
    reference_physics_time_ = physics_->time_s();
    const int k = StepAt(t);
    base_ref_.setZero();
    if (k < 0) {
      // No planned step: hover at the start.
      const Eigen::Matrix<double, 6, 1> base = planner::BaseConfigurationFromPose(task_.start.X_WB);
      base_ref_.col(0) = base;
      reference_ = control::VehicleReferenceFromVirtualJoints(base_ref_.col(0), base_ref_.col(1),
                                                            base_ref_.col(2));
      return;
    }
    StepTrack& track = tracks_[k];
    const int n = track.trajectory->num_variables();
    if (ref_q_.size() != n) {
      ref_q_.resize(n);
      ref_qd_.resize(n);
      ref_qdd_.resize(n);
    }
    track.trajectory->Evaluate(std::clamp(t - track.start, 0.0, track.trajectory->duration()), ref_q_,
                               ref_qd_, ref_qdd_);
    if (t >= track.end) {
      ref_qd_.setZero();
      ref_qdd_.setZero();
    }
    for (int b = 0; b < 6; ++b) {
      base_ref_(b, 0) = ref_q_[track.base_index[b]];
      base_ref_(b, 1) = ref_qd_[track.base_index[b]];
      base_ref_(b, 2) = ref_qdd_[track.base_index[b]];
    }
    for (int j = 0; j < static_cast<int>(track.arm_index.size()); ++j) {
      q_arm_ref_[j] = ref_q_[track.arm_index[j]];
      v_arm_ref_[j] = ref_qd_[track.arm_index[j]];
      a_arm_ref_[j] = ref_qdd_[track.arm_index[j]];
    }
    if (track.gripper_index >= 0) gripper_ref_ = ref_q_[track.gripper_index];
    Eigen::Matrix3d offset = ReferenceOffset(track, t) + InsertionPreload(track, t);
    if (k > 0) offset += InsertionPreload(tracks_[k - 1], t);  // a release at the step's very end
    base_ref_.topRows<3>() += offset;
    reference_ = control::VehicleReferenceFromVirtualJoints(base_ref_.col(0), base_ref_.col(1),
                                                            base_ref_.col(2));
  }

  // The plan's world is the planner's: an object that physically ended elsewhere than planned (a
  // drawer a few millimetres short) and a grasp closed a few millimetres off the grasp frame (the
  // hand's tracking error at that moment) make the planned chain wrong by that much. As a real system
  // does with the object's measured pose, the base reference is shifted by the measured offset,
  // blended in over each step (quintic, no jump in position, speed or acceleration):
  //   pick: to the measured grasp frame minus the planned end-effector position at the attach event;
  //   steps holding an object (move_joint, place): to the grasp offset (end effector minus grasp
  //   frame when the gripper closed), carried in the hand's frame — the object then ends where
  //   planned (the door angle, the drawer extension, the placed pose);
  //   anything else: back to zero.
  // Columns of the result: offset, its rate and acceleration [m, m/s, m/s²], world axes.
  Eigen::Matrix3d ReferenceOffset(const StepTrack& track, double t) const {
    const Eigen::Vector3d end =
        track.offset_end_in_hand ? Eigen::Vector3d(HandRotation() * grasp_offset_E_) : track.offset_end_W;
    const double duration = std::max(track.end - track.start, 1e-3);
    const Eigen::Vector3d b = Blend((t - track.start) / duration);
    const Eigen::Vector3d change = end - track.offset_start_W;
    Eigen::Matrix3d out;
    out.col(0) = track.offset_start_W + b[0] * change;
    out.col(1) = b[1] / duration * change;
    out.col(2) = b[2] / (duration * duration) * change;
    return out;
  }

  // A straight place into a container link L that declares a seat frame L_seat (the bulb into its
  // socket): the plan's reference ends exactly at the seat, where the socket's contact stops the
  // object, and the vehicle trails its reference by a millimetre or two (the funnel of the socket's
  // mouth, guiding the screw onto the axis, slows it too): released there, the bulb would end short
  // of its seat. As a real insertion does (an impedance with a set point behind the contact), the
  // reference is carried kInsertionPreload past the seat along the insertion over the last
  // kInsertionPreloadTime before the release, so the object is pressed onto the contact when the
  // gripper lets go (the position loop's stiffness m·K2 ≈ 23 N/m: ≈ 0.1 N), and brought back over
  // as long after it. The success check is unchanged: the object's root within the step's tolerance
  // of its target on the simulated state.
  void SetInsertionPreload(std::size_t k, StepTrack* track) const {
    const auto* place = std::get_if<planner::PlaceStep>(&steps_[k]);
    if (!place || !place->straight || !place->release || !place->into_object) return;
    const std::string link = place->into_link.value_or("");
    try {
      physics_->ObjectLinkPose(*place->into_object, link + "_seat");
    } catch (const std::invalid_argument&) {
      return;  // no seat: the object rests by contact, nothing to press it onto
    }
    for (const planner::StepEvent& e : track->plan->events) {
      if (e.kind != planner::StepEvent::Kind::kDetach) continue;
      const Eigen::Isometry3d& X_target =
          track->plan->target_object_pose ? *track->plan->target_object_pose : place->X_WO;
      // The planner feeds the object along its own −z into place (PlanPlace's straight segment).
      track->preload_W = -kInsertionPreload * X_target.linear().col(2);
      track->release_time = track->start + e.time_s;
    }
  }

  // The preload's offset, rate and acceleration at t (columns; zero outside the blend).
  Eigen::Matrix3d InsertionPreload(const StepTrack& track, double t) const {
    Eigen::Matrix3d out = Eigen::Matrix3d::Zero();
    if (!track.preload_W) return out;
    const double T = kInsertionPreloadTime;
    const double since = t - (track.release_time - T);
    if (since <= 0.0 || since >= 2.0 * T) return out;
    // In over [release − T, release], out over [release, release + T].
    const bool in = since < T;
    const Eigen::Vector3d b = Blend(in ? since / T : 2.0 - since / T);
    const double sign = in ? 1.0 : -1.0;
    out.col(0) = b[0] * *track.preload_W;
    out.col(1) = sign * b[1] / T * *track.preload_W;
    out.col(2) = b[2] / (T * T) * *track.preload_W;
    return out;
  }

  Eigen::Matrix3d HandRotation() const { return physics_->RobotLinkPose(scene_.robot.end_effector_link).linear(); }

  // Sets step k's offset blend when it starts (see ReferenceOffset).
  void BeginStep(int k) {
    if (k == offset_step_) return;
    Eigen::Vector3d start = Eigen::Vector3d::Zero();
    if (offset_step_ >= 0) start = ReferenceOffset(tracks_[offset_step_], tracks_[offset_step_].end).col(0);
    offset_step_ = k;
    StepTrack& track = tracks_[k];
    track.offset_start_W = start;
    track.offset_end_W.setZero();
    track.offset_end_in_hand = false;
    if (track.p_WE_planned_attach) {
      for (const planner::StepEvent& e : track.plan->events) {
        if (e.kind != planner::StepEvent::Kind::kAttach) continue;
        try {
          const Eigen::Vector3d p_W_grasp = (physics_->ObjectLinkPose(e.object, e.link) * GraspFrameOf(k, e)).translation();
          const Eigen::Vector3d offset = p_W_grasp - *track.p_WE_planned_attach;
          // A grasp frame far from where it was planned means a different world, not a correction.
          if (offset.norm() <= kMaxReferenceOffset) track.offset_end_W = offset;
        } catch (const std::invalid_argument&) {
        }
      }
    } else if (!track.plan->held_object.empty() &&
               std::get_if<planner::ReleaseStep>(&steps_[k]) == nullptr) {
      track.offset_end_in_hand = true;
    }
  }

  Eigen::Isometry3d GraspFrameOf(int k, const planner::StepEvent& event) const {
    if (const auto* pick = std::get_if<planner::PickStep>(&steps_[k])) {
      if (pick->X_LE) return *pick->X_LE;
    }
    return physics_->GraspFrame(event.object, event.link);
  }

  double Noise(double sigma) {
    if (!task_.simulation.noise || sigma <= 0.0) return 0.0;
    const double scaled = sigma * task_.simulation.noise_scale;
    if (scaled <= 0.0) return 0.0;
    return scaled * normal_(rng_);
  }
  Eigen::Vector3d Noise3(double sigma) { return {Noise(sigma), Noise(sigma), Noise(sigma)}; }

  void SampleMocap() {
    const Eigen::Isometry3d X_WB = physics_->BasePose();
    measured_.p_WB = X_WB.translation() + Noise3(options_.position_noise_m);
    measured_.R_WB = X_WB.linear() * planner::ExpSO3(Noise3(options_.attitude_noise_rad));
    measured_.v_WB = physics_->BaseVelocity() + Noise3(options_.velocity_noise_m_s);
    measured_.w_BB = physics_->BaseAngularVelocity() + Noise3(options_.angular_velocity_noise_rad_s);
  }

  void MeasureArm() {
    physics_->ArmState(q_arm_, v_arm_);
    for (int j = 0; j < q_arm_.size(); ++j) q_arm_[j] += Noise(options_.encoder_noise_rad);
  }

  void FireEvents(double t) {
    for (std::size_t k = 0; k < tracks_.size(); ++k) {
      if (t + 1e-12 < tracks_[k].start) break;
      FireEventsOf(static_cast<int>(k), t);
    }
  }

  // The events of track k due at time t.
  void FireEventsOf(int k, double t) {
    StepTrack& track = tracks_[k];
    for (std::size_t e = 0; e < track.plan->events.size(); ++e) {
      if (track.event_done[e]) continue;
      const planner::StepEvent& event = track.plan->events[e];
      if (t + 1e-12 < track.start + event.time_s) continue;
      track.event_done[e] = true;
      Fire(track, event);
    }
  }

  void Fire(StepTrack& track, const planner::StepEvent& event) {
    const int k = static_cast<int>(&track - tracks_.data());
    switch (event.kind) {
      case planner::StepEvent::Kind::kAttach: {
        const Eigen::Isometry3d X_LE = GraspFrameOf(k, event);
        if (physics_->holding()) physics_->Release();
        const GraspOutcome outcome =
            physics_->Grasp(event.object, event.link, X_LE, options_.grasp_position_tolerance_m,
                            options_.grasp_orientation_tolerance_rad);
        grasp_offset_E_.setZero();
        if (outcome.grasped) {
          // The integrators hold the free-flight biases now; while the object is held they also take
          // up its load (a drawer's friction, a toy's weight). Kept to be restored at the release.
          free_flight_integrals_ = {vehicle_ws_->position_integral, vehicle_ws_->attitude_integral};
          const Eigen::Isometry3d X_WE = physics_->RobotLinkPose(scene_.robot.end_effector_link);
          const Eigen::Vector3d p_W_grasp = (physics_->ObjectLinkPose(event.object, event.link) * X_LE).translation();
          grasp_offset_E_ = X_WE.linear().transpose() * (X_WE.translation() - p_W_grasp);
        }
        if (outcome.grasped) {
          held_link_ = event.link;
        } else {
          track.grasp_failed = true;
        }
        grasp_messages_[k] = outcome.grasped
                                 ? "grasped '" + event.object + "/" + event.link + "' " +
                                       Mm(outcome.position_error_m) + ", " +
                                       Num(outcome.orientation_error_rad) + " rad from its grasp frame"
                                 : "not grasped: " + outcome.message;
        break;
      }
      case planner::StepEvent::Kind::kDetach: {
        const std::string object = physics_->held_object().empty() ? event.object : physics_->held_object();
        if (physics_->holding() && free_flight_integrals_) {
          // Bumpless release: the load the integrators took up while holding goes with the object.
          vehicle_ws_->position_integral = free_flight_integrals_->first;
          vehicle_ws_->attitude_integral = free_flight_integrals_->second;
          free_flight_integrals_.reset();
        }
        physics_->Release();
        const std::size_t slash = event.link.find('/');
        if (slash == std::string::npos || object.empty()) break;
        const std::string container = event.link.substr(0, slash);
        const std::string link = event.link.substr(slash + 1);
        // A container link with a seat frame holds what is released at the seat (a screwed-in bulb).
        try {
          const Eigen::Isometry3d X_W_seat = physics_->ObjectLinkPose(container, link + "_seat");
          const Eigen::Isometry3d X_WO = physics_->ObjectLinkPose(object);
          const double position_error = (X_WO.translation() - X_W_seat.translation()).norm();
          const double angle = Eigen::AngleAxisd(X_WO.linear().transpose() * X_W_seat.linear()).angle();
          const double tolerance = track.plan->target_tolerance > 0.0 ? track.plan->target_tolerance
                                                                      : planner::kDefaultPositionTolerance;
          if (position_error <= tolerance && angle <= OrientationTolerance(k)) {
            physics_->Seat(object, container, link);
            seat_messages_[k] = "seated in '" + event.link + "' " + Mm(position_error) + " from the seat";
          } else {
            seat_messages_[k] = "not seated in '" + event.link + "': " + Mm(position_error) + ", " +
                                Num(angle) + " rad from the seat";
          }
        } catch (const std::invalid_argument&) {
          // No seat frame: the object rests by contact.
        }
        break;
      }
      case planner::StepEvent::Kind::kGripperClose:
      case planner::StepEvent::Kind::kGripperOpen:
        break;  // the gripper follows the trajectory's gripper variable
    }
  }

  // Whether "<object>/<joint>" names a continuous joint of a scene object's model.
  bool IsContinuousJoint(const std::string& object_joint) const {
    const std::size_t slash = object_joint.find('/');
    if (slash == std::string::npos) return false;
    const planner::SceneObject* object = task_.FindObject(object_joint.substr(0, slash));
    if (object == nullptr || !object->model) return false;
    const std::optional<int> joint = object->model->FindJoint(object_joint.substr(slash + 1));
    return joint && object->model->joint(*joint).type == planner::JointType::kContinuous;
  }

  double OrientationTolerance(int k) const {
    if (const auto* place = std::get_if<planner::PlaceStep>(&steps_[k])) {
      return place->tolerance.orientation;
    }
    return planner::kDefaultOrientationTolerance;
  }

  void UpdateContactExclusion(int k) {
    if (k == exclusion_step_ || k < 0) return;
    exclusion_step_ = k;
    const planner::StepPlan& sp = *tracks_[k].plan;
    std::string object = sp.held_object, link = sp.held_link;
    for (const planner::StepEvent& e : sp.events) {
      if (e.kind == planner::StepEvent::Kind::kAttach) {
        object = e.object;
        link = e.link;
      }
    }
    try {
      physics_->SetHandContactExclusion(object, link);
    } catch (const std::invalid_argument&) {
      physics_->SetHandContactExclusion("", "");
    }
  }

  void CheckStep(int k) {
    StepTrack& track = tracks_[k];
    track.checked = true;
    StepSimulation& s = step_results_[k];
    const planner::StepPlan& sp = *track.plan;
    const planner::Step& step = steps_[k];
    std::string message;
    bool success = true;
    if (const auto* pick = std::get_if<planner::PickStep>(&step)) {
      success = physics_->holding() && physics_->held_object() == pick->object;
      s.checked = "held";
      message = grasp_messages_.count(k) ? grasp_messages_[k] : "no grasp event";
      if (!success && grasp_messages_.count(k) && physics_->held_object() != pick->object) {
        message += "; not held at the step's end";
      }
    } else if (std::get_if<planner::MoveJointStep>(&step)) {
      const std::optional<double> value = physics_->ObjectJoint(sp.target_joint);
      s.checked = sp.target_joint;
      s.target = sp.target_joint_value;
      s.tolerance = sp.target_tolerance;
      if (!value) {
        success = false;
        message = "no simulated joint '" + sp.target_joint + "'";
      } else {
        s.measured = *value;
        s.error = std::abs(*value - sp.target_joint_value);
        if (IsContinuousJoint(sp.target_joint)) {
          // An angle: a whole turn away is on target.
          s.error = std::abs(std::remainder(*value - sp.target_joint_value, 2.0 * M_PI));
        }
        success = s.error <= sp.target_tolerance;
        message = sp.target_joint + " = " + Num(*value) + " (target " + Num(sp.target_joint_value) +
                  ", error " + Num(s.error) + ", tolerance " + Num(sp.target_tolerance) + ")";
      }
    } else if (const auto* place = std::get_if<planner::PlaceStep>(&step)) {
      const Eigen::Isometry3d X_WO = physics_->ObjectLinkPose(place->object);
      const Eigen::Isometry3d& X_target = sp.target_object_pose ? *sp.target_object_pose : place->X_WO;
      s.checked = "object_position";
      s.error = (X_WO.translation() - X_target.translation()).norm();
      s.tolerance = place->tolerance.position;
      s.measured = s.error;
      const double angle = Eigen::AngleAxisd(X_WO.linear().transpose() * X_target.linear()).angle();
      success = s.error <= place->tolerance.position && angle <= place->tolerance.orientation;
      message = "'" + place->object + "' " + Mm(s.error) + " and " + Num(angle) +
                " rad from its target (tolerance " + Mm(place->tolerance.position) + ", " +
                Num(place->tolerance.orientation) + " rad)";
      if (place->release && physics_->holding()) {
        success = false;
        message += "; still held";
      }
      if (seat_messages_.count(k)) message += "; " + seat_messages_[k];
    } else if (std::get_if<planner::ReleaseStep>(&step)) {
      success = !physics_->holding();
      s.checked = "released";
      message = success ? "released" : "still held";
    } else if (const auto* go = std::get_if<planner::GotoStep>(&step)) {
      // The base against the trajectory's final pose.
      EvaluateReference(track.end);
      const Eigen::Isometry3d X_WB = physics_->BasePose();
      s.checked = "base_position";
      s.error = (X_WB.translation() - reference_.p_WB).norm();
      s.tolerance = go->tolerance.position;
      s.measured = s.error;
      const double angle = Eigen::AngleAxisd(X_WB.linear().transpose() * reference_.R_WB).angle();
      success = s.error <= go->tolerance.position && angle <= go->tolerance.orientation;
      message = "base " + Mm(s.error) + " and " + Num(angle) + " rad from the goal (tolerance " +
                Mm(go->tolerance.position) + ", " + Num(go->tolerance.orientation) + " rad)";
    }
    s.success = success;
    s.message = message;
  }

  void Record(double t, int k) {
    const Eigen::Isometry3d X_WB = physics_->BasePose();
    const Eigen::Matrix<double, 6, 1> measured = planner::BaseConfigurationFromPose(X_WB, base_ref_.col(0));
    Eigen::VectorXd& q_true = q_true_;
    physics_->ArmState(q_true_, v_true_);
    physics_->ObjectJointValues(object_q_);
    int c = 0;
    row_[c++] = t;
    row_[c++] = k;
    for (int b = 0; b < 6; ++b) row_[c++] = base_ref_(b, 0);
    for (int b = 0; b < 6; ++b) row_[c++] = measured[b];
    for (int j = 0; j < q_arm_.size(); ++j) row_[c++] = q_arm_ref_[j];
    for (int j = 0; j < q_arm_.size(); ++j) row_[c++] = q_true[j];
    for (int i = 0; i < kNumGenerators; ++i) row_[c++] = physics_->GeneratorThrust(i);
    // Columns α_1..α_4 then β_1..β_4, from one reading of each gimbal.
    for (int i = 0; i < kNumGenerators; ++i) {
      const GimbalState g = physics_->Gimbal(i);
      row_[c + i] = g.alpha;
      row_[c + kNumGenerators + i] = g.beta;
    }
    c += 2 * kNumGenerators;
    for (int j = 0; j < object_q_.size(); ++j) row_[c++] = object_q_[j];
    result_.timeseries.data.insert(result_.timeseries.data.end(), row_.begin(), row_.end());
    if (k >= 0) {
      const double e_p = (reference_.p_WB - X_WB.translation()).norm();
      const double e_a = Eigen::AngleAxisd(reference_.R_WB.transpose() * X_WB.linear()).angle();
      const Eigen::VectorXd e_q = q_arm_ref_ - q_true;
      AddSample(e_p, e_a, e_q, &tracks_[k], &result_.tracking, overall_sums_);
      if (e_p > options_.max_position_error_m) {
        Diverge("runaway: the base is " + Num(e_p) + " m from its reference at t = " + Num(t) + " s");
      }
    }
  }

  void Diverge(const std::string& message) {
    if (result_.status == SimulationStatus::kDiverged) return;
    result_.status = SimulationStatus::kDiverged;
    result_.message = message;
  }

  void Loop() {
    const double h = task_.simulation.physics_step_s;
    auto every = [h](double rate) { return std::max(1, static_cast<int>(std::lround(1.0 / (rate * h)))); };
    const int hl_every = every(options_.high_level_rate_hz);
    const int ll_every = every(options_.low_level_rate_hz);
    const int arm_every = every(options_.arm_rate_hz);
    const int mocap_every = every(options_.mocap_rate_hz);
    const int record_every = every(options_.record_rate_hz);
    result_.timeseries.rate_hz = 1.0 / (record_every * h);
    const int delay_ticks = static_cast<int>(std::lround(task_.simulation.delay_s / h));
    const long total_ticks = static_cast<long>(std::ceil(total_time_ / h - 1e-9));
    step_results_.resize(tracks_.size());

    // Start hovering: the controller's first command is already flying (delay queue filled, motors spun
    // up to it).
    EvaluateReference(0.0);
    SampleMocap();
    MeasureArm();
    control::VehicleCommand command =
        vehicle_->Update(measured_, reference_, q_arm_, hl_every * h, vehicle_ws_.get());
    control::GeneratorCommands active = command.generators;
    std::deque<std::pair<long, control::GeneratorCommands>> pending;
    for (int i = 0; i < kNumGenerators; ++i) {
      control::GimbalOutput out;
      control::GimbalWorkspace ws = gimbals_[i].MakeWorkspace();
      gimbals_[i].Update(active[i], GimbalMeasurementOf(i), ll_every * h, &ws, &out);
      physics_->SetMotorThrusts(i, out.motor_thrust);
    }
    physics_->SetGripperTarget(gripper_ref_);

    double next_progress = 1.0;
    long total = total_ticks;
    for (long n = 0;; ++n) {
      if (n >= total && !FlyOn(n * h, h, &total)) break;
      const double t = n * h;
      int k = StepAt(t);
      if (k >= 0 && executing()) {
        // Steps that ended are checked first: the checkpoint may replace the steps from k on.
        for (int j = 0; j < static_cast<int>(tracks_.size()); ++j) {
          if (!tracks_[j].checked && t >= tracks_[j].end - 1e-12 && j < k) {
            FireEventsOf(j, t);  // an event at the step's very end (a handle's attach) comes first
            CheckStep(j);
            if (!Checkpointed(j, t, false, "")) {
              stopped_ = true;
              break;
            }
          }
        }
        if (stopped_) break;
        total = static_cast<long>(std::ceil(total_time_ / h - 1e-9));
        k = StepAt(t);
        // The monitor compares with the world as the step found it (before a fault acts).
        if (k >= 0 && k != started_step_) StartMonitor(&tracks_[k], t);
      }
      if (k >= 0 && k != started_step_) {
        started_step_ = k;
        if (context_.on_step_start) context_.on_step_start(k, task_step_of_[k], t);
      }
      if (!faults_.empty() && k >= 0) StartStepFaults(k, t);
      if (k >= 0) {
        UpdateContactExclusion(k);
        BeginStep(k);
        FireEvents(t);
        // Step ends: check the previous steps once.
        for (int j = 0; j < static_cast<int>(tracks_.size()); ++j) {
          if (!tracks_[j].checked && t >= tracks_[j].end - 1e-12 && j < k) CheckStep(j);
        }
      }
      if (n % mocap_every == 0) SampleMocap();
      if (n % hl_every == 0) {
        EvaluateReference(t);
        MeasureArm();
        if (!measured_.p_WB.allFinite() || !measured_.R_WB.allFinite() ||
            !measured_.v_WB.allFinite() || !measured_.w_BB.allFinite()) {
          Diverge("the measured state is not finite at t = " + Num(t) + " s");
          break;
        }
        command = vehicle_->Update(measured_, reference_, q_arm_, hl_every * h, vehicle_ws_.get());
        pending.emplace_back(n + delay_ticks, command.generators);
      }
      while (!pending.empty() && pending.front().first <= n) {
        active = pending.front().second;
        pending.pop_front();
      }
      if (n % ll_every == 0) {
        for (int i = 0; i < kNumGenerators; ++i) {
          control::GimbalOutput out;
          gimbals_[i].Update(active[i], GimbalMeasurementOf(i), ll_every * h, &gimbal_ws_[i], &out);
          physics_->SetMotorCommands(i, out.motor_thrust);
        }
      }
      if (n % arm_every == 0) {
        EvaluateReference(t);
        MeasureArm();
        const Eigen::Vector3d g_B =
            physics_->BasePose().linear().transpose() * Eigen::Vector3d(0, 0, -control::kGravity);
        arm_->Update(q_arm_, v_arm_, q_arm_ref_, v_arm_ref_, a_arm_ref_, g_B, arm_every * h,
                     &arm_ws_, &arm_out_);
        physics_->SetArmTorques(arm_out_.tau);
        physics_->SetGripperTarget(gripper_ref_);
      }
      if (n % record_every == 0) {
        EvaluateReference(t);
        Record(t, k);
        if (result_.status == SimulationStatus::kDiverged) break;
        if (executing() && k >= 0 && !tracks_[k].checked) {
          const std::string reason = Monitor(k);
          if (!reason.empty()) {
            // Cut the step short now; its check and the checkpoint come at once.
            tracks_[k].end = t;
            CheckStep(k);
            if (!Checkpointed(k, t, true, reason)) {
              stopped_ = true;
              break;
            }
            total = static_cast<long>(std::ceil(total_time_ / h - 1e-9));
          }
        }
      }
      if (!faults_.empty()) ApplyTimedFaults(t, k);
      if (!physics_->Step()) {
        Diverge("diverged: " + physics_->divergence());
        break;
      }
      result_.simulated_time_s = (n + 1) * h;
      if (k >= 0) {
        StepTrack& track = tracks_[k];
        const double contact = physics_->last_robot_contact_force();
        if (track.first_contact_time < 0.0 && contact > 0.0) {
          track.first_contact_pair = physics_->last_robot_contact_pair();
          track.first_contact_time = result_.simulated_time_s;
        }
        if (contact > track.max_contact) {
          track.max_contact = contact;
          track.max_contact_pair = physics_->last_robot_contact_pair();
          track.max_contact_time = result_.simulated_time_s;
        }
        track.max_grasp = std::max(track.max_grasp, physics_->last_grasp_force());
        if (physics_->slipped()) {
          // The grip_force fault ends with the slip it caused (the grasp slips once).
          track.slipped = true;
          physics_->SetGraspHoldingForce(std::nullopt);
          grip_until_ = -1.0;
          if (free_flight_integrals_) {
            vehicle_ws_->position_integral = free_flight_integrals_->first;
            vehicle_ws_->attitude_integral = free_flight_integrals_->second;
            free_flight_integrals_.reset();
          }
        }
        for (int i = 0; i < kNumGenerators; ++i) {
          const double factor = physics_->GeneratorWakeFactor(i);
          if (factor < kInWakeThrustFactor) track.wake_exposure_s += h;
          track.min_wake_factor = std::min(track.min_wake_factor, factor);
        }
        if (result_.wind_velocity) {
          track.max_wind_speed = std::max(track.max_wind_speed, physics_->WindVelocity().norm());
          track.max_wind_drag = std::max(track.max_wind_drag, physics_->WindDragForce().norm());
          for (int i = 0; i < kNumGenerators; ++i) {
            track.min_inflow_factor =
                std::min(track.min_inflow_factor, physics_->GeneratorInflowFactor(i));
          }
        }
      }
      if (n % 100 == 0 && context_.cancel && context_.cancel->load()) {
        result_.status = SimulationStatus::kCancelled;
        result_.message = "cancelled at t = " + Num(t) + " s";
        return;
      }
      if (context_.on_progress && result_.simulated_time_s >= next_progress) {
        context_.on_progress(result_.simulated_time_s, total_time_);
        next_progress += 1.0;
      }
    }
    // The last step is checked after the margin (the vehicle has settled); earlier ones at their end.
    if (result_.status != SimulationStatus::kDiverged && !stopped_ &&
        result_.status != SimulationStatus::kCancelled) {
      for (int j = 0; j < static_cast<int>(tracks_.size()); ++j) {
        if (tracks_[j].checked) continue;
        CheckStep(j);
      }
    }
  }

  bool executing() const { return static_cast<bool>(context_.on_checkpoint); }

  // At the end of the flight (tick count `*total` reached at time t): an execution checks its last
  // steps and asks its checkpoint, which may give more steps to fly. True when there are more
  // ticks to fly (*total updated).
  bool FlyOn(double t, double h, long* total) {
    if (!executing() || stopped_) return false;
    for (int j = 0; j < static_cast<int>(tracks_.size()); ++j) {
      if (tracks_[j].checked) continue;
      CheckStep(j);
      if (!Checkpointed(j, t, false, "")) {
        stopped_ = true;
        return false;
      }
    }
    *total = static_cast<long>(std::ceil(total_time_ / h - 1e-9));
    return static_cast<long>(std::lround(t / h)) < *total;
  }

  // The monitor's reference for a step: the world now and the articulated objects' link poses.
  void StartMonitor(StepTrack* track, double t) {
    track->monitor_start = Observe(t);
    track->monitor_links.clear();
    for (const planner::ObjectState& object : scene_.start.objects) {
      const planner::Model& model = *object.model;
      if (model.num_positions() == 0) continue;
      for (int l = 0; l < model.num_links(); ++l) {
        track->monitor_links[{object.name, model.link(l).name}] =
            physics_->ObjectLinkPose(object.name, model.link(l).name);
      }
    }
  }

  // Did object `name` (from X_WO_start to X_WO) move with a link of another object, staying where
  // it was on it (a toy inside a drawer that is being closed)?
  bool CarriedByALink(const StepTrack& track, const std::string& name,
                      const Eigen::Isometry3d& X_WO_start, const Eigen::Isometry3d& X_WO) const {
    for (const auto& [key, X_WL_start] : track.monitor_links) {
      if (key.first == name) continue;
      const Eigen::Isometry3d X_WL = physics_->ObjectLinkPose(key.first, key.second);
      if ((X_WL.translation() - X_WL_start.translation()).norm() <=
          options_.monitor_object_offset_m) {
        continue;  // the link stayed: moving relative to it is moving
      }
      const Eigen::Isometry3d X_LO_start = X_WL_start.inverse() * X_WO_start;
      const Eigen::Isometry3d X_LO = X_WL.inverse() * X_WO;
      const double moved = (X_LO.translation() - X_LO_start.translation()).norm();
      const double turned =
          Eigen::AngleAxisd(X_LO.linear().transpose() * X_LO_start.linear()).angle();
      if (moved <= options_.monitor_object_offset_m &&
          turned <= options_.monitor_object_angle_rad) {
        return true;
      }
    }
    return false;
  }

  // What the monitor sees wrong with step k now (empty: nothing): the grasp failed or slipped, the
  // base ran off its reference, an object or an object joint the step does not manipulate moved
  // (an object that moves with a link of another, as a toy in a drawer being closed, is carried).
  std::string Monitor(int k) {
    StepTrack& track = tracks_[k];
    if (track.slipped) return "the held object slipped out of the grasp";
    if (track.grasp_failed) return "the grasp failed: " + grasp_messages_[k];
    const Eigen::Isometry3d X_WB = physics_->BasePose();
    const double e_p = (reference_.p_WB - X_WB.translation()).norm();
    if (e_p > options_.monitor_position_error_m) {
      return "the base is " + Mm(e_p) + " from its reference (monitor limit " +
             Mm(options_.monitor_position_error_m) + ")";
    }
    if (!track.monitor_start) {
      StartMonitor(&track, result_.simulated_time_s);
      return "";
    }
    const WorldObservation& start = *track.monitor_start;
    // What the step manipulates by design: the object it holds, grasps (once grasped) or lets go.
    // A pick's object counts once it is held (before, it must be where the plan grasps it).
    std::string released;
    bool picks = false;
    for (const planner::StepEvent& e : track.plan->events) {
      if (e.kind == planner::StepEvent::Kind::kDetach) released = e.object;
      if (e.kind == planner::StepEvent::Kind::kAttach) picks = true;
    }
    const std::string& held_by_plan = picks ? physics_->held_object() : track.plan->held_object;
    for (std::size_t o = 0; o < start.object_names.size(); ++o) {
      const std::string& name = start.object_names[o];
      if (name == held_by_plan || name == physics_->held_object() || name == start.held_object ||
          name == released) {
        continue;
      }
      const Eigen::Isometry3d X_WO = physics_->ObjectLinkPose(name);
      const double moved = (X_WO.translation() - start.X_WO[o].translation()).norm();
      const double turned =
          Eigen::AngleAxisd(X_WO.linear().transpose() * start.X_WO[o].linear()).angle();
      if ((moved > options_.monitor_object_offset_m ||
           turned > options_.monitor_object_angle_rad) &&
          !CarriedByALink(track, name, start.X_WO[o], X_WO)) {
        return "'" + name + "' moved " + Mm(moved) + " and turned " + Num(turned) +
               " rad since the step started (monitor limits " +
               Mm(options_.monitor_object_offset_m) + ", " +
               Num(options_.monitor_object_angle_rad) + " rad)";
      }
    }
    physics_->ObjectJointValues(object_q_);
    for (int j = 0; j < object_q_.size(); ++j) {
      const std::string& name = physics_->object_joint_names()[j];
      if (track.variables.Find(name) >= 0) continue;  // the step moves it
      const std::string object = name.substr(0, name.find('/'));
      if (object == held_by_plan || object == physics_->held_object() || object == released)
        continue;
      const double change = std::abs(object_q_[j] - start.object_joint_values[j]);
      if (change > options_.monitor_joint_offset) {
        return "'" + name + "' changed by " + Num(change) +
               " since the step started (monitor limit " + Num(options_.monitor_joint_offset) + ")";
      }
    }
    return "";
  }

  WorldObservation Observe(double t) {
    WorldObservation w;
    w.time_s = t;
    Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
    X_WB.linear() = measured_.R_WB;
    X_WB.translation() = measured_.p_WB;
    w.X_WB = X_WB;
    w.arm_joint_names = arm_names_;
    physics_->ArmState(q_arm_, v_arm_);
    w.arm_q = q_arm_;
    for (int j = 0; j < w.arm_q.size(); ++j) w.arm_q[j] += Noise(options_.encoder_noise_rad);
    w.gripper_q = physics_->GripperPosition();
    for (const planner::ObjectState& object : scene_.start.objects) {
      w.object_names.push_back(object.name);
      w.X_WO.push_back(physics_->ObjectLinkPose(object.name));
    }
    w.object_joint_names = physics_->object_joint_names();
    w.object_joint_values = Eigen::VectorXd::Zero(static_cast<int>(w.object_joint_names.size()));
    physics_->ObjectJointValues(w.object_joint_values);
    if (physics_->holding()) {
      w.held_object = physics_->held_object();
      w.held_link = held_link_;
      const Eigen::Isometry3d X_WE = physics_->RobotLinkPose(scene_.robot.end_effector_link);
      w.X_EL = X_WE.inverse() * physics_->ObjectLinkPose(w.held_object, held_link_);
    }
    w.position_error_m = (reference_.p_WB - physics_->BasePose().translation()).norm();
    return w;
  }

  // Asks the execution what to fly after flown step j (checked) at time t; applies its answer.
  // Returns false when the flight is to stop.
  bool Checkpointed(int j, double t, bool cut_short, const std::string& monitor) {
    Checkpoint c;
    c.flown = j;
    c.task_step = task_step_of_[j];
    c.succeeded = step_results_[j].success;
    c.message = step_results_[j].message;
    c.cut_short = cut_short;
    c.monitor = monitor;
    c.last = j + 1 >= static_cast<int>(tracks_.size());
    c.world = Observe(t);
    std::optional<Continuation> next = context_.on_checkpoint(c);
    if (context_.cancel && context_.cancel->load()) {
      result_.status = SimulationStatus::kCancelled;
      result_.message = "cancelled at t = " + Num(t) + " s";
      return false;
    }
    if (!next) return true;
    // The steps after j are replaced (or dropped).
    tracks_.resize(j + 1);
    steps_.resize(j + 1);
    task_step_of_.resize(j + 1);
    step_results_.resize(j + 1);
    if (next->stop) {
      total_time_ = t;
      return false;
    }
    double start = t;
    for (std::size_t i = 0; i < next->plans.size() && i < next->steps.size(); ++i) {
      replanned_.push_back(next->plans[i]);
      steps_.push_back(next->steps[i]);
      task_step_of_.push_back(i < next->task_steps.size() ? next->task_steps[i] : -1);
      tracks_.push_back(MakeTrack(replanned_.back(), static_cast<int>(tracks_.size()), start));
      start = tracks_.back().end;
      SetInsertionPreload(tracks_.size() - 1, &tracks_.back());
    }
    step_results_.resize(tracks_.size());
    total_time_ = start + task_.simulation.duration_margin_s;
    return true;
  }

  // Faults triggered by a step's start (before_step), once, in the tick the step starts.
  void StartStepFaults(int k, double t) {
    const int task_step = task_step_of_[k];
    for (std::size_t f = 0; f < faults_.size(); ++f) {
      const planner::Fault& fault = faults_[f];
      if (fault_done_[f] || !fault.before_step || *fault.before_step != task_step) continue;
      ApplyFault(static_cast<int>(f), t, k);
    }
  }

  void ApplyTimedFaults(double t, int k) {
    for (std::size_t f = 0; f < faults_.size(); ++f) {
      const planner::Fault& fault = faults_[f];
      if (!fault_done_[f] && fault.at_s && t + 1e-12 >= *fault.at_s)
        ApplyFault(static_cast<int>(f), t, k);
    }
    if (grip_until_ >= 0.0 && t >= grip_until_) {
      physics_->SetGraspHoldingForce(std::nullopt);
      grip_until_ = -1.0;
    }
  }

  void ApplyFault(int f, double t, int k) {
    fault_done_[f] = true;
    const planner::Fault& fault = faults_[f];
    AppliedFault applied;
    applied.index = f;
    applied.type = std::string(planner::kFaultTypeNames[static_cast<int>(fault.type)]);
    applied.time_s = t;
    applied.step = k;
    applied.applied = true;
    try {
      switch (fault.type) {
        case planner::FaultType::kObjectPoseOffset: {
          const Eigen::Isometry3d X_WO = physics_->ObjectLinkPose(fault.object);
          Eigen::Isometry3d moved = X_WO;
          moved.linear() =
              Eigen::AngleAxisd(fault.yaw_rad, Eigen::Vector3d::UnitZ()) * X_WO.linear();
          moved.translation() += fault.translation_m;
          physics_->SetObjectPose(fault.object, moved);
          applied.message = "'" + fault.object + "' moved by " + Mm(fault.translation_m.norm()) +
                            ", turned by " + Num(fault.yaw_rad) + " rad";
          break;
        }
        case planner::FaultType::kObjectJointValue:
          physics_->SetObjectJoint(fault.object + "/" + fault.joint, fault.value);
          applied.message = "'" + fault.object + "/" + fault.joint + "' set to " + Num(fault.value);
          break;
        case planner::FaultType::kJointFriction:
          physics_->ScaleObjectJointFriction(fault.object + "/" + fault.joint, fault.friction_scale,
                                             fault.damping_scale);
          applied.message = "'" + fault.object + "/" + fault.joint + "': friction x" +
                            Num(fault.friction_scale) + ", damping x" + Num(fault.damping_scale);
          break;
        case planner::FaultType::kGripForce:
          physics_->SetGraspHoldingForce(options_.grasp_holding_force_n * fault.scale);
          grip_until_ = t + fault.duration_s;
          applied.message = "grasp holding force " +
                            Num(options_.grasp_holding_force_n * fault.scale) + " N for " +
                            Num(fault.duration_s) + " s";
          break;
        case planner::FaultType::kWindGust: {
          planner::WindGust gust;
          gust.start_s = t;
          gust.duration_s = fault.duration_s;
          gust.amplitude_m_s = fault.amplitude_m_s;
          gust.direction_W = fault.direction_W;
          physics_->AddWindGust(gust);
          result_.wind_velocity = true;
          applied.message =
              "a " + Num(fault.amplitude_m_s) + " m/s gust over " + Num(fault.duration_s) + " s";
          break;
        }
        case planner::FaultType::kObjectMass:
          physics_->ScaleObjectMass(fault.object, fault.scale);
          applied.message = "'" + fault.object + "' mass x" + Num(fault.scale);
          break;
      }
    } catch (const std::invalid_argument& e) {
      applied.applied = false;
      applied.message = std::string("not applied: ") + e.what();
    }
    result_.faults.push_back(applied);
  }

  control::GimbalMeasurement GimbalMeasurementOf(int i) {
    const GimbalState g = physics_->Gimbal(i);
    control::GimbalMeasurement m;
    m.alpha = g.alpha + Noise(options_.encoder_noise_rad);
    m.beta = g.beta + Noise(options_.encoder_noise_rad);
    m.alpha_rate = g.alpha_rate;
    m.beta_rate = g.beta_rate;
    return m;
  }

  void Finish() {
    for (std::size_t k = 0; k < tracks_.size() && k < step_results_.size(); ++k) {
      StepSimulation& s = step_results_[k];
      const StepTrack& track = tracks_[k];
      s.index = static_cast<int>(k);
      s.action = track.plan->action;
      s.start_time_s = track.start;
      s.end_time_s = track.end;
      s.tracking = track.errors;
      s.max_contact_force_n = track.max_contact;
      s.max_grasp_force_n = track.max_grasp;
      s.wake_exposure_s = track.wake_exposure_s;
      s.min_wake_thrust_factor = track.min_wake_factor;
      s.max_wind_speed_m_s = track.max_wind_speed;
      s.max_wind_drag_n = track.max_wind_drag;
      s.min_inflow_thrust_factor = track.min_inflow_factor;
      if (!track.checked) {
        s.success = false;
        s.message = result_.status == SimulationStatus::kDiverged ? "not completed: the simulation diverged"
                                                                  : "not completed";
      }
      // A failed step names the robot's first and largest contacts: most often what went wrong.
      if (!s.success && track.first_contact_time >= 0.0) {
        s.message += "; first contact: " + track.first_contact_pair + " at t = " +
                     Num(track.first_contact_time) + " s; largest: " + Num(track.max_contact) +
                     " N, " + track.max_contact_pair + " at t = " + Num(track.max_contact_time) + " s";
      }
    }
    result_.steps = step_results_;
    result_.task_steps = task_step_of_;
    if (result_.status == SimulationStatus::kDiverged || result_.status == SimulationStatus::kCancelled) {
      for (const StepSimulation& s : result_.steps) {
        if (!s.success) {
          result_.failed_step = s.index;
          break;
        }
      }
      return;
    }
    for (const StepSimulation& s : result_.steps) {
      if (!s.success) {
        result_.status = SimulationStatus::kStepFailed;
        result_.failed_step = s.index;
        result_.message = "step " + std::to_string(s.index) + " (" + s.action + ") failed: " + s.message;
        return;
      }
    }
    if (!executing() &&
        (plan_.status != planner::PlanStatus::kSuccess || tracks_.size() < plan_.steps.size())) {
      result_.status = SimulationStatus::kIncompletePlan;
      result_.failed_step = static_cast<int>(tracks_.size());
      result_.message = "the plan failed at step " + std::to_string(tracks_.size()) + " (" +
                        (plan_.message.empty() ? "no trajectory" : plan_.message) +
                        "); the " + std::to_string(tracks_.size()) + " steps before it succeeded";
      return;
    }
    result_.status = SimulationStatus::kSuccess;
    result_.message = "every step succeeded";
  }

  const planner::Task& task_;
  const planner::PlanResult& plan_;
  const SimulationContext& context_;
  SimulatorOptions options_;
  std::mt19937 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  SimulationResult result_;
  planner::SceneInstance scene_;
  std::unique_ptr<PhysicsWorld> physics_;
  std::unique_ptr<control::VehicleController> vehicle_;
  std::unique_ptr<control::VehicleControllerWorkspace> vehicle_ws_;
  std::unique_ptr<control::ArmController> arm_;
  control::ArmControllerWorkspace arm_ws_;
  control::ArmControllerOutput arm_out_;
  std::vector<control::GimbalController> gimbals_;
  std::vector<control::GimbalWorkspace> gimbal_ws_;
  std::vector<StepTrack> tracks_;
  // What each track flies: its step (the task's, or one a checkpoint gave) and the task step it
  // stands for; plans a checkpoint gave (a deque: tracks point into it).
  std::vector<planner::Step> steps_;
  std::vector<int> task_step_of_;
  std::deque<planner::StepPlan> replanned_;
  std::vector<std::string> arm_names_;
  std::vector<planner::Fault> faults_;
  std::vector<bool> fault_done_;
  double grip_until_ = -1.0;  // The active grip_force fault ends then [s]; < 0: none.
  bool stopped_ = false;      // A checkpoint stopped the flight.
  int started_step_ = -1;
  std::string held_link_;  // The grasped link while something is held.
  std::vector<StepSimulation> step_results_;
  std::map<int, std::string> grasp_messages_, seat_messages_;
  int exclusion_step_ = -1;
  int offset_step_ = -1;
  std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>> free_flight_integrals_;
  Eigen::Vector3d grasp_offset_E_ = Eigen::Vector3d::Zero();  // End effector − grasp frame, hand axes.
  double total_time_ = 0.0;
  Eigen::VectorXd q_;
  Eigen::VectorXd ref_q_, ref_qd_, ref_qdd_;
  Eigen::Matrix<double, 6, 3> base_ref_ = Eigen::Matrix<double, 6, 3>::Zero();
  control::VehicleReference reference_;
  control::VehicleState measured_;
  Eigen::VectorXd q_arm_, v_arm_, q_arm_ref_, v_arm_ref_, a_arm_ref_, object_q_;
  double gripper_ref_ = 0.0175;
  double reference_time_ = -1.0, reference_physics_time_ = -1.0;
  Eigen::VectorXd q_true_, v_true_;
  std::vector<double> row_;
  double overall_sums_[4] = {0.0, 0.0, 0.0, 0.0};
};

}  // namespace

SimulationResult Simulate(const planner::Task& task, const planner::PlanResult& plan,
                          const SimulationContext& context) {
  try {
    // A goal task flies the steps its plan derived.
    const planner::Task flown = planner::WithDerivedSteps(task, plan);
    ClosedLoop loop(flown, plan, context);
    return loop.Run();
  } catch (const std::exception& e) {
    SimulationResult result;
    result.status = SimulationStatus::kInvalidTask;
    result.message = e.what();
    return result;
  }
}

}  // namespace uamp::sim
