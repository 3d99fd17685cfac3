#include "uamp/planner/task_planner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>
#include <sstream>
#include <utility>

#include "uamp/collision/checker.h"
#include "uamp/collision/collision.h"
#include "uamp/model/math.h"
#include "uamp/model/world.h"
#include "uamp/model_io/scene.h"
#include "uamp/planner/goal_planner.h"
#include "uamp/planner/optimization.h"
#include "uamp/planner/sampling.h"

namespace uamp::planner {

namespace {

#if defined(__has_feature)
#define UAMP_HAS_FEATURE(x) __has_feature(x)
#else
#define UAMP_HAS_FEATURE(x) 0
#endif
// A sanitizer build plans ~35x slower than the normal one (ASan + UBSan, measured on the bundled
// tasks; bench/RESULTS.md "Sanitizers"), so that the wall-clock caps of the sampling and the
// optimisation stages, meant to catch only a runaway, would decide plans there and make them depend
// on the machine's speed. Such a build's caps are longer by this factor; its plans then are the
// normal build's (the determinism tests run under ASan too). The task's own time_limit_s is the
// user's and is not scaled.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__) || \
    UAMP_HAS_FEATURE(address_sanitizer) || UAMP_HAS_FEATURE(thread_sanitizer)
constexpr double kWallCapScale = 50.0;
#else
constexpr double kWallCapScale = 1.0;
#endif
#undef UAMP_HAS_FEATURE

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// A planning failure inside a step: the status and message of the step.
struct StepFailure {
  PlanStatus status;
  std::string message;
};

// Sums and extremes of a waypoint path, per StepMetrics' definitions.
void AccumulatePathMetrics(const Vkc& vkc, const std::vector<Eigen::VectorXd>& path,
                           const std::vector<int>& arm_variables, StepMetrics* metrics) {
  for (std::size_t i = 1; i < path.size(); ++i) {
    const Eigen::VectorXd d = path[i] - path[i - 1];
    metrics->path_length += d.norm();
    metrics->base_path_length_m += std::abs(d[0]) + std::abs(d[1]);
    for (int v : arm_variables) metrics->arm_path_length_rad += std::abs(d[v]);
    if (i + 1 < path.size()) {
      metrics->smoothness += (path[i + 1] - 2.0 * path[i] + path[i - 1]).squaredNorm();
    }
  }
  metrics->waypoints += static_cast<int>(path.size());
  (void)vkc;
}

// The optimisation stage with the task's options (OptimizeTrajectory re-checks its answer and
// falls back to the seed).
OptimizationResult OptimizePath(const ConfigurationChecker& checker,
                                const std::vector<Eigen::VectorXd>& seed_path, const StepGoal& goal,
                                const PlannerOptions& planner, double time_cap_s,
                                const std::atomic<bool>* cancel) {
  OptimizationOptions options;
  options.algorithm = ParseOptimizerAlgorithm(planner.optimizer);
  options.waypoints = planner.waypoints;
  options.velocity_weight = planner.velocity_weight;
  options.acceleration_weight = planner.acceleration_weight;
  options.safety_distance = planner.safety_distance;
  // The evaluation limit ends a solve; the wall-clock limit is only a safety cap (kTimedOut: the
  // caller keeps the seed), so that the result does not depend on the machine's load (same seed,
  // same plan).
  options.time_limit_s = time_cap_s;
  return OptimizeTrajectory(checker, seed_path, goal, options, cancel);
}

class TaskPlanner {
 public:
  TaskPlanner(const Task& task, const PlanningContext& context)
      : task_(task), context_(context), start_time_(Clock::now()) {}

  PlanResult Run(const WorldState* start = nullptr) {
    try {
      SetUp();
    } catch (const std::exception& e) {
      result_.status = PlanStatus::kInvalidTask;
      result_.message = e.what();
      return result_;
    }
    if (start) {
      if (start->objects.size() != world_.objects.size()) {
        result_.status = PlanStatus::kInvalidTask;
        result_.message = "the world state has " + std::to_string(start->objects.size()) +
                          " objects, the task " + std::to_string(world_.objects.size());
        return result_;
      }
      world_ = *start;
      measured_start_ = true;
    }
    SeedOmplOnce(task_.planner.seed);
    const int total = static_cast<int>(task_.steps.size());
    for (int i = 0; i < total; ++i) {
      StepPlan step;
      step.action = StepActionName(task_.steps[i]);
      if (result_.failed_step >= 0) {
        step.status = PlanStatus::kSkipped;
        step.message = "not planned: step " + std::to_string(result_.failed_step) + " failed";
        result_.steps.push_back(std::move(step));
        continue;
      }
      if (context_.on_step_start) context_.on_step_start(i, world_);
      const bool threw = PlanOne(i, &step);
      if (step.status != PlanStatus::kSuccess) {
        result_.failed_step = i;
        result_.status = step.status;
        result_.message = threw
                              ? "step " + std::to_string(i) + " (" + step.action + "): " + step.message
                              : "step " + std::to_string(i) + " (" + step.action +
                                    ") failed: " + step.message;
      }
      result_.sampling_time_s += step.metrics.sampling_time_s;
      result_.optimization_time_s += step.metrics.optimization_time_s;
      if (step.trajectory) result_.duration_s += step.trajectory->duration();
      result_.steps.push_back(std::move(step));
      if (context_.on_step) context_.on_step(i, total, result_.steps.back());
    }
    result_.planning_time_s = SecondsSince(start_time_);
    return result_;
  }

  StepPlan RunStep(const WorldState& world, int index) {
    StepPlan step;
    if (index < 0 || index >= static_cast<int>(task_.steps.size())) {
      step.status = PlanStatus::kInvalidTask;
      step.message = "the task has no step " + std::to_string(index);
      return step;
    }
    step.action = StepActionName(task_.steps[index]);
    try {
      SetUp();
    } catch (const std::exception& e) {
      step.status = PlanStatus::kInvalidTask;
      step.message = e.what();
      return step;
    }
    if (world.objects.size() != world_.objects.size()) {
      step.status = PlanStatus::kInvalidTask;
      step.message = "the world state has " + std::to_string(world.objects.size()) +
                     " objects, the task " + std::to_string(world_.objects.size());
      return step;
    }
    world_ = world;
    SeedOmplOnce(task_.planner.seed);
    if (context_.on_step_start) context_.on_step_start(index, world_);
    PlanOne(index, &step);
    if (context_.on_step) context_.on_step(index, 1, step);
    return step;
  }

 private:
  // Plans step i from world_ into `step` (action already set); failures become its status.
  // Returns true when the failure was an exception rather than a planning outcome.
  bool PlanOne(int i, StepPlan* step) {
    bool threw = false;
    const Clock::time_point step_start = Clock::now();
    step_index_ = i;
    clearance_sum_ = 0.0;
    clearance_count_ = 0;
    obstacle_min_ = kObstacleClearanceCap;
    obstacle_sum_ = 0.0;
    obstacle_count_ = 0;
    try {
      PlanStep(task_.steps[i], step);
      step->status = PlanStatus::kSuccess;
    } catch (const StepFailure& failure) {
      step->status = failure.status;
      step->message = failure.message;
      step->trajectory.reset();
    } catch (const std::exception& e) {
      step->status = PlanStatus::kInvalidTask;
      step->message = e.what();
      step->trajectory.reset();
      threw = true;
    }
    if (clearance_count_ > 0) step->metrics.mean_clearance_m = clearance_sum_ / clearance_count_;
    if (obstacle_count_ > 0) {
      step->metrics.min_obstacle_clearance_m = obstacle_min_;
      step->metrics.mean_obstacle_clearance_m = obstacle_sum_ / obstacle_count_;
    }
    step->metrics.total_time_s = SecondsSince(step_start);
    return threw;
  }

  // ---------------------------------------------------------------------------------------------
  // Set-up: models and the initial world state.

  void SetUp() {
    SceneInstance scene = InstantiateScene(task_);
    robot_ = std::move(scene.robot);
    world_ = std::move(scene.start);
    for (const std::string& w : scene.warnings) result_.warnings.push_back(w);
    robot_hand_links_ = HandLinks();
  }

  // Robot links from the last arm joint's child down: the hand, which touches what it grasps.
  std::vector<std::string> HandLinks() const {
    const Model& m = *robot_.model;
    int top = -1;
    if (!robot_.arm_joints.empty()) {
      top = m.joint(*m.FindJoint(robot_.arm_joints.back())).child_link;
    } else if (!robot_.gripper_joint.empty()) {
      top = m.joint(*m.FindJoint(robot_.gripper_joint)).parent_link;
    } else {
      top = *m.FindLink(robot_.end_effector_link);
    }
    std::vector<std::string> names;
    for (int l = 0; l < m.num_links(); ++l) {
      if (m.IsAncestorOrSelf(top, l) && !m.link(l).collisions.empty()) {
        names.push_back(m.link(l).name);
      }
    }
    return names;
  }

  // ---------------------------------------------------------------------------------------------
  // One segment: a chain, a goal, a way to get there.

  struct Segment {
    ChainOptions chain;
    StepGoal goal;
    bool straight = false;  // a straight line of goal.pose_targets[0]'s link
    std::vector<AllowedPair> allowed;
    // A straight segment traced beforehand (PlanApproach), from near the current configuration
    // to the goal; its first point is replaced by the current configuration.
    std::vector<Eigen::VectorXd> traced;
    // A part of a decoupled-mode segment (base phase or arm phase): planned as it is.
    bool decoupled_phase = false;
  };

  struct SegmentPlan {
    std::shared_ptr<const Vkc> vkc;
    std::vector<Eigen::VectorXd> path;
  };

  int VariableOf(const Vkc& vkc, const std::string& joint_name) const {
    const std::vector<std::string> names = vkc.model().PositionNames();
    for (int i = 0; i < static_cast<int>(names.size()); ++i) {
      if (names[i] == joint_name) return i;
    }
    return -1;
  }

  std::unique_ptr<ConfigurationChecker> MakeChecker(std::shared_ptr<const Vkc> vkc,
                                                    const std::vector<AllowedPair>& allowed) {
    std::vector<StaticBody> statics;
    for (int i = 0; i < static_cast<int>(world_.objects.size()); ++i) {
      if (world_.IsHeld(i)) continue;
      const ObjectState& o = world_.objects[i];
      statics.push_back(MakeStaticBody(o.name, *o.model, ObjectRootPose(world_, i), o.q));
    }
    CollisionWorldOptions options;
    options.safety_margin = task_.planner.safety_distance;
    options.allow_overlaps_at_reference = false;
    options.allowed_pairs = RobotAllowedPairs(robot_);
    for (const AllowedPair& a : allowed) options.allowed_pairs.push_back(a);
    if (measured_start_ && step_index_ == first_step_) {
      // The first step from a measured state may leave the contacts it starts in (computed once,
      // at that state, without them).
      if (!start_pairs_) {
        measured_start_ = false;
        start_pairs_ = StartContactPairs(*vkc, CurrentConfiguration(world_, *vkc));
        measured_start_ = true;
      }
      for (const AllowedPair& a : *start_pairs_) options.allowed_pairs.push_back(a);
    }
    if (!world_.held.empty()) {
      // The fingers close on the grasped link: they touch it for as long as it is held.
      const HeldObject& h = world_.held.back();
      const ObjectState& o = world_.objects[h.object];
      const std::string grasped = o.name + "/" + o.model->link(h.grasped_link).name;
      for (const std::string& hand : robot_hand_links_) options.allowed_pairs.push_back({hand, grasped});
    }
    CollisionWorld world(vkc->shared_model(), std::move(statics), options);
    return std::make_unique<ConfigurationChecker>(std::move(vkc), std::move(world), 1e-4);
  }

  void CheckTime() const {
    if (context_.cancel && context_.cancel->load()) {
      throw StepFailure{PlanStatus::kCancelled, "cancelled"};
    }
    if (SecondsSince(start_time_) > task_.planner.time_limit_s) {
      throw StepFailure{PlanStatus::kTimeout,
                        "the task's time limit of " + std::to_string(task_.planner.time_limit_s) +
                            " s ran out"};
    }
  }

  std::uint32_t SegmentSeed(int attempt) const {
    // Distinct, reproducible seeds per (task seed, step, segment, attempt).
    std::uint64_t h = task_.planner.seed;
    for (std::uint64_t v : {static_cast<std::uint64_t>(step_index_),
                            static_cast<std::uint64_t>(segment_index_),
                            static_cast<std::uint64_t>(attempt)}) {
      h = h * 1000003u ^ (v + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2));
    }
    return static_cast<std::uint32_t>(h ^ (h >> 32)) | 1u;
  }

  // A straight line of a link's frame (translation interpolated, rotation slerped) by IK from
  // waypoint to waypoint, keeping the chain closed and the configuration valid.
  // The arm's chain variables (the gripper excluded).
  std::vector<int> ArmVariables(const Vkc& vkc) const {
    std::vector<int> arm;
    for (int v : vkc.robot_variables()) {
      if (vkc.model().joint(vkc.model().position_joint(v)).name != robot_.gripper_joint) {
        arm.push_back(v);
      }
    }
    return arm;
  }

  // StraightPath with the arm frozen first (the vehicle carries the rigid arm along the line: the
  // six base variables can realise any motion of one frame), then with the whole chain.
  std::vector<Eigen::VectorXd> StraightPathPreferRigid(const ConfigurationChecker& checker,
                                                       const Eigen::VectorXd& start,
                                                       const StepGoal& goal) {
    if (checker.vkc().closed_chain()) return StraightPath(checker, start, goal, false);
    try {
      return StraightPath(checker, start, goal, true);
    } catch (const StepFailure& rigid) {
      try {
        return StraightPath(checker, start, goal, false);
      } catch (const StepFailure& whole) {
        throw StepFailure{whole.status, whole.message + " (with the arm frozen: " + rigid.message + ")"};
      }
    }
  }

  std::vector<Eigen::VectorXd> StraightPath(const ConfigurationChecker& checker,
                                            const Eigen::VectorXd& start, const StepGoal& goal,
                                            bool freeze_arm) {
    const Vkc& vkc = checker.vkc();
    const PoseTarget& target = goal.pose_targets.front();
    KinematicsData data = MakeKinematicsData(vkc.model());
    CalcForwardKinematics(vkc.model(), Eigen::Isometry3d::Identity(), start, &data);
    const Eigen::Isometry3d X_start = data.X_WL[target.link];
    const Eigen::Isometry3d& X_end = target.X_W_target;
    const double distance = (X_end.translation() - X_start.translation()).norm();
    const double angle = LogSO3(X_start.linear().transpose() * X_end.linear()).norm();
    const int steps = std::max(2, static_cast<int>(std::ceil(std::max(distance / 0.005, angle / 0.02))));
    const Eigen::Quaterniond q_start(X_start.linear());
    const Eigen::Quaterniond q_end(X_end.linear());
    std::vector<Eigen::VectorXd> path{start};
    IkWorkspace ik(vkc.model());
    IkOptions options;
    options.tolerance = 1e-8;
    std::vector<PoseTarget> targets{target};
    if (const auto& chain = vkc.closed_chain()) {
      targets.push_back(PoseTarget{chain->link, chain->X_WB_fixed, chain->weights});
    }
    std::vector<bool> fixed(vkc.num_positions(), false);
    for (const auto& [variable, value] : goal.variable_targets) fixed[variable] = true;
    if (freeze_arm) {
      for (int v : ArmVariables(vkc)) fixed[v] = true;
    }
    Eigen::VectorXd x = start;
    for (const auto& [variable, value] : goal.variable_targets) x[variable] = value;
    for (int k = 1; k <= steps; ++k) {
      const double s = static_cast<double>(k) / steps;
      Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
      X.translation() = (1.0 - s) * X_start.translation() + s * X_end.translation();
      X.linear() = q_start.slerp(s, q_end).toRotationMatrix();
      targets[0].X_W_target = X;
      const Eigen::VectorXd previous = x;
      const IkResult r = SolveIk(vkc.model(), targets, fixed, options, &x, &ik);
      if (!r.converged) {
        throw StepFailure{PlanStatus::kInfeasible,
                          "the straight segment of '" + vkc.model().link(target.link).name +
                              "' leaves the reachable set at " +
                              std::to_string(static_cast<int>(100 * s)) + "% (IK residual " +
                              std::to_string(r.residual) + ")"};
      }
      if ((x - previous).cwiseAbs().maxCoeff() > 0.2) {
        throw StepFailure{PlanStatus::kInfeasible,
                          "the straight segment jumps in configuration space at " +
                              std::to_string(static_cast<int>(100 * s)) + "%"};
      }
      if (!checker.IsValid(x)) {
        throw StepFailure{PlanStatus::kCollision, "the straight segment of '" +
                                                      vkc.model().link(target.link).name +
                                                      "' is blocked at " +
                                                      std::to_string(static_cast<int>(100 * s)) +
                                                      "%: " + checker.Explain(x)};
      }
      path.push_back(x);
    }
    return path;
  }

  bool Decoupled() const { return task_.planner.mode == "decoupled"; }

  // The decoupled baseline's free segment: a goal configuration of the whole chain is sampled,
  // then the base flies to its base pose with the arm (and gripper) frozen, then the arm moves to
  // the goal with the base frozen. Each phase is planned like a VKC segment (sampling and
  // optimisation stages) on its smaller space.
  SegmentPlan PlanDecoupled(Segment segment, StepPlan* step) {
    auto vkc = std::make_shared<const Vkc>(BuildVkc(world_, robot_, segment.chain));
    std::unique_ptr<ConfigurationChecker> checker = MakeChecker(vkc, segment.allowed);
    const Eigen::VectorXd start = CurrentConfiguration(world_, *vkc);
    std::string why_none;
    const Clock::time_point t0 = Clock::now();
    const std::vector<Eigen::VectorXd> goals = SampleGoalConfigurations(
        *checker, start, segment.goal, 1, 400, SegmentSeed(0) ^ 0x2545f491u, &why_none);
    step->metrics.sampling_time_s += SecondsSince(t0);
    if (goals.empty()) {
      throw StepFailure{PlanStatus::kInfeasible,
                        why_none.empty() ? "no goal configuration was found" : why_none};
    }
    const Eigen::VectorXd& x_goal = goals.front();

    Segment base = segment;
    base.decoupled_phase = true;
    base.goal = StepGoal{};
    for (int v = 0; v < 6; ++v) base.goal.variable_targets.push_back({v, x_goal[v]});
    base.goal.variable_tolerance = 1e-6;
    for (const std::string& joint : robot_.arm_joints) base.chain.frozen_robot_joints.push_back(joint);
    if (!robot_.gripper_joint.empty()) base.chain.frozen_robot_joints.push_back(robot_.gripper_joint);
    PlanSegment(std::move(base), step);

    Segment arm = std::move(segment);
    arm.decoupled_phase = true;
    const Eigen::VectorXd here = CurrentConfiguration(world_, BuildVkc(world_, robot_, arm.chain));
    arm.chain.base_limits = BaseLimits{here.head<6>(), here.head<6>()};
    // The arm goes to the sampled goal configuration's arm values (a pose target could not be met
    // exactly with the base frozen a hair off that configuration's base pose).
    arm.goal.pose_targets.clear();
    arm.goal.variable_targets.clear();
    for (int v = 0; v < vkc->num_positions(); ++v) {
      arm.goal.variable_targets.push_back({v, v < 6 ? here[v] : x_goal[v]});
    }
    arm.goal.variable_tolerance = 1e-3;
    return PlanSegment(std::move(arm), step);
  }

  // The decoupled baseline's move_joint: the object joint is stepped from its value to the target
  // and the robot follows the handle by IK at every step (base and arm, from the previous
  // configuration), keeping the chain closed; nothing is planned ahead.
  std::vector<Eigen::VectorXd> FollowJoint(const Segment& segment) {
    auto vkc = std::make_shared<const Vkc>(BuildVkc(world_, robot_, segment.chain));
    std::unique_ptr<ConfigurationChecker> checker = MakeChecker(vkc, segment.allowed);
    const Eigen::VectorXd start = CurrentConfiguration(world_, *vkc);
    const auto& [variable, target] = segment.goal.variable_targets.front();
    const int steps = std::max(2, static_cast<int>(std::ceil(std::abs(target - start[variable]) / 0.01)));
    std::vector<bool> fixed(vkc->num_positions(), false);
    fixed[variable] = true;
    const ClosedChain& chain = *vkc->closed_chain();
    const std::vector<PoseTarget> targets{PoseTarget{chain.link, chain.X_WB_fixed, chain.weights}};
    IkWorkspace ik(vkc->model());
    IkOptions options;
    options.tolerance = 1e-8;
    std::vector<Eigen::VectorXd> path{start};
    Eigen::VectorXd x = start;
    for (int k = 1; k <= steps; ++k) {
      const double s = static_cast<double>(k) / steps;
      x[variable] = (1.0 - s) * start[variable] + s * target;
      const IkResult r = SolveIk(vkc->model(), targets, fixed, options, &x, &ik);
      if (!r.converged) {
        throw StepFailure{PlanStatus::kInfeasible,
                          "the robot cannot follow the handle at " +
                              std::to_string(static_cast<int>(100 * s)) + "% of the joint motion"};
      }
      if (!checker->IsValid(x)) {
        throw StepFailure{PlanStatus::kCollision,
                          "following the handle collides at " +
                              std::to_string(static_cast<int>(100 * s)) + "%: " + checker->Explain(x)};
      }
      path.push_back(x);
    }
    return path;
  }

  SegmentPlan PlanSegment(Segment segment, StepPlan* step) {
    CheckTime();
    if (Decoupled() && !segment.straight && !segment.decoupled_phase) {
      return PlanDecoupled(std::move(segment), step);
    }
    auto vkc = std::make_shared<const Vkc>(BuildVkc(world_, robot_, segment.chain));
    std::unique_ptr<ConfigurationChecker> checker = MakeChecker(vkc, segment.allowed);
    const Eigen::VectorXd start = CurrentConfiguration(world_, *vkc);
    SegmentPlan plan{vkc, {}};
    const std::vector<int> arm_variables = ArmVariables(*vkc);

    // The path before the optimisation stage, for the seed metrics. When the optimiser ran, its
    // own measures of the seed resampled to the same waypoints as its answer are used instead, so
    // that the seed and the optimised path are compared on the same discretisation.
    std::vector<Eigen::VectorXd> seed_path;
    bool seed_resampled = false;
    double resampled_seed_length = 0.0;
    double resampled_seed_smoothness = 0.0;
    if (segment.straight && !segment.traced.empty()) {
      plan.path = segment.traced;
      plan.path.front() = start;
      Eigen::VectorXd where;
      if (FirstInvalidSegment(*checker, plan.path, 0.005, &where) >= 0) {
        throw StepFailure{PlanStatus::kCollision,
                          "the traced segment is blocked: " + checker->Explain(where)};
      }
      seed_path = plan.path;
    } else if (segment.straight) {
      const Clock::time_point t0 = Clock::now();
      plan.path = StraightPathPreferRigid(*checker, start, segment.goal);
      step->metrics.sampling_time_s += SecondsSince(t0);
      seed_path = plan.path;
    } else {
      ++step->metrics.sampled_segments;
      std::string last_message;
      PlanStatus last_status = PlanStatus::kNoPath;
      for (int attempt = 0; attempt < kAttemptsPerSegment && plan.path.empty(); ++attempt) {
        CheckTime();
        if (attempt > 0) ++step->metrics.retries;
        SamplingOptions sampling;
        sampling.planner = task_.planner.sampler;
        // The budget in work (the same search on any machine); the clock only caps it, and the
        // task's time limit above all.
        sampling.max_work = SamplingWork(task_.planner.sampling_time_s);
        const double remaining = task_.planner.time_limit_s - SecondsSince(start_time_);
        const double wall_cap_s = kWallCapScale * SamplingWallCap(task_.planner.sampling_time_s);
        sampling.time_limit_s = std::max(0.01, std::min(wall_cap_s, remaining));
        sampling.seed = SegmentSeed(attempt);
        sampling.cancel = context_.cancel;
        sampling.simplify = true;
        const SamplingResult sampled = PlanSeedPath(*checker, start, segment.goal, sampling);
        step->metrics.sampling_time_s += sampled.goal_time_s + sampled.planner_time_s;
        step->metrics.valid_motions += sampled.valid_motions;
        step->metrics.invalid_motions += sampled.invalid_motions;
        if (sampled.status == SamplingStatus::kCancelled) {
          throw StepFailure{PlanStatus::kCancelled, "cancelled"};
        }
        if (sampled.status == SamplingStatus::kTimeout) {
          // Not retried with the next seed: the plan must not depend on the machine's speed.
          throw StepFailure{PlanStatus::kTimeout, sampled.message};
        }
        if (sampled.status == SamplingStatus::kInvalidStart) {
          throw StepFailure{PlanStatus::kInvalidStart, sampled.message};
        }
        if (sampled.status != SamplingStatus::kSuccess) {
          last_status = sampled.status == SamplingStatus::kNoGoal ? PlanStatus::kInfeasible
                                                                   : PlanStatus::kNoPath;
          last_message = sampled.message;
          continue;
        }
        std::vector<Eigen::VectorXd> path = sampled.path;
        bool optimized = false;
        if (task_.planner.optimizer != "none") {
          const double cap_s = std::min(kWallCapScale * kOptimizerWallCap,
                                        task_.planner.time_limit_s - SecondsSince(start_time_));
          const OptimizationResult refined = OptimizePath(
              *checker, path, segment.goal, task_.planner, std::max(0.01, cap_s), context_.cancel);
          step->metrics.optimization_time_s += refined.time_s;
          step->metrics.optimizer = task_.planner.optimizer;
          step->metrics.optimizer_outcome = refined.message;
          if (refined.status == OptimizationStatus::kCancelled) {
            throw StepFailure{PlanStatus::kCancelled, "cancelled"};
          }
          if (refined.status == OptimizationStatus::kTimedOut) {
            // The OMPL path, as for a failed solve: what NLopt reached by the cap depends on the
            // machine, the seed does not.
            step->metrics.optimizer_outcome = "seed kept: " + refined.message;
          } else if (refined.status != OptimizationStatus::kFailed) {
            path = refined.path;
            optimized = true;
            resampled_seed_length = refined.seed_length;
            resampled_seed_smoothness = refined.seed_smoothness;
          }
        } else {
          step->metrics.optimizer = "none";
        }
        if (FirstInvalidSegment(*checker, path, 0.005) >= 0) {
          last_status = PlanStatus::kCollision;
          last_message = "the trajectory failed dense re-validation";
          continue;
        }
        plan.path = std::move(path);
        seed_path = sampled.path;
        seed_resampled = optimized;
      }
      if (plan.path.empty()) throw StepFailure{last_status, last_message};
    }

    // Measured quality of what is returned.
    double goal_error = 0.0;
    GoalReached(*vkc, segment.goal, plan.path.back(), &goal_error);
    step->metrics.goal_error = std::max(step->metrics.goal_error, goal_error);
    double min_clearance = std::numeric_limits<double>::infinity();
    {
      KinematicsData data = MakeKinematicsData(vkc->model());
      CollisionWorkspace workspace(checker->world());
      std::vector<DistancePair> distances;
      for (const Eigen::VectorXd& x : plan.path) {
        CalcForwardKinematics(vkc->model(), Eigen::Isometry3d::Identity(), x, &data);
        double d = kObstacleClearanceCap;
        if (SignedDistances(checker->world(), data.X_WL, kObstacleClearanceCap, &workspace,
                            &distances)) {
          for (const DistancePair& pair : distances) {
            if (!pair.b.is_moving()) d = std::min(d, pair.distance);
          }
        }
        obstacle_min_ = std::min(obstacle_min_, d);
        obstacle_sum_ += d;
        ++obstacle_count_;
      }
    }
    for (const Eigen::VectorXd& x : plan.path) {
      const double clearance = checker->Clearance(x);
      min_clearance = std::min(min_clearance, clearance);
      if (std::isfinite(clearance)) {
        clearance_sum_ += clearance;
        ++clearance_count_;
      }
      step->metrics.max_chain_error = std::max(step->metrics.max_chain_error, checker->ChainError(x));
    }
    step->metrics.min_clearance_m = std::min(
        segments_done_ == 0 ? std::numeric_limits<double>::infinity() : step->metrics.min_clearance_m,
        min_clearance);
    AccumulatePathMetrics(*vkc, plan.path, arm_variables, &step->metrics);
    if (seed_resampled) {
      step->metrics.seed_path_length += resampled_seed_length;
      step->metrics.seed_smoothness += resampled_seed_smoothness;
    } else {
      step->metrics.seed_path_length += PathLength(seed_path);
      step->metrics.seed_smoothness += PathSmoothness(seed_path);
    }
    ++segments_done_;
    ++segment_index_;

    ApplyConfiguration(*vkc, plan.path.back(), &world_);
    if (vkc->closed_chain() && !world_.held.empty()) {
      // The chain holds the object's base in place (to within the chain tolerance); keep its
      // recorded pose exact so that errors do not accumulate over steps.
      world_.objects[world_.held.back().object].X_P_root = vkc->closed_chain()->X_WB_fixed;
    }
    AppendToTrajectory(*vkc, plan.path, step);
    return plan;
  }

  // A segment that moves only the gripper (open or close) in place.
  void PlanGripper(bool open, const std::vector<AllowedPair>& allowed, StepPlan* step) {
    if (robot_.gripper_joint.empty()) return;
    auto vkc = std::make_shared<const Vkc>(BuildVkc(world_, robot_));
    std::unique_ptr<ConfigurationChecker> checker = MakeChecker(vkc, allowed);
    const int g = VariableOf(*vkc, robot_.gripper_joint);
    const Eigen::VectorXd start = CurrentConfiguration(world_, *vkc);
    Eigen::VectorXd end = start;
    end[g] = open ? vkc->model().PositionUpperLimits()[g] : vkc->model().PositionLowerLimits()[g];
    const std::vector<Eigen::VectorXd> path{start, end};
    if (FirstInvalidSegment(*checker, path, 0.001) >= 0) {
      throw StepFailure{PlanStatus::kCollision,
                        std::string("the gripper cannot ") + (open ? "open" : "close") +
                            " here: " + checker->Explain(end)};
    }
    ApplyConfiguration(*vkc, end, &world_);
    AppendToTrajectory(*vkc, path, step);
    ++segment_index_;
  }

  // Time-parameterises a segment's waypoints and appends them to the step's trajectory, in the
  // step's variable convention (object joints in the object's own sign).
  void AppendToTrajectory(const Vkc& vkc, const std::vector<Eigen::VectorXd>& path,
                          StepPlan* step) {
    const int n = vkc.num_positions();
    std::vector<std::string> names = vkc.model().PositionNames();
    Eigen::VectorXd sign = Eigen::VectorXd::Ones(n);
    for (int i = 0; i < n; ++i) sign[i] = vkc.variables()[i].sign;
    if (step->trajectory && step->trajectory->variable_names() != names) {
      throw StepFailure{PlanStatus::kInvalidTask,
                        "internal: the segments of one step have different chain variables"};
    }
    const TimingLimits limits = MakeTimingLimits(vkc.model());
    const Trajectory segment = TimeParameterize(path, limits);
    std::vector<double> times;
    std::vector<Eigen::VectorXd> positions, velocities;
    double offset = 0.0;
    if (step->trajectory) {
      times = step->trajectory->knot_times();
      positions = step->trajectory->knot_positions();
      velocities = step->trajectory->knot_velocities();
      offset = times.back();
    }
    for (int k = 0; k < segment.num_knots(); ++k) {
      // The first knot of a segment repeats the last of the previous one (both at rest).
      if (k == 0 && !times.empty()) continue;
      times.push_back(offset + segment.knot_times()[k]);
      positions.push_back(sign.cwiseProduct(segment.knot_positions()[k]));
      velocities.push_back(sign.cwiseProduct(segment.knot_velocities()[k]));
    }
    if (times.size() == 1) {
      // A segment that did not move: keep a zero-length trajectory at rest.
      times.push_back(times.back() + 1e-3);
      positions.push_back(positions.back());
      velocities.push_back(velocities.back());
    }
    step->trajectory.emplace(std::move(times), std::move(positions), std::move(velocities), names);
    step->metrics.duration_s = step->trajectory->duration();
  }

  double Now(const StepPlan& step) const {
    return step.trajectory ? step.trajectory->duration() : 0.0;
  }

  // ---------------------------------------------------------------------------------------------
  // Steps.

  void PlanStep(const Step& s, StepPlan* step) {
    segments_done_ = 0;
    segment_index_ = 0;
    if (const auto* g = std::get_if<GotoStep>(&s)) return PlanGoto(*g, step);
    if (const auto* p = std::get_if<PickStep>(&s)) return PlanPick(*p, step);
    if (const auto* p = std::get_if<PlaceStep>(&s)) return PlanPlace(*p, step);
    if (const auto* m = std::get_if<MoveJointStep>(&s)) return PlanMoveJoint(*m, step);
    if (const auto* r = std::get_if<ReleaseStep>(&s)) return PlanRelease(*r, step);
  }

  // The VKC link of the end-effector (the chain is rebuilt per segment; link indices of the robot
  // part do not depend on what is held).
  int EndEffectorLink() const {
    return BuildVkc(world_, robot_).end_effector_link();
  }

  void PlanGoto(const GotoStep& g, StepPlan* step) {
    Segment segment;
    const Vkc vkc = BuildVkc(world_, robot_);
    if (g.X_WB) segment.goal.pose_targets.push_back(PoseTarget{vkc.base_link(), *g.X_WB});
    if (g.X_WE) segment.goal.pose_targets.push_back(PoseTarget{vkc.end_effector_link(), *g.X_WE});
    segment.goal.position_tolerance = g.tolerance.position;
    segment.goal.orientation_tolerance = g.tolerance.orientation;
    NoteHeld(step);
    PlanSegment(segment, step);
  }

  // What a failed approach candidate must undo: the world, the step and the per-step counters.
  struct Snapshot {
    WorldState world;
    StepPlan step;
    int segment_index = 0;
    int segments_done = 0;
    double clearance_sum = 0.0;
    int clearance_count = 0;
    double obstacle_min = 0.0;
    double obstacle_sum = 0.0;
    int obstacle_count = 0;
  };
  Snapshot Save(const StepPlan& step) const {
    return Snapshot{world_,           step,          segment_index_, segments_done_, clearance_sum_,
                    clearance_count_, obstacle_min_, obstacle_sum_,  obstacle_count_};
  }
  // Restores `snapshot` but keeps the work the failed attempt cost in the step's metrics.
  void Restore(const Snapshot& snapshot, StepPlan* step) {
    const StepMetrics spent = step->metrics;
    world_ = snapshot.world;
    *step = snapshot.step;
    step->metrics.sampling_time_s = spent.sampling_time_s;
    step->metrics.optimization_time_s = spent.optimization_time_s;
    step->metrics.sampled_segments = spent.sampled_segments;
    step->metrics.valid_motions = spent.valid_motions;
    step->metrics.invalid_motions = spent.invalid_motions;
    step->metrics.retries = spent.retries;
    segment_index_ = snapshot.segment_index;
    segments_done_ = snapshot.segments_done;
    clearance_sum_ = snapshot.clearance_sum;
    clearance_count_ = snapshot.clearance_count;
    obstacle_min_ = snapshot.obstacle_min;
    obstacle_sum_ = snapshot.obstacle_sum;
    obstacle_count_ = snapshot.obstacle_count;
  }

  // A free segment to a pre-pose and a straight segment from there to the final pose, planned
  // backwards: final configurations are sampled first (closest to the current one first) and the
  // straight line is traced from each back to the pre-pose, until one reaches a pre-pose
  // configuration that the free segment may end at. The free segment then goes to exactly that
  // configuration, so the straight segment cannot be blocked by the arm posture the free segment
  // happened to end in. `to_pre`'s variable targets (the open gripper) hold along the line.
  // A candidate whose traced line is blocked between its waypoints, or whose free segment or
  // traced segment then fails, is set aside and the next final configuration tried: up to
  // kApproachBatches batches of kApproachBatchSize IK solutions, each batch with its own seed
  // (metrics.approach_candidates counts the candidates planned to; a failure's message also
  // gives how many final configurations were traced).
  void PlanApproach(Segment to_pre, Segment straight, StepPlan* step) {
    CheckTime();
    auto vkc = std::make_shared<const Vkc>(BuildVkc(world_, robot_, straight.chain));
    std::unique_ptr<ConfigurationChecker> final_checker = MakeChecker(vkc, straight.allowed);
    std::unique_ptr<ConfigurationChecker> pre_checker = MakeChecker(vkc, to_pre.allowed);
    const Eigen::VectorXd start = CurrentConfiguration(world_, *vkc);
    StepGoal final_goal = straight.goal;
    for (const auto& target : to_pre.goal.variable_targets) final_goal.variable_targets.push_back(target);
    StepGoal back_goal = to_pre.goal;
    std::vector<Eigen::VectorXd> seen;
    std::optional<StepFailure> last_failure;
    int traced_count = 0;  // final configurations whose straight line was traced
    for (int batch = 0; batch < kApproachBatches; ++batch) {
      const Clock::time_point t0 = Clock::now();
      std::string why_none;
      const std::uint32_t seed =
          batch == 0 ? SegmentSeed(0) ^ 0x5bd1e995u : SegmentSeed(batch) ^ 0x27d4eb2fu;
      std::vector<Eigen::VectorXd> finals = SampleGoalConfigurations(
          *final_checker, start, final_goal, kApproachBatchSize, 400, seed, &why_none);
      step->metrics.sampling_time_s += SecondsSince(t0);
      for (const Eigen::VectorXd& x_final : finals) {
        // A later batch may find the same solutions again.
        bool known = false;
        for (const Eigen::VectorXd& s : seen)
          known = known || (s - x_final).cwiseAbs().maxCoeff() < 0.05;
        if (known) continue;
        seen.push_back(x_final);
        ++traced_count;
        CheckTime();
        const Clock::time_point t1 = Clock::now();
        std::vector<Eigen::VectorXd> traced;
        try {
          std::vector<Eigen::VectorXd> back =
              StraightPathPreferRigid(*final_checker, x_final, back_goal);
          if (!pre_checker->IsValid(back.back())) continue;
          traced.assign(back.rbegin(), back.rend());
        } catch (const StepFailure&) {
          continue;
        }
        Eigen::VectorXd where;
        const bool blocked = FirstInvalidSegment(*final_checker, traced, 0.005, &where) >= 0;
        step->metrics.sampling_time_s += SecondsSince(t1);
        if (blocked) {
          last_failure = StepFailure{PlanStatus::kCollision, "the traced segment is blocked: " +
                                                                 final_checker->Explain(where)};
          continue;
        }
        ++step->metrics.approach_candidates;
        const Snapshot snapshot = Save(*step);
        try {
          Segment pre = to_pre;
          const Eigen::VectorXd& x_pre = traced.front();
          pre.goal.variable_targets.clear();
          for (int v = 0; v < vkc->num_positions(); ++v)
            pre.goal.variable_targets.push_back({v, x_pre[v]});
          pre.goal.variable_tolerance = 1e-3;
          PlanSegment(std::move(pre), step);
          Segment line = straight;
          line.traced = std::move(traced);
          PlanSegment(std::move(line), step);
          return;
        } catch (const StepFailure& failure) {
          if (failure.status == PlanStatus::kCancelled || failure.status == PlanStatus::kTimeout) {
            throw;
          }
          Restore(snapshot, step);
          last_failure = failure;
        }
      }
    }
    const std::string tried = std::to_string(step->metrics.approach_candidates) +
                              " approach candidates tried, " + std::to_string(traced_count) +
                              " final configurations traced";
    if (step->metrics.approach_candidates == 0) {
      // No usable traced line: plan forwards (the straight segment may still succeed from where
      // the free segment ends).
      try {
        PlanSegment(std::move(to_pre), step);
        PlanSegment(std::move(straight), step);
        return;
      } catch (const StepFailure& failure) {
        if (failure.status == PlanStatus::kCancelled || failure.status == PlanStatus::kTimeout) {
          throw;
        }
        throw StepFailure{failure.status,
                          failure.message + " (" + tried + ", none traced free" +
                              (last_failure ? ": " + last_failure->message : std::string()) + ")"};
      }
    }
    throw StepFailure{last_failure->status, last_failure->message + " (" + tried + ")"};
  }

  // The hand against every link of `object` (static or held). Empty when the object has no
  // collision geometry (a pattern must match some link).
  std::vector<AllowedPair> HandAgainst(const std::string& object) const {
    std::vector<AllowedPair> pairs;
    const int index = world_.FindObject(object);
    bool has_geometry = false;
    for (const Link& l : world_.objects.at(index).model->links()) {
      has_geometry = has_geometry || !l.collisions.empty();
    }
    if (!has_geometry) return pairs;
    for (const std::string& hand : robot_hand_links_) pairs.push_back({hand, object + "/*"});
    return pairs;
  }

  // The chain's distance pairs at configuration x closer than twice the safety margin (against the
  // world without allowed pairs), and the names of the static bodies they index (empty when the
  // distances cannot be computed).
  std::vector<DistancePair> NearPairs(const Vkc& vkc, const Eigen::VectorXd& x,
                                      std::vector<std::string>* body_names) {
    auto shared = std::make_shared<const Vkc>(vkc);
    std::unique_ptr<ConfigurationChecker> checker = MakeChecker(shared, {});
    KinematicsData data = MakeKinematicsData(vkc.model());
    CalcForwardKinematics(vkc.model(), Eigen::Isometry3d::Identity(), x, &data);
    CollisionWorkspace workspace(checker->world());
    std::vector<DistancePair> distances;
    if (!SignedDistances(checker->world(), data.X_WL, 2.0 * task_.planner.safety_distance + 1e-3,
                         &workspace, &distances)) {
      return {};
    }
    for (const auto& body : checker->world().static_bodies()) body_names->push_back(body.name);
    return distances;
  }

  // Pairs between every chain link and each static body it is within the safety margin of at x:
  // the contacts of a measured start state (PlanTaskFrom), allowed while the first step moves
  // away from them.
  std::vector<AllowedPair> StartContactPairs(const Vkc& vkc, const Eigen::VectorXd& x) {
    std::vector<AllowedPair> pairs;
    std::vector<std::string> bodies;
    std::set<std::pair<std::string, std::string>> seen;
    for (const DistancePair& d : NearPairs(vkc, x, &bodies)) {
      if (d.b.is_moving() || d.distance > task_.planner.safety_distance) continue;
      const std::pair<std::string, std::string> pair{vkc.model().link(d.link_a).name,
                                                     bodies[d.b.body] + "/*"};
      if (seen.insert(pair).second) pairs.push_back({pair.first, pair.second});
    }
    return pairs;
  }

  // Pairs between (the held object and the hand) and every static body that the held object is
  // within the safety margin of at configuration x of the chain.
  std::vector<AllowedPair> TouchingPairs(const Vkc& vkc, const Eigen::VectorXd& x) {
    std::vector<AllowedPair> pairs;
    if (world_.held.empty()) return pairs;
    const std::string held = world_.objects[world_.held.back().object].name;
    std::vector<std::string> names;
    const std::vector<DistancePair> distances = NearPairs(vkc, x, &names);
    std::set<std::string> bodies;
    for (const DistancePair& d : distances) {
      if (d.b.is_moving()) continue;
      const std::string& a = vkc.model().link(d.link_a).name;
      if (a.rfind(held + "/", 0) == 0) bodies.insert(names[d.b.body]);
    }
    // Static links are named "<body>/<link>" (collision.h), so "<body>/*" matches every one.
    for (const std::string& body : bodies) {
      pairs.push_back({held + "/*", body + "/*"});
      for (const std::string& hand : robot_hand_links_) pairs.push_back({hand, body + "/*"});
    }
    return pairs;
  }

  void NoteHeld(StepPlan* step) const {
    if (world_.held.empty()) return;
    const HeldObject& h = world_.held.back();
    const ObjectState& o = world_.objects[h.object];
    step->held_object = o.name;
    step->held_link = o.model->link(h.grasped_link).name;
  }

  void PlanPick(const PickStep& p, StepPlan* step) {
    const int object = world_.FindObject(p.object);
    if (object < 0) throw StepFailure{PlanStatus::kInvalidTask, "no object '" + p.object + "'"};
    if (!world_.held.empty()) {
      throw StepFailure{PlanStatus::kInvalidTask, "something is already held: release it first"};
    }
    const ObjectState& o = world_.objects[object];
    const auto link = o.model->FindLink(p.link);
    if (!link) {
      throw StepFailure{PlanStatus::kInvalidTask, "object '" + p.object + "' has no link '" + p.link + "'"};
    }
    // Grasp frame: the step's, else the declared <link>_grasp frame, else the link's own.
    Eigen::Isometry3d X_LE = Eigen::Isometry3d::Identity();
    if (p.X_LE) {
      X_LE = *p.X_LE;
    } else if (const auto grasp = o.model->FindLink(p.link + "_grasp")) {
      const Joint& j = o.model->joint(o.model->link(*grasp).parent_joint);
      if (j.parent_link == *link && j.type == JointType::kFixed) X_LE = JointTransform(j, 0.0);
    }
    KinematicsData object_data = MakeKinematicsData(*o.model);
    CalcObjectLinkPoses(world_, object, &object_data);
    const Eigen::Isometry3d X_WE_grasp = object_data.X_WL[*link] * X_LE;
    Eigen::Isometry3d X_WE_pre = X_WE_grasp;
    X_WE_pre.translation() -= kApproachDistance * X_WE_grasp.linear().col(2);
    const int ee = EndEffectorLink();
    const Vkc robot_chain = BuildVkc(world_, robot_);
    const int gripper = robot_.gripper_joint.empty() ? -1 : VariableOf(robot_chain, robot_.gripper_joint);

    Segment to_pre;
    to_pre.goal.pose_targets = {PoseTarget{ee, X_WE_pre}};
    if (gripper >= 0) {
      to_pre.goal.variable_targets = {{gripper, robot_chain.model().PositionUpperLimits()[gripper]}};
    }
    Segment approach;
    approach.straight = true;
    approach.goal.pose_targets = {PoseTarget{ee, X_WE_grasp}};
    approach.allowed = HandAgainst(o.name);
    PlanApproach(std::move(to_pre), std::move(approach), step);

    PlanGripper(false, HandAgainst(o.name), step);
    step->events.push_back({StepEvent::Kind::kGripperClose, Now(*step), "", ""});
    Grasp(robot_, object, *link, &world_);
    step->events.push_back({StepEvent::Kind::kAttach, Now(*step), o.name, p.link});
    NoteHeld(step);

    // Free objects are lifted off their support; articulated ones stay for move_joint.
    const bool free_object =
        o.model->supporting_joints(*link).empty() && o.model->num_positions() == 0;
    if (free_object) {
      const Vkc held_chain = BuildVkc(world_, robot_);
      Segment lift;
      lift.straight = true;
      Eigen::Isometry3d X_WE_lift = X_WE_grasp;
      X_WE_lift.translation().z() += kLiftHeight;
      lift.goal.pose_targets = {PoseTarget{held_chain.end_effector_link(), X_WE_lift}};
      lift.allowed = TouchingPairs(held_chain, CurrentConfiguration(world_, held_chain));
      for (const AllowedPair& a : HandAgainst(o.name)) lift.allowed.push_back(a);
      PlanSegment(lift, step);
    }
  }

  void PlanPlace(const PlaceStep& p, StepPlan* step) {
    if (world_.held.empty() || world_.objects[world_.held.back().object].name != p.object) {
      throw StepFailure{PlanStatus::kInvalidTask, "object '" + p.object + "' is not held"};
    }
    NoteHeld(step);
    const int object = world_.held.back().object;
    const Vkc chain = BuildVkc(world_, robot_);
    const int root = chain.ObjectLink(static_cast<int>(world_.held.size()) - 1,
                                      world_.objects[object].model->root_link());
    Eigen::Isometry3d X_WO_pre = p.X_WO;
    if (p.straight) {
      // The object moves along its own −z into place (a bulb screw-first into its socket).
      X_WO_pre.translation() += kStraightDistance * p.X_WO.linear().col(2);
    } else {
      X_WO_pre.translation().z() += kPlaceClearance;
    }
    Segment to_pre;
    to_pre.goal.pose_targets = {PoseTarget{root, X_WO_pre}};
    to_pre.goal.position_tolerance = p.tolerance.position;
    to_pre.goal.orientation_tolerance = p.tolerance.orientation;
    // The final segment may touch what the object rests on at the target: find it there.
    Segment final_segment;
    final_segment.straight = true;
    final_segment.goal.pose_targets = {PoseTarget{root, p.X_WO}};
    final_segment.goal.position_tolerance = p.tolerance.position;
    final_segment.goal.orientation_tolerance = p.tolerance.orientation;
    {
      const Vkc at_pre = BuildVkc(world_, robot_);
      Eigen::VectorXd x = CurrentConfiguration(world_, at_pre);
      IkWorkspace ik(at_pre.model());
      SolveIk(at_pre.model(), final_segment.goal.pose_targets, {}, {}, &x, &ik);
      final_segment.allowed = TouchingPairs(at_pre, x);
    }
    PlanApproach(std::move(to_pre), std::move(final_segment), step);
    step->target_object_pose = p.X_WO;
    step->target_tolerance = p.tolerance.position;
    if (p.into_object) step->target_container = *p.into_object + "/" + p.into_link.value_or("");
    if (p.release) {
      ReleaseStep release;
      PlanReleaseInto(release, p.into_object, p.into_link, step);
    }
  }

  void PlanMoveJoint(const MoveJointStep& m, StepPlan* step) {
    if (world_.held.empty() || world_.objects[world_.held.back().object].name != m.object) {
      throw StepFailure{PlanStatus::kInvalidTask, "object '" + m.object + "' is not held"};
    }
    NoteHeld(step);
    Segment segment;
    segment.chain.movable_object_joints = {m.joint};
    segment.chain.closed_chain = true;
    const Vkc chain = BuildVkc(world_, robot_, segment.chain);
    const int variable = VariableOf(chain, m.object + "/" + m.joint);
    if (variable < 0) {
      throw StepFailure{PlanStatus::kInvalidTask, "joint '" + m.joint + "' of '" + m.object +
                                                      "' is not moved by the held link"};
    }
    double to = chain.variables()[variable].sign * m.to;
    if (chain.model().joint(chain.model().position_joint(variable)).type ==
        JointType::kContinuous) {
      // A continuous joint's target is an angle: reach it the short way from where the joint is.
      const double now = CurrentConfiguration(world_, chain)[variable];
      to = now + std::remainder(to - now, 2.0 * M_PI);
    }
    segment.goal.variable_targets = {{variable, to}};
    // The object's base rests on what it stands on (a cabinet on the floor) by design.
    segment.allowed = TouchingPairs(chain, CurrentConfiguration(world_, chain));
    segment.goal.variable_tolerance = m.tolerance;
    if (Decoupled()) {
      segment.traced = FollowJoint(segment);
      segment.straight = true;
    }
    PlanSegment(segment, step);
    step->target_joint = m.object + "/" + m.joint;
    step->target_joint_value = m.to;
    step->target_tolerance = m.tolerance;
  }

  void PlanRelease(const ReleaseStep& r, StepPlan* step) {
    PlanReleaseInto(r, std::nullopt, std::nullopt, step);
  }

  void PlanReleaseInto(const ReleaseStep& r, const std::optional<std::string>& into_object,
                       const std::optional<std::string>& into_link, StepPlan* step) {
    if (world_.held.empty()) throw StepFailure{PlanStatus::kInvalidTask, "nothing is held"};
    NoteHeld(step);
    const int object = world_.held.back().object;
    const std::string name = world_.objects[object].name;
    const std::vector<AllowedPair> hand = HandAgainst(name);
    // Opening happens while holding (the chain still carries the object).
    {
      auto vkc = std::make_shared<const Vkc>(BuildVkc(world_, robot_));
      const int g = robot_.gripper_joint.empty() ? -1 : VariableOf(*vkc, robot_.gripper_joint);
      if (g >= 0) {
        const Eigen::VectorXd start = CurrentConfiguration(world_, *vkc);
        Eigen::VectorXd end = start;
        end[g] = vkc->model().PositionUpperLimits()[g];
        ApplyConfiguration(*vkc, end, &world_);
        AppendToTrajectory(*vkc, {start, end}, step);
      }
    }
    step->events.push_back({StepEvent::Kind::kGripperOpen, Now(*step), "", ""});
    int parent = -1;
    int parent_link = -1;
    if (into_object) {
      parent = world_.FindObject(*into_object);
      if (parent < 0) throw StepFailure{PlanStatus::kInvalidTask, "no object '" + *into_object + "'"};
      const Model& pm = *world_.objects[parent].model;
      const auto l = into_link ? pm.FindLink(*into_link) : std::optional<int>(pm.root_link());
      if (!l) throw StepFailure{PlanStatus::kInvalidTask, "no link '" + into_link.value_or("") + "'"};
      parent_link = *l;
    }
    Release(parent, parent_link, &world_);
    step->events.push_back({StepEvent::Kind::kDetach, Now(*step), name,
                            into_object ? *into_object + "/" + into_link.value_or("") : ""});
    if (r.retreat > 0.0) {
      const Vkc chain = BuildVkc(world_, robot_);
      KinematicsData data = MakeKinematicsData(chain.model());
      CalcForwardKinematics(chain.model(), Eigen::Isometry3d::Identity(),
                            CurrentConfiguration(world_, chain), &data);
      Eigen::Isometry3d X_WE = data.X_WL[chain.end_effector_link()];
      X_WE.translation() -= r.retreat * X_WE.linear().col(2);
      Segment retreat;
      retreat.straight = true;
      retreat.goal.pose_targets = {PoseTarget{chain.end_effector_link(), X_WE}};
      retreat.allowed = hand;
      try {
        PlanSegment(retreat, step);
      } catch (const StepFailure& back) {
        // Backing out along the approach is blocked (a wrist inside a drawer, under its front
        // panel): rise straight up by the same distance instead.
        if (back.status == PlanStatus::kCancelled) throw;
        Eigen::Isometry3d X_WE_up = X_WE;
        X_WE_up.translation() = X_WE.translation() + r.retreat * X_WE.linear().col(2) +
                                Eigen::Vector3d(0.0, 0.0, r.retreat);
        retreat.goal.pose_targets = {PoseTarget{chain.end_effector_link(), X_WE_up}};
        try {
          PlanSegment(retreat, step);
        } catch (const StepFailure& up) {
          throw StepFailure{up.status, "the retreat is blocked backwards (" + back.message +
                                           ") and upwards (" + up.message + ")"};
        }
      }
    }
  }

  const Task& task_;
  PlanningContext context_;
  Clock::time_point start_time_;
  ChainRobot robot_;
  WorldState world_;
  PlanResult result_;
  std::vector<std::string> robot_hand_links_;
  int step_index_ = 0;
  int segment_index_ = 0;
  int segments_done_ = 0;
  // PlanTaskFrom: the plan starts from a measured state; the contacts of that state (allowed
  // during its first step, first_step_).
  bool measured_start_ = false;
  int first_step_ = 0;
  std::optional<std::vector<AllowedPair>> start_pairs_;
  double clearance_sum_ = 0.0;
  int clearance_count_ = 0;
  double obstacle_min_ = kObstacleClearanceCap;
  double obstacle_sum_ = 0.0;
  int obstacle_count_ = 0;
};

}  // namespace

PlanResult PlanTask(const Task& task, const PlanningContext& context) {
  if (!task.goals.empty()) return PlanGoalTask(task, context);
  TaskPlanner planner(task, context);
  return planner.Run();
}

PlanResult PlanTaskFrom(const Task& task, const WorldState& world, const PlanningContext& context) {
  TaskPlanner planner(task, context);
  return planner.Run(&world);
}

StepPlan PlanTaskStep(const Task& task, const WorldState& world, int step,
                      const PlanningContext& context) {
  TaskPlanner planner(task, context);
  return planner.RunStep(world, step);
}

}  // namespace uamp::planner
