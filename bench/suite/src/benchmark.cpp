#include "uamp/bench/benchmark.h"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <exception>
#include <limits>
#include <map>
#include <random>
#include <sstream>

#include "scene_parts.h"
#include "uamp/model/demand.h"
#include "uamp/planner/sampling.h"
#include "uamp/planner/task_planner.h"

namespace uamp::planner {

std::vector<BenchmarkConfiguration> BenchmarkConfigurations(
    const std::vector<std::string>& samplers, const std::vector<std::string>& refinements,
    const std::vector<std::string>& models) {
  std::vector<BenchmarkConfiguration> configurations;
  for (const std::string& model : models) {
    for (const std::string& sampler : samplers) {
      for (const std::string& refinement : refinements) {
        configurations.push_back(BenchmarkConfiguration{sampler, refinement, model});
      }
    }
  }
  return configurations;
}

namespace {

using suite_detail::BoxObject;
using suite_detail::Draw;
using suite_detail::Fixed;
using suite_detail::IsGround;
using suite_detail::PlanarMove;
using suite_detail::Yaw;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The world-frame goal positions of a task's steps.
std::vector<Eigen::Vector3d> GoalPositions(const Task& task) {
  std::vector<Eigen::Vector3d> goals;
  for (const Step& step : task.steps) {
    if (const auto* g = std::get_if<GotoStep>(&step)) {
      if (g->X_WB) goals.push_back(g->X_WB->translation());
      if (g->X_WE) goals.push_back(g->X_WE->translation());
    } else if (const auto* p = std::get_if<PlaceStep>(&step)) {
      goals.push_back(p->X_WO.translation());
    }
  }
  return goals;
}

}  // namespace

Task PerturbTask(const Task& task, std::uint32_t seed, const PerturbationRanges& ranges,
                 std::string* description) {
  Draw draw(seed);
  Task variant = task;
  std::ostringstream what;

  // The scene moves rigidly about the centroid of its objects (the ground excluded).
  Eigen::Vector3d pivot = Eigen::Vector3d::Zero();
  int counted = 0;
  for (const SceneObject& object : task.scene) {
    if (IsGround(object)) continue;
    pivot += object.X_WO.translation();
    ++counted;
  }
  if (counted > 0) pivot /= counted;
  pivot.z() = 0.0;
  const Eigen::Vector3d scene_shift(draw.Symmetric(ranges.scene_translation_m),
                                    draw.Symmetric(ranges.scene_translation_m), 0.0);
  const double scene_yaw = draw.Symmetric(ranges.scene_yaw_rad);
  const Eigen::Isometry3d X_scene = PlanarMove(scene_shift, scene_yaw, pivot);
  what << "scene moved by (" << Fixed(scene_shift.x()) << ", " << Fixed(scene_shift.y())
       << ") m, yaw " << Fixed(scene_yaw) << " rad;";
  for (SceneObject& object : variant.scene) {
    if (!IsGround(object)) object.X_WO = X_scene * object.X_WO;
  }
  for (Step& step : variant.steps) {
    if (auto* g = std::get_if<GotoStep>(&step)) {
      if (g->X_WB) *g->X_WB = X_scene * *g->X_WB;
      if (g->X_WE) *g->X_WE = X_scene * *g->X_WE;
    } else if (auto* p = std::get_if<PlaceStep>(&step)) {
      p->X_WO = X_scene * p->X_WO;
    }
  }

  const Eigen::Vector3d start_shift(draw.Symmetric(ranges.start_translation_m),
                                    draw.Symmetric(ranges.start_translation_m),
                                    draw.Symmetric(0.5 * ranges.start_translation_m));
  const double start_yaw = draw.Symmetric(ranges.start_yaw_rad);
  variant.start.X_WB.translation() += start_shift;
  variant.start.X_WB.linear() = Yaw(start_yaw).linear() * variant.start.X_WB.linear();
  what << " start moved by (" << Fixed(start_shift.x()) << ", " << Fixed(start_shift.y()) << ", "
       << Fixed(start_shift.z()) << ") m, yaw " << Fixed(start_yaw) << " rad;";

  for (SceneObject& object : variant.scene) {
    const bool free = object.movable && (!object.model || object.model->num_positions() == 0);
    if (!free || IsGround(object)) continue;
    const Eigen::Vector3d shift(draw.Symmetric(ranges.object_translation_m),
                                draw.Symmetric(ranges.object_translation_m), 0.0);
    const double yaw = draw.Symmetric(ranges.object_yaw_rad);
    object.X_WO = PlanarMove(shift, yaw, object.X_WO.translation()) * object.X_WO;
    what << " " << object.name << " moved by (" << Fixed(shift.x()) << ", " << Fixed(shift.y())
         << ") m, yaw " << Fixed(yaw) << " rad;";
  }

  // Extra obstacles, kept away from the objects and the goals.
  std::vector<Eigen::Vector2d> keep_away;
  for (const SceneObject& object : variant.scene) {
    if (!IsGround(object)) keep_away.push_back(object.X_WO.translation().head<2>());
  }
  for (const Eigen::Vector3d& g : GoalPositions(variant)) keep_away.push_back(g.head<2>());
  const Eigen::Vector2d p_start = variant.start.X_WB.translation().head<2>();
  for (int k = 0; k < ranges.extra_obstacles; ++k) {
    for (int attempt = 0; attempt < 100; ++attempt) {
      const double angle = draw.Uniform(-M_PI, M_PI);
      const double r = draw.Uniform(0.6, 1.6);
      const Eigen::Vector2d p = p_start + r * Eigen::Vector2d(std::cos(angle), std::sin(angle));
      const Eigen::Vector3d size(draw.Uniform(0.1, 0.3), draw.Uniform(0.1, 0.3),
                                 draw.Uniform(0.3, 1.2));
      bool clear = true;
      for (const Eigen::Vector2d& q : keep_away) clear = clear && (p - q).norm() >= 0.6;
      if (!clear) continue;
      SceneObject box = BoxObject("obstacle" + std::to_string(k), size,
                                  Eigen::Vector3d(p.x(), p.y(), 0.5 * size.z()));
      variant.scene.push_back(box);
      keep_away.push_back(p);
      what << " obstacle" << k << " " << Fixed(size.x(), 2) << "×" << Fixed(size.y(), 2) << "×"
           << Fixed(size.z(), 2) << " m at (" << Fixed(p.x()) << ", " << Fixed(p.y()) << ");";
      break;
    }
  }
  if (description) *description = what.str();
  return variant;
}

std::vector<SceneObject> WindowScene(double window_y, double window_z) {
  constexpr double kHalfWidth = 2.0;  // the wall spans y ∈ [−2, 2]
  constexpr double kHeight = 2.5;
  constexpr double kHalfWindow = 0.45;
  const double left = window_y - kHalfWindow + kHalfWidth;
  const double right = kHalfWidth - (window_y + kHalfWindow);
  const double bottom = window_z - kHalfWindow;
  const double top = kHeight - (window_z + kHalfWindow);
  return {
      BoxObject("floor", {8, 8, 0.02}, {0, 0, -0.01}),
      BoxObject("wall_left", {0.1, left, kHeight}, {0, -kHalfWidth + 0.5 * left, 0.5 * kHeight}),
      BoxObject("wall_right", {0.1, right, kHeight}, {0, kHalfWidth - 0.5 * right, 0.5 * kHeight}),
      BoxObject("wall_bottom", {0.1, 2 * kHalfWindow, bottom}, {0, window_y, 0.5 * bottom}),
      BoxObject("wall_top", {0.1, 2 * kHalfWindow, top}, {0, window_y, kHeight - 0.5 * top})};
}

std::vector<SceneObject> PillarGrove(const std::vector<Eigen::Vector2d>& p_W_pillars) {
  std::vector<SceneObject> scene{BoxObject("floor", {8, 8, 0.02}, {0, 0, -0.01})};
  for (std::size_t k = 0; k < p_W_pillars.size(); ++k) {
    SceneObject pillar;
    pillar.name = "pillar" + std::to_string(k);
    pillar.kind = ObjectKind::kCylinder;
    pillar.radius = 0.1;
    pillar.length = 2.5;
    pillar.X_WO.translation() << p_W_pillars[k].x(), p_W_pillars[k].y(), 1.25;
    scene.push_back(pillar);
  }
  return scene;
}

std::vector<SceneObject> GroveScene() {
  std::vector<Eigen::Vector2d> pillars;
  for (double x : {-0.7, 0.7}) {
    for (double y : {-0.9, 0.0, 0.9}) pillars.emplace_back(x, y);
  }
  for (double y : {-0.45, 0.45}) pillars.emplace_back(0.0, y);
  return PillarGrove(pillars);
}

Task FreeFlightTask(const RobotSpec& robot, std::vector<SceneObject> scene,
                    const Eigen::Vector3d& p_W_start, const Eigen::Vector3d& p_W_goal,
                    const std::string& name) {
  Task task;
  task.name = name;
  task.robot = robot;
  task.start.X_WB.translation() = p_W_start;
  task.scene = std::move(scene);
  GotoStep step;
  step.X_WB = Eigen::Isometry3d::Identity();
  step.X_WB->translation() = p_W_goal;
  task.steps.push_back(step);
  return task;
}

std::vector<BenchmarkProblem> StepProblems(const Task& task, const std::string& name,
                                           const std::string& family, std::string* note) {
  std::vector<std::pair<int, WorldState>> starts;
  PlanningContext context;
  context.on_step_start = [&starts](int step, const WorldState& world) {
    starts.emplace_back(step, world);
  };
  // The problems of a task do not depend on what the process planned before.
  ReseedOmpl(task.planner.seed);
  const PlanResult plan = PlanTask(task, context);
  if (note) {
    note->clear();
    if (plan.status != PlanStatus::kSuccess) *note = name + ": " + plan.message;
    if (plan.failed_step >= 0 && plan.failed_step + 1 < static_cast<int>(task.steps.size())) {
      *note += "; steps " + std::to_string(plan.failed_step + 1) + "–" +
               std::to_string(task.steps.size() - 1) + " not reached";
    }
  }
  std::vector<BenchmarkProblem> problems;
  for (auto& [step, world] : starts) {
    BenchmarkProblem problem;
    std::string index = std::to_string(step);
    if (index.size() < 2) index = "0" + index;
    problem.name = name + "/" + index + "_" + StepActionName(task.steps[step]);
    problem.family = family;
    problem.task = task;
    problem.step = step;
    problem.start = std::move(world);
    problem.description = "step " + std::to_string(step) + " (" + StepActionName(task.steps[step]) +
                          ") of task '" + task.name + "'";
    problems.push_back(std::move(problem));
  }
  return problems;
}

const char* BenchmarkStatusName(BenchmarkStatus status) {
  switch (status) {
    case BenchmarkStatus::kUnknown:
      return "Unknown status";
    case BenchmarkStatus::kInvalidStart:
      return "Invalid start";
    case BenchmarkStatus::kInvalidGoal:
      return "Invalid goal";
    case BenchmarkStatus::kUnrecognizedGoal:
      return "Unrecognized goal type";
    case BenchmarkStatus::kTimeout:
      return "Timeout";
    case BenchmarkStatus::kApproximate:
      return "Approximate solution";
    case BenchmarkStatus::kExact:
      return "Exact solution";
    case BenchmarkStatus::kCrash:
      return "Crash";
  }
  return "Unknown status";
}

Task ConfigureTaskRun(const Task& task, const BenchmarkConfiguration& configuration,
                      std::uint32_t seed, double sampling_time_s) {
  Task configured = task;
  configured.planner.sampler = configuration.sampler;
  configured.planner.optimizer =
      configuration.refinement == "nlopt" ? std::string(kDefaultOptimizer) : "none";
  configured.planner.mode = configuration.model;
  configured.planner.seed = seed;
  if (sampling_time_s > 0.0) configured.planner.sampling_time_s = sampling_time_s;
  return configured;
}

BenchmarkRun RunBenchmark(const BenchmarkProblem& problem,
                          const BenchmarkConfiguration& configuration, std::uint32_t seed,
                          double sampling_time_s) {
  BenchmarkRun run;
  const std::clock_t cpu_start = std::clock();
  try {
    const Task task = ConfigureTaskRun(problem.task, configuration, seed, sampling_time_s);
    ReseedOmpl(seed);
    const StepPlan step = PlanTaskStep(task, problem.start, problem.step);
    BenchmarkNumbers& n = run.numbers;
    const StepMetrics& m = step.metrics;
    n.solved = step.status == PlanStatus::kSuccess;
    switch (step.status) {
      case PlanStatus::kSuccess:
        n.status = BenchmarkStatus::kExact;
        break;
      case PlanStatus::kInvalidStart:
        n.status = BenchmarkStatus::kInvalidStart;
        break;
      case PlanStatus::kInfeasible:
        n.status = BenchmarkStatus::kInvalidGoal;
        break;
      case PlanStatus::kNoPath:
      case PlanStatus::kTimeout:
        n.status = BenchmarkStatus::kTimeout;
        break;
      default:
        n.status = BenchmarkStatus::kUnknown;
    }
    n.time_s = m.total_time_s;
    n.sampling_time_s = m.sampling_time_s;
    n.optimization_time_s = m.optimization_time_s;
    n.retries = m.retries;
    n.sampled_segments = m.sampled_segments;
    const std::int64_t motions = m.valid_motions + m.invalid_motions;
    n.valid_segment_fraction =
        motions > 0 ? static_cast<double>(m.valid_motions) / static_cast<double>(motions) : kNaN;
    if (n.solved) {
      n.seed_length = m.seed_path_length;
      n.seed_smoothness = m.seed_smoothness;
      n.length = m.path_length;
      n.smoothness = m.smoothness;
      n.base_length_m = m.base_path_length_m;
      n.arm_length_rad = m.arm_path_length_rad;
      n.min_clearance_m = m.min_obstacle_clearance_m;
      n.mean_clearance_m = m.mean_obstacle_clearance_m;
      n.min_any_clearance_m = m.min_clearance_m;
      n.max_chain_error = m.max_chain_error;
      n.goal_error = m.goal_error;
      n.duration_s = m.duration_s;
      n.waypoints = m.waypoints;
      n.optimized = m.optimizer_outcome.rfind("optimized", 0) == 0;
    } else {
      for (double* v :
           {&n.seed_length, &n.seed_smoothness, &n.length, &n.smoothness, &n.base_length_m,
            &n.arm_length_rad, &n.min_clearance_m, &n.mean_clearance_m, &n.min_any_clearance_m,
            &n.max_chain_error, &n.goal_error, &n.duration_s}) {
        *v = kNaN;
      }
    }
    run.plan_status = PlanStatusName(step.status);
    run.message = step.message;
    n.cpu_time_s = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  } catch (const std::exception& e) {
    run.numbers = BenchmarkNumbers{};
    run.numbers.status = BenchmarkStatus::kCrash;
    run.plan_status = "crash";
    run.message = std::string("exception: ") + e.what();
  }
  return run;
}

std::uint32_t RunSeed(std::uint32_t suite_seed, int problem, int run) {
  std::uint64_t h = 0x9e3779b97f4a7c15ull ^ suite_seed;
  for (std::uint64_t v : {static_cast<std::uint64_t>(problem), static_cast<std::uint64_t>(run)}) {
    h ^= v + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
    h *= 0xbf58476d1ce4e5b9ull;
    h ^= h >> 31;
  }
  return static_cast<std::uint32_t>(h ^ (h >> 32)) | 1u;
}

double Quantile(std::vector<double> values, double p) {
  values.erase(
      std::remove_if(values.begin(), values.end(), [](double v) { return !std::isfinite(v); }),
      values.end());
  if (values.empty()) return kNaN;
  std::sort(values.begin(), values.end());
  const double position = p * static_cast<double>(values.size() - 1);
  const std::size_t below = static_cast<std::size_t>(std::floor(position));
  const std::size_t above = std::min(values.size() - 1, below + 1);
  const double t = position - static_cast<double>(below);
  return (1.0 - t) * values[below] + t * values[above];
}

double Median(std::vector<double> values) { return Quantile(std::move(values), 0.5); }

TaskRunStatistics SummarizeTaskRuns(const std::vector<const TaskRun*>& runs) {
  TaskRunStatistics s;
  std::vector<double> planning, length, position, attitude, rtf;
  std::map<std::string, int> failures;
  s.max_step_position_rmse_m = kNaN;
  s.max_step_attitude_rmse_rad = kNaN;
  for (const TaskRun* run : runs) {
    const TaskRunNumbers& n = run->numbers;
    ++s.runs;
    if (n.crashed) ++s.crashed;
    if (n.planned) {
      ++s.planned;
      planning.push_back(n.planning_time_s);
      length.push_back(n.path_length);
    }
    if (n.physical_success) ++s.physically_succeeded;
    if (n.simulated) {
      position.push_back(n.position_rmse_m);
      attitude.push_back(n.attitude_rmse_rad);
      rtf.push_back(n.real_time_factor);
      s.max_step_position_rmse_m =
          std::isnan(s.max_step_position_rmse_m)
              ? n.worst_step_position_rmse_m
              : std::max(s.max_step_position_rmse_m, n.worst_step_position_rmse_m);
      s.max_step_attitude_rmse_rad =
          std::isnan(s.max_step_attitude_rmse_rad)
              ? n.worst_step_attitude_rmse_rad
              : std::max(s.max_step_attitude_rmse_rad, n.worst_step_attitude_rmse_rad);
    }
    if (!n.physical_success) ++failures[run->status + ": " + run->message];
  }
  s.median_planning_time_s = Median(planning);
  s.median_path_length = Median(length);
  s.median_position_rmse_m = Median(position);
  s.median_attitude_rmse_rad = Median(attitude);
  s.median_real_time_factor = Median(rtf);
  for (const auto& [message, count] : failures) {
    if (count > s.top_failure_count) {
      s.top_failure = message;
      s.top_failure_count = count;
    }
  }
  return s;
}

BenchmarkStatistics Summarize(const std::vector<const BenchmarkRun*>& runs) {
  BenchmarkStatistics s;
  std::vector<double> time, cpu_time, sampling, optimization, seed_length, length, smoothness,
      min_clearance, mean_clearance;
  std::map<std::string, int> failures;
  s.max_chain_error = kNaN;
  s.max_goal_error = kNaN;
  for (const BenchmarkRun* run : runs) {
    const BenchmarkNumbers& n = run->numbers;
    ++s.runs;
    if (n.status == BenchmarkStatus::kCrash) ++s.crashed;
    time.push_back(n.time_s);
    cpu_time.push_back(n.cpu_time_s);
    sampling.push_back(n.sampling_time_s);
    optimization.push_back(n.optimization_time_s);
    if (!n.solved) {
      ++failures[run->plan_status + ": " + run->message];
      continue;
    }
    ++s.solved;
    if (n.optimized) ++s.optimized;
    seed_length.push_back(n.seed_length);
    length.push_back(n.length);
    smoothness.push_back(n.smoothness);
    min_clearance.push_back(n.min_clearance_m);
    mean_clearance.push_back(n.mean_clearance_m);
    s.max_chain_error = std::isnan(s.max_chain_error)
                            ? n.max_chain_error
                            : std::max(s.max_chain_error, n.max_chain_error);
    s.max_goal_error =
        std::isnan(s.max_goal_error) ? n.goal_error : std::max(s.max_goal_error, n.goal_error);
  }
  s.success_rate = s.runs > 0 ? static_cast<double>(s.solved) / s.runs : kNaN;
  s.median_time_s = Median(time);
  s.p90_time_s = Quantile(time, 0.9);
  s.median_cpu_time_s = Median(cpu_time);
  s.p90_cpu_time_s = Quantile(cpu_time, 0.9);
  s.median_sampling_time_s = Median(sampling);
  s.median_optimization_time_s = Median(optimization);
  s.median_seed_length = Median(seed_length);
  s.median_length = Median(length);
  s.p90_length = Quantile(length, 0.9);
  s.median_smoothness = Median(smoothness);
  s.median_min_clearance_m = Median(min_clearance);
  s.median_mean_clearance_m = Median(mean_clearance);
  for (const auto& [message, count] : failures) {
    if (count > s.top_failure_count) {
      s.top_failure = message;
      s.top_failure_count = count;
    }
  }
  return s;
}

PairedRatio PairedMedianRatio(const std::vector<const BenchmarkRun*>& a,
                              const std::vector<const BenchmarkRun*>& b, BenchmarkMetric metric) {
  UAMP_DEMAND(a.size() == b.size(), "paired runs of the same problems and run indices");
  std::vector<double> ratios;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!a[i]->numbers.solved || !b[i]->numbers.solved) continue;
    double x = 0.0, y = 0.0;
    switch (metric) {
      case BenchmarkMetric::kTime:
        x = a[i]->numbers.time_s;
        y = b[i]->numbers.time_s;
        break;
      case BenchmarkMetric::kCpuTime:
        x = a[i]->numbers.cpu_time_s;
        y = b[i]->numbers.cpu_time_s;
        break;
      case BenchmarkMetric::kLength:
        x = a[i]->numbers.length;
        y = b[i]->numbers.length;
        break;
      case BenchmarkMetric::kSmoothness:
        x = a[i]->numbers.smoothness;
        y = b[i]->numbers.smoothness;
        break;
      case BenchmarkMetric::kMeanClearance:
        x = a[i]->numbers.mean_clearance_m;
        y = b[i]->numbers.mean_clearance_m;
        break;
    }
    if (std::isfinite(x) && std::isfinite(y) && y > 0.0) ratios.push_back(x / y);
  }
  return PairedRatio{Median(ratios), static_cast<int>(ratios.size())};
}

std::vector<const BenchmarkRun*> ConfigurationRuns(const BenchmarkResults& results, int c) {
  std::vector<const BenchmarkRun*> runs;
  for (const auto& problem : results.runs) {
    for (const BenchmarkRun& run : problem.at(c)) runs.push_back(&run);
  }
  return runs;
}

}  // namespace uamp::planner
