// The trajectory NLP: objective, constraints, analytic gradients, per-waypoint cache.

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "uamp/planner/demand.h"
#include "uamp/planner/optimization.h"

namespace uamp::planner {

namespace {

constexpr const char* kAxisNames[6] = {"x", "y", "z", "rx", "ry", "rz"};
// Inequality rows have the form c = (v² − r²) / (2r) for a quantity v (an error norm, a step, a
// penetration depth) and its limit r: c is in the quantity's units, ≈ v − r near the boundary, and
// its gradient there has unit length with respect to v. NLopt may let c reach this fraction of r.
constexpr double kRelativeInequalityTolerance = 1e-3;

}  // namespace

struct TrajectoryProblem::WaypointCache {
  bool valid = false;
  Eigen::VectorXd x;
  KinematicsData kinematics;
  Eigen::Matrix<double, 6, 1> chain_h = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::MatrixXd chain_J;
  std::vector<double> distances;
  std::vector<double> distance_gradients;
  double clearance_value = -1.0;
  Eigen::VectorXd clearance_gradient;
};

TrajectoryProblem::TrajectoryProblem(const Model& model, std::optional<ClosedChain> chain,
                                     TrajectoryGoal goal,
                                     const Eigen::Ref<const Eigen::VectorXd>& start,
                                     const OptimizationOptions& options,
                                     ClearanceFunction* clearance, double max_step,
                                     double max_step_change)
    : model_(model),
      chain_(std::move(chain)),
      goal_(std::move(goal)),
      start_(start),
      num_waypoints_(options.waypoints),
      n_(model.num_positions()),
      velocity_weight_(options.velocity_weight),
      acceleration_weight_(options.acceleration_weight),
      chain_tolerance_(options.chain_tolerance),
      max_step_(max_step),
      max_step_change_(max_step_change),
      clearance_(clearance) {
  UAMP_DEMAND(ValidateOptimizationOptions(options, n_).empty(), "invalid optimisation options");
  UAMP_DEMAND(start_.size() == n_, "start has the wrong size");
  UAMP_DEMAND(max_step_ > 0.0 && max_step_change_ > 0.0, "step limits must be positive");
  weights_sq_ = options.variable_weights.size() == 0
                    ? Eigen::VectorXd::Ones(n_)
                    : Eigen::VectorXd(options.variable_weights.array().square());
  const double d_opt = options.safety_distance + options.clearance_margin;
  d_activation_ = d_opt + options.collision_band;
  band_ = options.collision_band;
  if (chain_) {
    for (int a = 0; a < 6; ++a) {
      if (chain_->weights[a] != 0.0) chain_axes_.push_back(a);
    }
  }
  const double s = options.goal_tolerance_fraction;
  for (int k = 0; k < static_cast<int>(goal_.pose_targets.size()); ++k) {
    const PoseTarget& target = goal_.pose_targets[k];
    UAMP_DEMAND(target.link >= 0 && target.link < model_.num_links(), "pose target link");
    if (target.weights.head<3>().cwiseAbs().maxCoeff() > 0.0) {
      goal_rows_.push_back({GoalRow::Kind::kPosition, k, s * goal_.position_tolerance});
    }
    if (target.weights.tail<3>().cwiseAbs().maxCoeff() > 0.0) {
      goal_rows_.push_back({GoalRow::Kind::kOrientation, k, s * goal_.orientation_tolerance});
    }
  }
  goal_error_.assign(goal_.pose_targets.size(), Eigen::Matrix<double, 6, 1>::Zero());
  goal_jacobian_.assign(goal_.pose_targets.size(), Eigen::MatrixXd::Zero(6, n_));

  const Eigen::VectorXd lower = model_.PositionLowerLimits();
  const Eigen::VectorXd upper = model_.PositionUpperLimits();
  lower_.resize(num_variables());
  upper_.resize(num_variables());
  for (int t = 1; t < num_waypoints_; ++t) {
    lower_.segment((t - 1) * n_, n_) = lower;
    upper_.segment((t - 1) * n_, n_) = upper;
  }
  // Variable targets are bounds of the last waypoint: exact and linear, which every NLopt
  // algorithm handles far better than a nonlinear row. A target whose band misses the joint's
  // range pins the variable at the nearest limit (the re-check then reports the goal missed).
  const int last = (num_waypoints_ - 2) * n_;
  for (const auto& [index, value] : goal_.variable_targets) {
    UAMP_DEMAND(index >= 0 && index < n_, "variable target index");
    const double radius = s * goal_.variable_tolerance;
    double lo = std::max(lower[index], value - radius);
    double hi = std::min(upper[index], value + radius);
    if (lo > hi) lo = hi = std::clamp(value, lower[index], upper[index]);
    lower_[last + index] = std::max(lower_[last + index], lo);
    upper_[last + index] = std::min(upper_[last + index], hi);
  }
  step_row_enabled_.assign(2 * num_waypoints_ * n_, 0);
  cache_.resize(num_waypoints_);
  for (int t = 1; t < num_waypoints_; ++t) {
    cache_[t] = std::make_unique<WaypointCache>();
    WaypointCache& c = *cache_[t];
    c.x = Eigen::VectorXd::Zero(n_);
    c.kinematics = MakeKinematicsData(model_);
    c.chain_J = Eigen::MatrixXd::Zero(6, n_);
    c.clearance_gradient = Eigen::VectorXd::Zero(n_);
  }
}

TrajectoryProblem::~TrajectoryProblem() = default;

Eigen::VectorXd TrajectoryProblem::Pack(const std::vector<Eigen::VectorXd>& path) const {
  UAMP_DEMAND(static_cast<int>(path.size()) == num_waypoints_, "path has the wrong length");
  Eigen::VectorXd z(num_variables());
  for (int t = 1; t < num_waypoints_; ++t) {
    UAMP_DEMAND(path[t].size() == n_, "waypoint has the wrong size");
    z.segment((t - 1) * n_, n_) = path[t];
  }
  return z;
}

std::vector<Eigen::VectorXd> TrajectoryProblem::Unpack(
    const Eigen::Ref<const Eigen::VectorXd>& z) const {
  UAMP_DEMAND(z.size() == num_variables(), "z has the wrong size");
  std::vector<Eigen::VectorXd> path;
  path.reserve(num_waypoints_);
  path.push_back(start_);
  for (int t = 1; t < num_waypoints_; ++t) path.emplace_back(z.segment((t - 1) * n_, n_));
  return path;
}

double TrajectoryProblem::WaypointValue(const Eigen::Ref<const Eigen::VectorXd>& z, int t,
                                        int i) const {
  return t == 0 ? start_[i] : z[(t - 1) * n_ + i];
}

void TrajectoryProblem::UpdateWaypoint(int t, const Eigen::Ref<const Eigen::VectorXd>& x) {
  WaypointCache& c = *cache_[t];
  c.x = x;
  c.valid = true;
  CalcForwardKinematics(model_, Eigen::Isometry3d::Identity(), x, &c.kinematics);
  if (chain_) {
    c.chain_h = CalcPoseResidual(model_, c.kinematics, chain_->link, chain_->X_WB_fixed,
                                 chain_->weights, c.chain_J);
  }
  if (clearance_) {
    c.distances.clear();
    c.distance_gradients.clear();
    clearance_->Calc(x, c.kinematics, d_activation_, &c.distances, &c.distance_gradients);
    UAMP_DEMAND(c.distance_gradients.size() == c.distances.size() * static_cast<std::size_t>(n_),
                "clearance function returned gradients of the wrong size");
    // c = (Σ depth² − b²) / (2b), depth = (d_act − d)⁺, b = the band.
    double sum = 0.0;
    c.clearance_gradient.setZero();
    for (std::size_t p = 0; p < c.distances.size(); ++p) {
      const double depth = d_activation_ - c.distances[p];
      if (depth <= 0.0) continue;
      sum += depth * depth;
      const Eigen::Map<const Eigen::VectorXd> gradient(c.distance_gradients.data() + p * n_, n_);
      c.clearance_gradient -= (depth / band_) * gradient;
    }
    c.clearance_value = (sum - band_ * band_) / (2.0 * band_);
  }
}

void TrajectoryProblem::UpdateGoal() {
  const WaypointCache& last = *cache_[num_waypoints_ - 1];
  for (std::size_t k = 0; k < goal_.pose_targets.size(); ++k) {
    const PoseTarget& target = goal_.pose_targets[k];
    goal_error_[k] = CalcPoseResidual(model_, last.kinematics, target.link, target.X_W_target,
                                      target.weights, goal_jacobian_[k]);
  }
  goal_valid_ = true;
}

void TrajectoryProblem::Update(const Eigen::Ref<const Eigen::VectorXd>& z) {
  UAMP_DEMAND(z.size() == num_variables(), "z has the wrong size");
  for (int t = 1; t < num_waypoints_; ++t) {
    const auto x = z.segment((t - 1) * n_, n_);
    WaypointCache& c = *cache_[t];
    if (c.valid && c.x == x) continue;
    UpdateWaypoint(t, x);
    if (t == num_waypoints_ - 1) goal_valid_ = false;
  }
  if (!goal_valid_) UpdateGoal();
}

double TrajectoryProblem::Objective(const Eigen::Ref<const Eigen::VectorXd>& z,
                                    Eigen::Ref<Eigen::VectorXd> gradient) {
  UAMP_DEMAND(z.size() == num_variables(), "z has the wrong size");
  const bool want_gradient = gradient.size() > 0;
  UAMP_DEMAND(!want_gradient || gradient.size() == num_variables(), "gradient size");
  if (want_gradient) gradient.setZero();
  double value = 0.0;
  // Travel: w_v Σ_t Σ_i D²_i (x_{t+1,i} − x_{t,i})².
  for (int t = 0; t + 1 < num_waypoints_; ++t) {
    for (int i = 0; i < n_; ++i) {
      const double d = WaypointValue(z, t + 1, i) - WaypointValue(z, t, i);
      const double w = velocity_weight_ * weights_sq_[i];
      value += w * d * d;
      if (want_gradient) {
        gradient[t * n_ + i] += 2.0 * w * d;
        if (t >= 1) gradient[(t - 1) * n_ + i] -= 2.0 * w * d;
      }
    }
  }
  // Smoothness: w_a Σ_t Σ_i D²_i (x_{t+1,i} − 2 x_{t,i} + x_{t−1,i})².
  for (int t = 1; t + 1 < num_waypoints_; ++t) {
    for (int i = 0; i < n_; ++i) {
      const double a =
          WaypointValue(z, t + 1, i) - 2.0 * WaypointValue(z, t, i) + WaypointValue(z, t - 1, i);
      const double w = acceleration_weight_ * weights_sq_[i];
      value += w * a * a;
      if (want_gradient) {
        gradient[t * n_ + i] += 2.0 * w * a;
        gradient[(t - 1) * n_ + i] -= 4.0 * w * a;
        if (t >= 2) gradient[(t - 2) * n_ + i] += 2.0 * w * a;
      }
    }
  }
  ++evaluations_;
  // Track the best point that satisfies every constraint when evaluated: NLopt's own answer is
  // not always it (SLSQP may return an infeasible last iterate).
  if (!best_feasible_ || value < best_feasible_objective_) {
    if (RelativeViolation(z) <= 1.0) {
      best_feasible_ = Eigen::VectorXd(z);
      best_feasible_objective_ = value;
    }
  }
  return value;
}

int TrajectoryProblem::num_equality_constraints() const {
  return static_cast<int>(chain_axes_.size()) * (num_waypoints_ - 1);
}

void TrajectoryProblem::EqualityConstraints(const Eigen::Ref<const Eigen::VectorXd>& z,
                                            Eigen::Ref<Eigen::VectorXd> c,
                                            Eigen::Ref<RowMajorMatrixXd> jacobian) {
  const int m = num_equality_constraints();
  UAMP_DEMAND(c.size() == m, "equality constraint vector size");
  const bool want_jacobian = jacobian.size() > 0;
  UAMP_DEMAND(!want_jacobian || (jacobian.rows() == m && jacobian.cols() == num_variables()),
              "equality Jacobian size");
  if (m == 0) return;
  Update(z);
  if (want_jacobian) jacobian.setZero();
  const int k = static_cast<int>(chain_axes_.size());
  for (int t = 1; t < num_waypoints_; ++t) {
    const WaypointCache& w = *cache_[t];
    for (int j = 0; j < k; ++j) {
      const int row = (t - 1) * k + j;
      c[row] = w.chain_h[chain_axes_[j]];
      if (want_jacobian) {
        jacobian.row(row).segment((t - 1) * n_, n_) = w.chain_J.row(chain_axes_[j]);
      }
    }
  }
}

int TrajectoryProblem::num_inequality_constraints() const {
  return num_goal_rows() + num_clearance_rows() + static_cast<int>(step_rows_.size());
}

double TrajectoryProblem::StepLimitValue(const StepLimitRow& row,
                                         const Eigen::Ref<const Eigen::VectorXd>& z) const {
  const int t = row.step, i = row.variable;
  if (row.kind == StepLimitRow::Kind::kVelocity) {
    const double d = WaypointValue(z, t + 1, i) - WaypointValue(z, t, i);
    return (d * d - max_step_ * max_step_) / (2.0 * max_step_);
  }
  const double a =
      WaypointValue(z, t + 1, i) - 2.0 * WaypointValue(z, t, i) + WaypointValue(z, t - 1, i);
  return (a * a - max_step_change_ * max_step_change_) / (2.0 * max_step_change_);
}

void TrajectoryProblem::InequalityConstraints(const Eigen::Ref<const Eigen::VectorXd>& z,
                                              Eigen::Ref<Eigen::VectorXd> c,
                                              Eigen::Ref<RowMajorMatrixXd> jacobian) {
  const int m = num_inequality_constraints();
  UAMP_DEMAND(c.size() == m, "inequality constraint vector size");
  const bool want_jacobian = jacobian.size() > 0;
  UAMP_DEMAND(!want_jacobian || (jacobian.rows() == m && jacobian.cols() == num_variables()),
              "inequality Jacobian size");
  if (m == 0) return;
  Update(z);
  if (want_jacobian) jacobian.setZero();
  int row = 0;
  const int last = (num_waypoints_ - 2) * n_;  // column of x_{T−1}
  for (const GoalRow& g : goal_rows_) {
    const int offset = g.kind == GoalRow::Kind::kPosition ? 0 : 3;
    const Eigen::Vector3d e = goal_error_[g.target].segment<3>(offset);
    c[row] = (e.squaredNorm() - g.radius * g.radius) / (2.0 * g.radius);
    if (want_jacobian) {
      jacobian.row(row).segment(last, n_) =
          (e.transpose() * goal_jacobian_[g.target].middleRows<3>(offset)) / g.radius;
    }
    ++row;
  }
  for (int t = 1; t <= num_clearance_rows(); ++t) {
    const WaypointCache& w = *cache_[t];
    c[row] = w.clearance_value;
    if (want_jacobian) jacobian.row(row).segment((t - 1) * n_, n_) = w.clearance_gradient;
    ++row;
  }
  for (const StepLimitRow& s : step_rows_) {
    c[row] = StepLimitValue(s, z);
    if (want_jacobian) {
      const int t = s.step, i = s.variable;
      if (s.kind == StepLimitRow::Kind::kVelocity) {
        const double g = (WaypointValue(z, t + 1, i) - WaypointValue(z, t, i)) / max_step_;
        jacobian(row, t * n_ + i) += g;
        if (t >= 1) jacobian(row, (t - 1) * n_ + i) -= g;
      } else {
        const double g = (WaypointValue(z, t + 1, i) - 2.0 * WaypointValue(z, t, i) +
                          WaypointValue(z, t - 1, i)) /
                         max_step_change_;
        jacobian(row, t * n_ + i) += g;
        jacobian(row, (t - 1) * n_ + i) -= 2.0 * g;
        if (t >= 2) jacobian(row, (t - 2) * n_ + i) += g;
      }
    }
    ++row;
  }
}

std::string TrajectoryProblem::EqualityName(int row) const {
  const int k = static_cast<int>(chain_axes_.size());
  UAMP_DEMAND(row >= 0 && row < num_equality_constraints(), "equality row");
  std::ostringstream s;
  s << "chain t=" << row / k + 1 << " " << kAxisNames[chain_axes_[row % k]];
  return s.str();
}

std::string TrajectoryProblem::InequalityName(int row) const {
  UAMP_DEMAND(row >= 0 && row < num_inequality_constraints(), "inequality row");
  std::ostringstream s;
  if (row < num_goal_rows()) {
    const GoalRow& g = goal_rows_[row];
    switch (g.kind) {
      case GoalRow::Kind::kPosition:
        s << "goal pose " << g.target << " position";
        break;
      case GoalRow::Kind::kOrientation:
        s << "goal pose " << g.target << " orientation";
        break;
    }
    return s.str();
  }
  row -= num_goal_rows();
  if (row < num_clearance_rows()) {
    s << "clearance t=" << row + 1;
    return s.str();
  }
  row -= num_clearance_rows();
  const StepLimitRow& r = step_rows_[row];
  s << (r.kind == StepLimitRow::Kind::kVelocity ? "velocity t=" : "acceleration t=") << r.step
    << " x[" << r.variable << "]";
  return s.str();
}

Eigen::VectorXd TrajectoryProblem::EqualityTolerances() const {
  return Eigen::VectorXd::Constant(num_equality_constraints(), chain_tolerance_);
}

Eigen::VectorXd TrajectoryProblem::InequalityTolerances() const {
  Eigen::VectorXd tolerance(num_inequality_constraints());
  int row = 0;
  for (const GoalRow& g : goal_rows_) tolerance[row++] = kRelativeInequalityTolerance * g.radius;
  for (int t = 1; t <= num_clearance_rows(); ++t) {
    tolerance[row++] = kRelativeInequalityTolerance * band_;
  }
  for (const StepLimitRow& r : step_rows_) {
    tolerance[row++] = kRelativeInequalityTolerance *
                       (r.kind == StepLimitRow::Kind::kVelocity ? max_step_ : max_step_change_);
  }
  return tolerance;
}

int TrajectoryProblem::StepRowKey(const StepLimitRow& row) const {
  return (row.kind == StepLimitRow::Kind::kVelocity ? 0 : num_waypoints_ * n_) + row.step * n_ +
         row.variable;
}

int TrajectoryProblem::EnableStepLimits(const Eigen::Ref<const Eigen::VectorXd>& z,
                                        double fraction) {
  int added = 0;
  const double fraction_sq = fraction * fraction;
  auto consider = [&](const StepLimitRow& row) {
    char& enabled = step_row_enabled_[StepRowKey(row)];
    if (enabled) return;
    const double limit = row.kind == StepLimitRow::Kind::kVelocity ? max_step_ : max_step_change_;
    // StepLimitValue = (v² − limit²) / (2 limit) ≥ (fraction² − 1) limit / 2.
    if (StepLimitValue(row, z) >= 0.5 * (fraction_sq - 1.0) * limit) {
      enabled = 1;
      step_rows_.push_back(row);
      ++added;
    }
  };
  for (int t = 0; t + 1 < num_waypoints_; ++t) {
    for (int i = 0; i < n_; ++i) {
      if (std::isfinite(max_step_)) consider({StepLimitRow::Kind::kVelocity, t, i});
      if (t >= 1 && std::isfinite(max_step_change_)) {
        consider({StepLimitRow::Kind::kAcceleration, t, i});
      }
    }
  }
  return added;
}

void TrajectoryProblem::EnableAllStepLimits() {
  auto enable = [&](const StepLimitRow& row) {
    char& enabled = step_row_enabled_[StepRowKey(row)];
    if (!enabled) step_rows_.push_back(row);
    enabled = 1;
  };
  for (int t = 0; t + 1 < num_waypoints_; ++t) {
    for (int i = 0; i < n_; ++i) {
      if (std::isfinite(max_step_)) enable({StepLimitRow::Kind::kVelocity, t, i});
      if (t >= 1 && std::isfinite(max_step_change_)) {
        enable({StepLimitRow::Kind::kAcceleration, t, i});
      }
    }
  }
}

double TrajectoryProblem::RelativeViolation(const Eigen::Ref<const Eigen::VectorXd>& z) {
  double worst = 0.0;
  for (int i = 0; i < num_variables(); ++i) {
    if (z[i] < lower_[i] || z[i] > upper_[i]) return std::numeric_limits<double>::infinity();
  }
  const int m_eq = num_equality_constraints();
  const int m_in = num_inequality_constraints();
  scratch_c_.resize(std::max(m_eq, m_in));
  RowMajorMatrixXd none(0, 0);
  if (m_eq > 0) {
    auto c = scratch_c_.head(m_eq);
    EqualityConstraints(z, c, none);
    worst = std::max(worst, c.cwiseAbs().maxCoeff() / chain_tolerance_);
  }
  if (m_in > 0) {
    auto c = scratch_c_.head(m_in);
    InequalityConstraints(z, c, none);
    worst = std::max(worst, (c.array() / InequalityTolerances().array()).maxCoeff());
  }
  if (!std::isfinite(worst)) return std::numeric_limits<double>::infinity();
  return worst;
}

}  // namespace uamp::planner
