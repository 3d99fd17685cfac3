#include "uamp/planner/sampling.h"


#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <mutex>
#include <ompl/base/Constraint.h>
#include <ompl/base/ConstrainedSpaceInformation.h>
#include <ompl/base/goals/GoalStates.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/constraint/ProjectedStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/est/EST.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/kpiece/BKPIECE1.h>
#include <ompl/geometric/planners/kpiece/KPIECE1.h>
#include <ompl/geometric/planners/prm/LazyPRM.h>
#include <ompl/geometric/planners/prm/PRM.h>
#include <ompl/geometric/planners/rrt/RRT.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>
#include <random>
#include <sstream>

#include "uamp/model/math.h"

namespace uamp::planner {

namespace ob = ompl::base;
namespace og = ompl::geometric;

const char* SamplingStatusName(SamplingStatus status) {
  switch (status) {
    case SamplingStatus::kSuccess:
      return "success";
    case SamplingStatus::kInvalidStart:
      return "invalid_start";
    case SamplingStatus::kNoGoal:
      return "infeasible";
    case SamplingStatus::kNoPath:
      return "no_path";
    case SamplingStatus::kCancelled:
      return "cancelled";
    case SamplingStatus::kTimeout:
      return "timeout";
  }
  return "unknown";
}

namespace {
std::mutex& OmplSeedMutex() {
  static std::mutex mutex;
  return mutex;
}
bool ompl_seeded = false;  // guarded by OmplSeedMutex()
}  // namespace

void SeedOmplOnce(std::uint32_t seed) {
  std::lock_guard<std::mutex> lock(OmplSeedMutex());
  if (ompl_seeded) return;
  ompl_seeded = true;
  ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
  // OMPL rejects a seed of 0.
  ompl::RNG::setSeed(seed == 0 ? 1 : seed);
}

void ReseedOmpl(std::uint32_t seed) {
  std::lock_guard<std::mutex> lock(OmplSeedMutex());
  ompl_seeded = true;
  // OMPL complains (as an error) that a seed set after the first use does not make earlier
  // generators deterministic; only generators created from now on matter here.
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  ompl::RNG::setSeed(seed == 0 ? 1 : seed);
  ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
}

namespace {

using Clock = std::chrono::steady_clock;

// Searches after a path failed the dense re-validation (each within the rest of the budget).
constexpr int kMaxRevalidationAttempts = 16;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

std::string Format(const char* format, double a, double b = 0.0) {
  char buffer[256];
  std::snprintf(buffer, sizeof(buffer), format, a, b);
  return buffer;
}

// The IK targets of a goal: its pose targets and, for closed chains, the chain itself.
std::vector<PoseTarget> GoalTargets(const Vkc& vkc, const StepGoal& goal) {
  std::vector<PoseTarget> targets = goal.pose_targets;
  if (const auto& chain = vkc.closed_chain()) {
    targets.push_back(PoseTarget{chain->link, chain->X_WB_fixed, chain->weights});
  }
  return targets;
}

// The closed chain as an OMPL constraint: the rows of the weighted residual whose weight is not
// zero. Forward kinematics along the chain link's path only. Thread-safe: kinematics workspaces
// are pooled.
class ChainConstraint : public ob::Constraint {
 public:
  ChainConstraint(const Vkc& vkc, const std::vector<int>& rows, double tolerance)
      : ob::Constraint(vkc.num_positions(), static_cast<unsigned int>(rows.size()), tolerance),
        vkc_(vkc),
        chain_(*vkc.closed_chain()),
        rows_(rows),
        path_(PathJoints(vkc.model(), chain_.link)) {}

  void function(const Eigen::Ref<const Eigen::VectorXd>& x,
                Eigen::Ref<Eigen::VectorXd> out) const override {
    Scratch s = Acquire();
    CalcForwardKinematicsAlong(vkc_.model(), Eigen::Isometry3d::Identity(), x, path_,
                               &s->kinematics);
    Eigen::MatrixXd none(0, 0);
    const auto h = CalcPoseResidual(vkc_.model(), s->kinematics, chain_.link, chain_.X_WB_fixed,
                                    chain_.weights, none);
    for (std::size_t r = 0; r < rows_.size(); ++r) out[r] = h[rows_[r]];
    Return(std::move(s));
  }

  void jacobian(const Eigen::Ref<const Eigen::VectorXd>& x,
                Eigen::Ref<Eigen::MatrixXd> out) const override {
    Scratch s = Acquire();
    CalcForwardKinematicsAlong(vkc_.model(), Eigen::Isometry3d::Identity(), x, path_,
                               &s->kinematics);
    CalcPoseResidual(vkc_.model(), s->kinematics, chain_.link, chain_.X_WB_fixed, chain_.weights,
                     s->J);
    for (std::size_t r = 0; r < rows_.size(); ++r) out.row(r) = s->J.row(rows_[r]);
    Return(std::move(s));
  }

  /// OMPL's Newton projection (the same iteration, tolerance and limit), with one forward
  /// kinematics per iteration for both the residual and the Jacobian, and the minimum-norm step
  /// Jᵀ (J Jᵀ)⁻¹ h from the m × m normal matrix (m ≤ 6) instead of a thin SVD of J (the same step
  /// when J has full row rank; a 1e-12 regularisation keeps it defined near singularities).
  bool project(Eigen::Ref<Eigen::VectorXd> x) const override {
    Scratch s = Acquire();
    const int m = static_cast<int>(rows_.size());
    Eigen::VectorXd h(m);
    Eigen::MatrixXd J(m, x.size());
    const double squared_tolerance = getTolerance() * getTolerance();
    double norm = 0.0;
    for (unsigned int iteration = 0;; ++iteration) {
      CalcForwardKinematicsAlong(vkc_.model(), Eigen::Isometry3d::Identity(), x, path_,
                                 &s->kinematics);
      const auto residual = CalcPoseResidual(vkc_.model(), s->kinematics, chain_.link,
                                             chain_.X_WB_fixed, chain_.weights, s->J);
      for (int r = 0; r < m; ++r) {
        h[r] = residual[rows_[r]];
        J.row(r) = s->J.row(rows_[r]);
      }
      iterations_.fetch_add(1, std::memory_order_relaxed);
      norm = h.squaredNorm();
      if (!(norm > squared_tolerance) || iteration >= getMaxIterations()) break;
      Eigen::MatrixXd normal = J * J.transpose();
      normal.diagonal().array() += 1e-12;
      x -= J.transpose() * normal.ldlt().solve(h);
    }
    Return(std::move(s));
    return norm < squared_tolerance;
  }

  /// Newton iterations of project() so far (part of the sampling budget's work count).
  std::int64_t iterations() const { return iterations_.load(std::memory_order_relaxed); }

 private:
  struct Data {
    explicit Data(const Model& model)
        : kinematics(MakeKinematicsData(model)), J(6, model.num_positions()) {}
    KinematicsData kinematics;
    Eigen::MatrixXd J;
  };
  using Scratch = std::unique_ptr<Data>;
  Scratch Acquire() const {
    std::lock_guard<std::mutex> lock(mutex_);
    if (pool_.empty()) return std::make_unique<Data>(vkc_.model());
    Scratch s = std::move(pool_.back());
    pool_.pop_back();
    return s;
  }
  void Return(Scratch s) const {
    std::lock_guard<std::mutex> lock(mutex_);
    pool_.push_back(std::move(s));
  }

  const Vkc& vkc_;
  ClosedChain chain_;
  std::vector<int> rows_;
  std::vector<int> path_;  ///< Joints from the root to the chain's link.
  mutable std::mutex mutex_;
  mutable std::vector<Scratch> pool_;
  mutable std::atomic<std::int64_t> iterations_{0};
};

// Counts its checks, the main part of the sampling budget's work count (SamplingOptions::max_work).
class Validity : public ob::StateValidityChecker {
 public:
  Validity(const ob::SpaceInformationPtr& si, const ConfigurationChecker& checker)
      : ob::StateValidityChecker(si), checker_(checker), n_(checker.vkc().num_positions()) {
    specs_.clearanceComputationType = ob::StateValidityCheckerSpecs::EXACT;
  }
  bool isValid(const ob::State* state) const override {
    checks_.fetch_add(1, std::memory_order_relaxed);
    return checker_.IsValid(Values(state));
  }
  double clearance(const ob::State* state) const override {
    return checker_.Clearance(Values(state));
  }
  std::int64_t checks() const { return checks_.load(std::memory_order_relaxed); }

 private:
  Eigen::Map<const Eigen::VectorXd> Values(const ob::State* state) const {
    return {si_->getStateSpace()->getValueAddressAtIndex(state, 0), n_};
  }
  const ConfigurationChecker& checker_;
  Eigen::Index n_;
  // Relaxed: PRM checks from two threads; the count only has to be exact once they joined.
  mutable std::atomic<std::int64_t> checks_{0};
};

ob::PlannerPtr MakePlanner(const std::string& name, const ob::SpaceInformationPtr& si) {
  if (name == "RRTConnect") return std::make_shared<og::RRTConnect>(si);
  if (name == "RRT") return std::make_shared<og::RRT>(si);
  if (name == "RRTstar") return std::make_shared<og::RRTstar>(si);
  if (name == "BITstar") return std::make_shared<og::BITstar>(si);
  if (name == "PRM") return std::make_shared<og::PRM>(si);
  if (name == "LazyPRM") return std::make_shared<og::LazyPRM>(si);
  if (name == "KPIECE1") return std::make_shared<og::KPIECE1>(si);
  if (name == "BKPIECE1") return std::make_shared<og::BKPIECE1>(si);
  if (name == "EST") return std::make_shared<og::EST>(si);
  return nullptr;
}

}  // namespace

bool GoalReached(const Vkc& vkc, const StepGoal& goal, const Eigen::VectorXd& x, double* error) {
  double worst = 0.0;
  bool reached = true;
  KinematicsData data = MakeKinematicsData(vkc.model());
  CalcForwardKinematics(vkc.model(), Eigen::Isometry3d::Identity(), x, &data);
  for (const PoseTarget& t : goal.pose_targets) {
    const Eigen::Matrix<double, 6, 1> e = PoseError(data.X_WL[t.link], t.X_W_target);
    const Eigen::Vector3d dp = t.weights.head<3>().cwiseProduct(e.head<3>());
    const Eigen::Vector3d dr = t.weights.tail<3>().cwiseProduct(e.tail<3>());
    reached = reached && dp.norm() <= goal.position_tolerance &&
              dr.norm() <= goal.orientation_tolerance;
    worst = std::max({worst, dp.norm(), dr.norm()});
  }
  for (const auto& [variable, value] : goal.variable_targets) {
    const double e = std::abs(x[variable] - value);
    reached = reached && e <= goal.variable_tolerance;
    worst = std::max(worst, e);
  }
  if (error) *error = worst;
  return reached;
}

std::vector<Eigen::VectorXd> SampleGoalConfigurations(const ConfigurationChecker& checker,
                                                      const Eigen::VectorXd& start,
                                                      const StepGoal& goal, int count,
                                                      int attempts, std::uint32_t rng_seed,
                                                      std::string* why_none) {
  const Vkc& vkc = checker.vkc();
  const Model& model = vkc.model();
  const int n = model.num_positions();
  const std::vector<PoseTarget> targets = GoalTargets(vkc, goal);
  std::vector<bool> fixed(n, false);
  Eigen::VectorXd base = start;
  for (const auto& [variable, value] : goal.variable_targets) {
    fixed[variable] = true;
    base[variable] = value;
  }
  const Eigen::VectorXd lower = model.PositionLowerLimits();
  const Eigen::VectorXd upper = model.PositionUpperLimits();
  std::mt19937 rng(rng_seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  IkWorkspace workspace(model);
  IkOptions ik;
  ik.tolerance = 1e-8;
  ik.max_iterations = 60;

  std::vector<Eigen::VectorXd> found;
  int not_converged = 0;
  int invalid = 0;
  double best_residual = std::numeric_limits<double>::infinity();
  std::map<std::string, int> reasons;
  for (int attempt = 0; attempt < attempts && static_cast<int>(found.size()) < count;
       ++attempt) {
    Eigen::VectorXd x = base;
    if (attempt > 0) {
      // Perturbations grow with the attempt number: first near the start, then farther out.
      const double scale = 0.05 + 0.6 * attempt / attempts;
      for (int i = 0; i < n; ++i) {
        if (fixed[i]) continue;
        const double range = std::min(upper[i] - lower[i], 2.0);
        x[i] += scale * range * normal(rng);
      }
      x = x.cwiseMax(lower).cwiseMin(upper);
    }
    const IkResult r = SolveIk(model, targets, fixed, ik, &x, &workspace);
    best_residual = std::min(best_residual, r.residual);
    if (!r.converged || !GoalReached(vkc, goal, x)) {
      ++not_converged;
      continue;
    }
    if (!checker.IsValid(x)) {
      ++invalid;
      if (reasons.size() < 64) ++reasons[checker.Explain(x)];
      continue;
    }
    bool distinct = true;
    for (const Eigen::VectorXd& g : found) {
      if ((g - x).cwiseAbs().maxCoeff() < 0.05) distinct = false;
    }
    if (distinct) found.push_back(x);
  }
  std::sort(found.begin(), found.end(), [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    return (a - start).squaredNorm() < (b - start).squaredNorm();
  });
  if (found.empty() && why_none) {
    std::ostringstream s;
    s << "no valid configuration reaches the goal (" << attempts << " IK attempts: "
      << not_converged << " did not reach it";
    if (not_converged == attempts) {
      s << ", closest residual " << Format("%.3g", best_residual) << "; the goal may be out of reach";
    }
    if (invalid > 0) {
      std::string top;
      int top_count = 0;
      for (const auto& [reason, k] : reasons) {
        if (k > top_count) {
          top = reason;
          top_count = k;
        }
      }
      s << ", " << invalid << " reached it but were invalid, most often: " << top;
    }
    s << ")";
    *why_none = s.str();
  }
  return found;
}

int FirstInvalidSegment(const ConfigurationChecker& checker,
                        const std::vector<Eigen::VectorXd>& path, double resolution,
                        Eigen::VectorXd* where) {
  for (std::size_t i = 0; i < path.size(); ++i) {
    if (!checker.IsValid(path[i])) {
      if (where) *where = path[i];
      return static_cast<int>(i);
    }
    if (i + 1 == path.size()) break;
    const Eigen::VectorXd delta = path[i + 1] - path[i];
    const int steps = static_cast<int>(std::ceil(delta.cwiseAbs().maxCoeff() / resolution));
    for (int k = 1; k < steps; ++k) {
      const Eigen::VectorXd x = path[i] + (static_cast<double>(k) / steps) * delta;
      // Between waypoints the chain is only approximately closed (a chord of the manifold), so
      // only collisions are checked there; waypoints are checked in full.
      if (!checker.IsCollisionFree(x)) {
        if (where) *where = x;
        return static_cast<int>(i);
      }
    }
  }
  return -1;
}

SamplingResult PlanSeedPath(const ConfigurationChecker& checker, const Eigen::VectorXd& start,
                            const StepGoal& goal, const SamplingOptions& options) {
  SamplingResult result;
  try {
    SeedOmplOnce(options.seed);
    const Vkc& vkc = checker.vkc();
    const Model& model = vkc.model();
    const int n = model.num_positions();
    if (!checker.IsValid(start)) {
      result.status = SamplingStatus::kInvalidStart;
      result.message = "the start configuration is invalid: " + checker.Explain(start);
      return result;
    }
    const Clock::time_point goal_start = Clock::now();
    std::string why;
    result.goals = SampleGoalConfigurations(checker, start, goal, options.goal_samples,
                                            options.goal_attempts, options.seed, &why);
    result.goal_time_s = SecondsSince(goal_start);
    if (result.goals.empty()) {
      result.status = SamplingStatus::kNoGoal;
      result.message = why;
      return result;
    }
    if (GoalReached(vkc, goal, start) && !vkc.closed_chain()) {
      result.status = SamplingStatus::kSuccess;
      result.path = {start, start};
      return result;
    }

    const Clock::time_point plan_start = Clock::now();
    auto ambient = std::make_shared<ob::RealVectorStateSpace>(n);
    ob::RealVectorBounds bounds(n);
    const Eigen::VectorXd lower = model.PositionLowerLimits();
    const Eigen::VectorXd upper = model.PositionUpperLimits();
    // The base's bounds: the box around the start and the goals, widened by
    // options.base_translation_margin (position) and base_rotation_margin (angles), within the
    // joint limits. Sampling the whole ±10 m range would waste nearly every sample.
    Eigen::VectorXd low = start;
    Eigen::VectorXd high = start;
    for (const Eigen::VectorXd& g : result.goals) {
      low = low.cwiseMin(g);
      high = high.cwiseMax(g);
    }
    for (int i = 0; i < n; ++i) {
      double lo = std::isfinite(lower[i]) ? lower[i] : start[i] - 2.0 * M_PI;
      double hi = std::isfinite(upper[i]) ? upper[i] : start[i] + 2.0 * M_PI;
      if (vkc.variables()[i].source == VkcVariable::Source::kBase) {
        const double margin =
            i < 3 ? options.base_translation_margin : options.base_rotation_margin;
        lo = std::max(lo, low[i] - margin);
        hi = std::min(hi, high[i] + margin);
      }
      bounds.setLow(i, lo);
      bounds.setHigh(i, hi);
    }
    ambient->setBounds(bounds);

    ob::StateSpacePtr space = ambient;
    ob::SpaceInformationPtr si;
    const bool constrained = vkc.closed_chain().has_value();
    std::shared_ptr<ChainConstraint> chain_constraint;
    if (constrained) {
      std::vector<int> rows;
      for (int r = 0; r < 6; ++r) {
        if (vkc.closed_chain()->weights[r] != 0.0) rows.push_back(r);
      }
      chain_constraint = std::make_shared<ChainConstraint>(vkc, rows, 1e-6);
      auto projected = std::make_shared<ob::ProjectedStateSpace>(ambient, chain_constraint);
      // Manifold steps small enough that the chord between two path states stays within the
      // chain tolerance.
      projected->setDelta(0.02);
      space = projected;
      si = std::make_shared<ob::ConstrainedSpaceInformation>(projected);
    } else {
      si = std::make_shared<ob::SpaceInformation>(space);
    }
    space->setLongestValidSegmentFraction(
        std::min(1.0, options.motion_resolution / space->getMaximumExtent()));
    auto validity = std::make_shared<Validity>(si, checker);
    si->setStateValidityChecker(validity);
    si->setup();

    auto pdef = std::make_shared<ob::ProblemDefinition>(si);
    auto to_state = [&](const Eigen::VectorXd& x, ob::State* state) {
      double* values = space->getValueAddressAtIndex(state, 0);
      for (int i = 0; i < n; ++i) values[i] = x[i];
    };
    {
      ob::ScopedState<> s(space);
      to_state(start, s.get());
      pdef->addStartState(s);
    }
    auto goals = std::make_shared<ob::GoalStates>(si);
    for (const Eigen::VectorXd& g : result.goals) {
      ob::ScopedState<> s(space);
      to_state(g, s.get());
      goals->addState(s);
    }
    pdef->setGoal(goals);

    ob::PlannerPtr planner = MakePlanner(options.planner, si);
    if (!planner) {
      result.status = SamplingStatus::kNoPath;
      result.message = "unknown sampler '" + options.planner + "'";
      return result;
    }
    planner->setProblemDefinition(pdef);
    planner->setup();

    const std::atomic<bool>* cancel = options.cancel;
    const std::int64_t budget = std::max<std::int64_t>(1, options.max_work);
    // State checks, and on the chain manifold the projection's Newton iterations, which cost about
    // as much as a check each and outnumber the checks there.
    auto work = [&] {
      return validity->checks() + (chain_constraint ? chain_constraint->iterations() : 0);
    };
    // The wall clock only caps the search (a timeout, never a shorter search): the work count
    // decides where a search ends, so that the path depends on the seed alone.
    const Clock::time_point deadline =
        Clock::now() + std::chrono::duration_cast<Clock::duration>(
                           std::chrono::duration<double>(std::min(options.time_limit_s, 1e9)));
    // Atomic: PRM evaluates the condition in its second thread too.
    std::atomic<bool> capped{false};
    const ob::PlannerTerminationCondition ptc([&] {
      if (cancel && cancel->load()) return true;
      if (work() >= budget) return true;
      if (Clock::now() >= deadline) capped = true;
      return capped.load();
    });
    // OMPL checks motions at motion_resolution; a path that clips an obstacle between those checks
    // fails the dense re-validation and is planned again, within the rest of the same budget.
    for (int attempt = 0;; ++attempt) {
      pdef->clearSolutionPaths();
      planner->clear();
      const ob::PlannerStatus status = planner->solve(ptc);
      result.valid_motions =
          static_cast<std::int64_t>(si->getMotionValidator()->getValidMotionCount());
      result.invalid_motions =
          static_cast<std::int64_t>(si->getMotionValidator()->getInvalidMotionCount());
      result.work = work();
      if (cancel && cancel->load()) {
        result.status = SamplingStatus::kCancelled;
        result.message = "cancelled";
        result.planner_time_s = SecondsSince(plan_start);
        return result;
      }
      // The clock stopped the search (an anytime planner such as RRT* may hold a path by then,
      // but which one depends on the machine's speed).
      if (capped) {
        result.status = SamplingStatus::kTimeout;
        result.message = "the sampling stage's wall-clock cap of " +
                         Format("%.3g", options.time_limit_s) + " s ran out before " +
                         options.planner + " used its budget (" + std::to_string(result.work) +
                         " of " + std::to_string(budget) + " work units)";
        result.planner_time_s = SecondsSince(plan_start);
        return result;
      }
      if (status != ob::PlannerStatus::EXACT_SOLUTION) {
        result.status = SamplingStatus::kNoPath;
        std::ostringstream s;
        s << options.planner << " found no path within " << budget << " work units ("
          << result.goals.size() << " goal configurations";
        if (!constrained) {
          s << "; " << result.valid_motions << " valid and " << result.invalid_motions
            << " invalid motions";
        }
        s << ")";
        if (attempt > 0) s << " after " << attempt << " paths failed dense re-validation";
        const std::vector<std::string> blocking = checker.MostFrequentCollisions(3);
        if (!blocking.empty()) {
          s << "; most frequent collisions:";
          for (const std::string& b : blocking) s << " " << b << ";";
        }
        result.message = s.str();
        result.planner_time_s = SecondsSince(plan_start);
        return result;
      }
      auto* path = pdef->getSolutionPath()->as<og::PathGeometric>();
      if (options.simplify) {
        og::PathSimplifier simplifier(si);
        simplifier.simplifyMax(*path);
        result.simplified = true;
      }
      if (constrained) path->interpolate();
      result.work = work();
      result.path.clear();
      result.path.reserve(path->getStateCount());
      for (std::size_t i = 0; i < path->getStateCount(); ++i) {
        const double* values = space->getValueAddressAtIndex(path->getState(i), 0);
        result.path.emplace_back(Eigen::Map<const Eigen::VectorXd>(values, n));
      }
      result.planner_time_s = SecondsSince(plan_start);
      Eigen::VectorXd where;
      const int bad =
          FirstInvalidSegment(checker, result.path, options.check_resolution, &where);
      if (bad < 0) break;
      if (work() >= budget || attempt + 1 >= kMaxRevalidationAttempts) {
        result.status = SamplingStatus::kNoPath;
        result.message = "the sampled path is invalid between waypoints " +
                         std::to_string(bad) + " and " + std::to_string(bad + 1) +
                         " on dense re-validation: " + checker.Explain(where);
        result.path.clear();
        return result;
      }
    }
    result.status = SamplingStatus::kSuccess;
    return result;
  } catch (const std::exception& e) {
    result.status = SamplingStatus::kNoPath;
    result.message = std::string("sampling stage failed: ") + e.what();
    return result;
  }
}

}  // namespace uamp::planner
