// The optimisation stage of a planning step: resample the seed, solve, re-check, fall back.

#include "uamp/planner/optimization.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <optional>
#include <sstream>
#include <tuple>

#include "uamp/collision/collision.h"
#include "uamp/model/ik.h"

namespace uamp::planner {

namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

std::string Format(const char* format, double a, double b = 0.0, double c = 0.0) {
  char buffer[256];
  std::snprintf(buffer, sizeof(buffer), format, a, b, c);
  return buffer;
}

double MaxStep(const std::vector<Eigen::VectorXd>& path) {
  double worst = 0.0;
  for (std::size_t t = 1; t < path.size(); ++t) {
    worst = std::max(worst, (path[t] - path[t - 1]).cwiseAbs().maxCoeff());
  }
  return worst;
}

double MaxStepChange(const std::vector<Eigen::VectorXd>& path) {
  double worst = 0.0;
  for (std::size_t t = 1; t + 1 < path.size(); ++t) {
    worst = std::max(worst, (path[t + 1] - 2.0 * path[t] + path[t - 1]).cwiseAbs().maxCoeff());
  }
  return worst;
}

// Resampled waypoints of a closed-chain path lie on chords of the chain manifold (straight lines
// between the seed's points), off it by up to the chords' sagitta. Each is projected back by IK on
// the chain residual from where it is (the last keeps its goal variables); a waypoint whose
// projection fails or jumps stays as it was.
void ProjectOntoChain(const Vkc& vkc, const StepGoal& goal, std::vector<Eigen::VectorXd>* path) {
  const Model& model = vkc.model();
  const ClosedChain& chain = *vkc.closed_chain();
  IkWorkspace workspace(model);
  IkOptions options;
  options.tolerance = 1e-9;
  options.max_iterations = 30;
  const std::vector<PoseTarget> targets{PoseTarget{chain.link, chain.X_WB_fixed, chain.weights}};
  std::vector<bool> fixed(model.num_positions(), false);
  for (std::size_t t = 1; t < path->size(); ++t) {
    if (t + 1 == path->size()) {
      for (const auto& [index, value] : goal.variable_targets) fixed[index] = true;
    }
    Eigen::VectorXd x = (*path)[t];
    const IkResult result = SolveIk(model, targets, fixed, options, &x, &workspace);
    if (result.converged && (x - (*path)[t]).cwiseAbs().maxCoeff() < 0.05) (*path)[t] = x;
  }
}

// The closest checked pair at x, for messages.
std::string ClosestPair(const ConfigurationChecker& checker, const Eigen::VectorXd& x) {
  const Model& model = checker.vkc().model();
  KinematicsData data = MakeKinematicsData(model);
  CalcForwardKinematics(model, Eigen::Isometry3d::Identity(), x, &data);
  CollisionWorkspace workspace(checker.world());
  DistancePair closest;
  MinDistance(checker.world(), data.X_WL, &workspace, std::numeric_limits<double>::infinity(),
              &closest);
  return closest.link_a >= 0 ? DescribePair(checker.world(), closest.link_a, closest.b)
                             : "no pair";
}

// Why a configuration between two waypoints is not collision-free.
std::string DescribeCollision(const ConfigurationChecker& checker, const Eigen::VectorXd& x) {
  const Model& model = checker.vkc().model();
  KinematicsData data = MakeKinematicsData(model);
  CalcForwardKinematics(model, Eigen::Isometry3d::Identity(), x, &data);
  CollisionWorkspace workspace(checker.world());
  CollidingPair pair;
  if (InCollision(checker.world(), data.X_WL, &workspace, &pair)) {
    return DescribePair(checker.world(), pair.link_a, pair.b);
  }
  return "unknown pair";
}

}  // namespace

CollisionClearance::CollisionClearance(const CollisionWorld& world)
    : world_(world),
      workspace_(world),
      gradient_(world.moving_model().num_positions()) {}

std::int64_t CollisionClearance::Key(int link_a, const CollisionLinkId& b) {
  return (static_cast<std::int64_t>(link_a) << 40) |
         (static_cast<std::int64_t>(b.body + 1) << 20) | static_cast<std::int64_t>(b.link);
}

std::string CollisionClearance::DescribePair(std::int64_t key) const {
  const int link_a = static_cast<int>(key >> 40);
  const CollisionLinkId b{static_cast<int>((key >> 20) & 0xFFFFF) - 1,
                          static_cast<int>(key & 0xFFFFF)};
  return planner::DescribePair(world_, link_a, b);
}

void CollisionClearance::Calc(const Eigen::Ref<const Eigen::VectorXd>&,
                              const KinematicsData& kinematics, double max_distance,
                              std::vector<ClearancePair>* pairs, std::vector<double>* gradients) {
  const int n = static_cast<int>(gradient_.size());
  if (!SignedDistances(world_, kinematics.X_WL, max_distance, &workspace_, &pairs_)) {
    // A non-finite pose: a deep penetration without a gradient makes the point infeasible.
    pairs->push_back({-1, -1.0});
    gradients->insert(gradients->end(), n, 0.0);
    return;
  }
  for (const DistancePair& pair : pairs_) {
    CalcSignedDistanceGradient(world_, kinematics, pair, &workspace_, gradient_);
    pairs->push_back({Key(pair.link_a, pair.b), pair.distance});
    gradients->insert(gradients->end(), gradient_.data(), gradient_.data() + n);
  }
}

const char* OptimizationStatusName(OptimizationStatus status) {
  switch (status) {
    case OptimizationStatus::kOptimized:
      return "optimized";
    case OptimizationStatus::kSeedKept:
      return "seed kept";
    case OptimizationStatus::kSkipped:
      return "skipped";
    case OptimizationStatus::kFailed:
      return "failed";
    case OptimizationStatus::kCancelled:
      return "cancelled";
    case OptimizationStatus::kTimedOut:
      return "timed out";
  }
  return "unknown";
}

TrajectoryMeasures CheckTrajectory(const ConfigurationChecker& checker,
                                   const std::vector<Eigen::VectorXd>& path,
                                   const Eigen::VectorXd& start, const StepGoal& goal,
                                   const OptimizationOptions& options, double safety_distance,
                                   double max_step, double max_step_change) {
  TrajectoryMeasures m;
  auto fail = [&](const std::string& why) {
    if (m.problem.empty()) m.problem = why;
  };
  try {
    const Vkc& vkc = checker.vkc();
    const Model& model = vkc.model();
    const int n = vkc.num_positions();
    if (path.empty()) {
      m.problem = "the path is empty";
      return m;
    }
    for (std::size_t t = 0; t < path.size(); ++t) {
      if (path[t].size() != n || !path[t].allFinite()) {
        m.problem = "waypoint " + std::to_string(t) + " is not a finite configuration of " +
                    std::to_string(n) + " values";
        return m;
      }
    }
    const Eigen::VectorXd weights =
        options.variable_weights.size() == n ? options.variable_weights : Eigen::VectorXd();
    m.length = PathLength(path, weights);
    m.smoothness = PathSmoothness(path, weights);
    m.max_step = MaxStep(path);
    m.max_step_change = MaxStepChange(path);

    if (start.size() != n || (path[0] - start).cwiseAbs().maxCoeff() > 1e-12) {
      fail("the first waypoint is not the step's start configuration");
    }
    const Eigen::VectorXd lower = model.PositionLowerLimits();
    const Eigen::VectorXd upper = model.PositionUpperLimits();
    const std::vector<std::string> names = model.PositionNames();
    for (std::size_t t = 0; t < path.size(); ++t) {
      for (int i = 0; i < n; ++i) {
        if (path[t][i] < lower[i] - 1e-12 || path[t][i] > upper[i] + 1e-12) {
          fail("waypoint " + std::to_string(t) + ": '" + names[i] + "' = " +
               Format("%.4g is outside its limits [%.4g, %.4g]", path[t][i], lower[i], upper[i]));
        }
      }
    }
    if (vkc.closed_chain()) {
      for (std::size_t t = 0; t < path.size(); ++t) {
        const double e = checker.ChainError(path[t]);
        m.max_chain_error = std::max(m.max_chain_error, e);
        if (e > options.max_chain_error) {
          fail("the closed chain is open by " + Format("%.3g at waypoint ", e) +
               std::to_string(t) + Format(" (allowed %.3g)", options.max_chain_error));
        }
        if (t + 1 < path.size()) {
          m.max_midpoint_chain_error = std::max(
              m.max_midpoint_chain_error, checker.ChainError(0.5 * (path[t] + path[t + 1])));
        }
      }
    }
    if (!GoalReached(vkc, goal, path.back(), &m.goal_error)) {
      fail(Format("the last waypoint misses the goal by %.3g", m.goal_error));
    }
    m.min_clearance = std::numeric_limits<double>::infinity();
    for (std::size_t t = 0; t < path.size(); ++t) {
      const double c = checker.Clearance(path[t]);
      m.min_clearance = std::min(m.min_clearance, c);
      if (c < safety_distance) {
        if (m.problem.empty()) {
          fail(Format("clearance %.4g m at waypoint ", c) + std::to_string(t) + " (" +
               ClosestPair(checker, path[t]) +
               Format(") is below the safety distance %.4g m", safety_distance));
        }
      }
      if (t + 1 < path.size()) {
        m.min_clearance = std::min(m.min_clearance, checker.Clearance(0.5 * (path[t] + path[t + 1])));
      }
    }
    // Every waypoint in full (limits, chain within the checker's tolerance, collision with its
    // margin); between waypoints collisions only (a straight segment is a chord of the chain
    // manifold), every check_resolution — FirstInvalidSegment's rules, but every colliding
    // segment is recorded, not just the first.
    for (std::size_t t = 0; t < path.size(); ++t) {
      if (!checker.IsValid(path[t])) {
        fail("waypoint " + std::to_string(t) + " is invalid: " + checker.Explain(path[t]));
      }
      if (t + 1 == path.size()) break;
      const Eigen::VectorXd delta = path[t + 1] - path[t];
      const int steps =
          static_cast<int>(std::ceil(delta.cwiseAbs().maxCoeff() / options.check_resolution));
      for (int k = 1; k < steps; ++k) {
        const double s = static_cast<double>(k) / steps;
        const Eigen::VectorXd x = path[t] + s * delta;
        if (!checker.IsCollisionFree(x)) {
          m.colliding_segments.emplace_back(static_cast<int>(t), s);
          fail("collision between waypoints " + std::to_string(t) + " and " +
               std::to_string(t + 1) + ": " + DescribeCollision(checker, x));
          break;
        }
      }
    }
    // Along the segments the checker tests its own margin; a larger safety distance is checked
    // here with signed distances.
    if (safety_distance > checker.world().safety_margin()) {
      for (std::size_t t = 0; t + 1 < path.size(); ++t) {
        const Eigen::VectorXd delta = path[t + 1] - path[t];
        const int steps =
            static_cast<int>(std::ceil(delta.cwiseAbs().maxCoeff() / options.check_resolution));
        for (int k = 1; k < steps; ++k) {
          const double c = checker.Clearance(path[t] + (static_cast<double>(k) / steps) * delta);
          m.min_clearance = std::min(m.min_clearance, c);
          if (c < safety_distance && m.problem.empty()) {
            fail(Format("clearance %.4g m between waypoints ", c) + std::to_string(t) + " and " +
                 std::to_string(t + 1) + " (" +
                 ClosestPair(checker, path[t] + (static_cast<double>(k) / steps) * delta) +
                 Format(") is below the safety distance %.4g m", safety_distance));
          }
        }
      }
    }
    // Step limits, with the same slack NLopt's tolerance allows.
    if (std::isfinite(max_step) && m.max_step > max_step * (1.0 + 1e-3)) {
      fail(Format("a step of %.4g exceeds the limit %.4g", m.max_step, max_step));
    }
    if (std::isfinite(max_step_change) && m.max_step_change > max_step_change * (1.0 + 1e-3)) {
      fail(Format("a step change of %.4g exceeds the limit %.4g", m.max_step_change,
                  max_step_change));
    }
  } catch (const std::exception& e) {
    fail(std::string("the re-check failed: ") + e.what());
  }
  m.valid = m.problem.empty();
  return m;
}

OptimizationResult OptimizeTrajectory(const ConfigurationChecker& checker,
                                      const std::vector<Eigen::VectorXd>& seed,
                                      const StepGoal& goal, const OptimizationOptions& options,
                                      const std::atomic<bool>* cancel) {
  const Clock::time_point began = Clock::now();
  OptimizationResult r;
  r.algorithm = OptimizerAlgorithmName(options.algorithm);
  r.path = seed;
  r.objective_before = r.objective_after = r.objective_optimized =
      std::numeric_limits<double>::quiet_NaN();
  auto finish = [&](OptimizationStatus status, std::string message) {
    r.status = status;
    r.message = std::move(message);
    r.time_s = Seconds(began);
    return r;
  };
  try {
    const Vkc& vkc = checker.vkc();
    const int n = vkc.num_positions();
    if (seed.empty()) return finish(OptimizationStatus::kFailed, "the seed path is empty");
    for (std::size_t t = 0; t < seed.size(); ++t) {
      if (seed[t].size() != n || !seed[t].allFinite()) {
        return finish(OptimizationStatus::kFailed,
                      "seed waypoint " + std::to_string(t) + " is not a finite configuration of " +
                          std::to_string(n) + " values");
      }
    }
    const std::vector<std::string> problems = ValidateOptimizationOptions(options, n);
    if (!problems.empty()) {
      std::string message = "invalid optimisation options:";
      for (const std::string& p : problems) message += " " + p + ";";
      message.pop_back();
      return finish(OptimizationStatus::kFailed, message);
    }
    const double safety = options.safety_distance.value_or(checker.world().safety_margin());
    const double inf = std::numeric_limits<double>::infinity();
    const Eigen::VectorXd& start = seed.front();
    if (options.algorithm == OptimizerAlgorithm::kNone) {
      const Clock::time_point began_check = Clock::now();
      r.measures = CheckTrajectory(checker, seed, start, goal, options, safety, inf, inf);
      r.check_time_s = Seconds(began_check);
      return finish(OptimizationStatus::kSkipped,
                    r.measures.valid ? "optimizer \"none\": the seed path as given"
                                     : "optimizer \"none\": the seed path as given, which fails "
                                       "the re-check: " + r.measures.problem);
    }
    if (cancel && cancel->load()) return finish(OptimizationStatus::kCancelled, "cancelled");

    const Eigen::VectorXd weights = options.variable_weights;
    std::vector<Eigen::VectorXd> resampled =
        ResampleKeepingVertices(seed, options.waypoints, weights);
    if (vkc.closed_chain()) ProjectOntoChain(vkc, goal, &resampled);
    r.seed_length = PathLength(resampled, weights);
    r.seed_smoothness = PathSmoothness(resampled, weights);
    const double max_step =
        options.max_step > 0.0 ? options.max_step : std::max(0.01, 2.0 * MaxStep(resampled));
    const double max_step_change =
        options.max_step_change > 0.0 ? options.max_step_change : max_step;

    CollisionClearance clearance(checker.world());
    OptimizationOptions resolved = options;
    resolved.safety_distance = safety;
    TrajectoryProblem problem(vkc.model(), vkc.closed_chain(), goal, start, resolved,
                              &clearance, max_step, max_step_change);
    const Eigen::VectorXd z0 = problem.Pack(resampled);
    problem.RelaxToSeed(z0);
    Eigen::VectorXd none(0);
    r.objective_before = problem.Objective(z0, none);
    // Solve and re-check. When the answer collides between two clear waypoints, clearance rows
    // go in at the colliding points and the solve resumes from the answer (constraint generation),
    // at most kMaxSolves solves within the one time and evaluation budget.
    constexpr int kMaxSolves = 4;
    const Clock::time_point solving = Clock::now();
    Eigen::VectorXd z = z0;
    std::string why = "no solve ran";  // why no optimised candidate was taken
    int generated_rows = 0;
    // The first candidate that passed the re-check with an objective above the seed's.
    std::optional<std::tuple<std::vector<Eigen::VectorXd>, TrajectoryMeasures, double>> worse;
    auto check = [&](const std::vector<Eigen::VectorXd>& path, double step, double change) {
      const Clock::time_point began_check = Clock::now();
      TrajectoryMeasures m = CheckTrajectory(checker, path, start, goal, resolved, safety, step,
                                             change);
      r.check_time_s += Seconds(began_check);
      return m;
    };
    for (int solve = 0; solve < kMaxSolves; ++solve) {
      OptimizationOptions budget = resolved;
      budget.time_limit_s = options.time_limit_s - Seconds(solving);
      budget.max_evaluations = options.max_evaluations - r.evaluations;
      if (solve > 0 && budget.max_evaluations <= 0) break;
      const bool out_of_time = solve > 0 && budget.time_limit_s <= 0.0;
      const SolveReport report =
          out_of_time ? SolveReport{} : SolveTrajectoryProblem(&problem, z, budget, cancel);
      r.evaluations += report.evaluations;
      r.solve_time_s += report.time_s;
      r.nlopt_result += (solve ? "; " : "") + report.message;
      if (report.cancelled) return finish(OptimizationStatus::kCancelled, "cancelled");
      if (out_of_time || report.timed_out) {
        r.path = seed;
        return finish(OptimizationStatus::kTimedOut,
                      Format("the optimiser's wall-clock cap of %.3g s ran out", options.time_limit_s) +
                          " after " + std::to_string(r.evaluations) + " of its " +
                          std::to_string(options.max_evaluations) + " evaluations");
      }

      // Candidates: NLopt's answer, then the best iterate that met every constraint — unless
      // they are the seed itself.
      std::vector<Eigen::VectorXd> candidates;
      if (report.z != z0) candidates.push_back(report.z);
      const auto& best = problem.best_feasible();
      if (best && *best != report.z && *best != z0) candidates.push_back(*best);
      if (candidates.empty()) {
        why = "NLopt found nothing better than the seed (" + report.message + ")";
        break;
      }
      r.objective_optimized = problem.Objective(report.z, none);
      std::vector<std::pair<int, double>> colliding;
      for (std::size_t k = 0; k < candidates.size(); ++k) {
        std::vector<Eigen::VectorXd> path = problem.Unpack(candidates[k]);
        TrajectoryMeasures m = check(path, max_step, max_step_change);
        if (m.valid) {
          const double objective = problem.Objective(candidates[k], none);
          if (objective > r.objective_before) {
            // Feasible but worse than the seed it started from (NLopt traded the objective for
            // clearance or stopped early): the seed, if it passes the re-check, is the better
            // answer; otherwise this one still is.
            if (!worse) {
              worse.emplace(std::move(path), std::move(m), objective);
              why = (k == 0 ? "NLopt's answer" : "the best feasible iterate") +
                    Format(" has the objective %.6g, above the seed's %.6g", objective,
                           r.objective_before);
            }
            continue;
          }
          r.path = std::move(path);
          r.measures = std::move(m);
          r.objective_after = objective;
          std::ostringstream s;
          s << "optimized (" << r.algorithm << ", " << r.evaluations << " evaluations";
          if (generated_rows > 0) s << ", " << generated_rows << " segment points added";
          if (k > 0) s << "; the best feasible iterate, as " << why;
          s << ")";
          return finish(OptimizationStatus::kOptimized, s.str());
        }
        if (k == 0) {
          why = "NLopt's answer fails the re-check: " + m.problem;
          colliding = m.colliding_segments;
        }
      }
      if (worse || colliding.empty()) break;
      // The colliding point, and the segment's quarter points: a clipped corner often moves along
      // the segment when the solve resumes.
      for (const auto& [t, fraction] : colliding) {
        for (double s : {fraction, 0.25, 0.75}) {
          if (std::abs(s - 0.5) < 1e-9) continue;  // the midpoint is there already
          problem.AddSegmentClearance(t, s);
          ++generated_rows;
        }
      }
      z = candidates.front();
      problem.TrackClearancePairs(z, /*raise=*/true);
      problem.ClearBestFeasible();
    }
    // Fall back to the seed: resampled first (T waypoints), else as given.
    TrajectoryMeasures m = check(resampled, inf, inf);
    if (m.valid) {
      r.path = resampled;
      r.measures = std::move(m);
      r.objective_after = r.objective_before;
      return finish(OptimizationStatus::kSeedKept, "seed kept: " + why);
    }
    const std::string resampled_problem = m.problem;
    if (worse) {
      // A feasible answer above the seed's objective beats a seed that fails the re-check.
      auto& [path, measures, objective] = *worse;
      r.path = std::move(path);
      r.measures = std::move(measures);
      r.objective_after = objective;
      return finish(OptimizationStatus::kOptimized,
                    "optimized (" + r.algorithm + ", " + std::to_string(r.evaluations) +
                        " evaluations; " + why + ", but the resampled seed fails the re-check: " +
                        resampled_problem + ")");
    }
    m = check(seed, inf, inf);
    r.path = seed;
    r.measures = std::move(m);
    if (r.measures.valid) {
      return finish(OptimizationStatus::kSeedKept,
                    "seed kept as given: " + why +
                        "; the resampled seed fails the re-check: " + resampled_problem);
    }
    return finish(OptimizationStatus::kFailed,
                  "no trajectory passes the re-check: " + why +
                      "; the seed fails it: " + r.measures.problem);
  } catch (const std::exception& e) {
    r.path = seed;
    return finish(OptimizationStatus::kFailed,
                  std::string("the optimisation stage failed: ") + e.what());
  }
}

}  // namespace uamp::planner
