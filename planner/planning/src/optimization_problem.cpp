// The trajectory NLP: objective, constraints, analytic gradients, per-waypoint cache.

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "uamp/model/demand.h"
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
};

// A configuration whose clearance is constrained: waypoint `step` itself (fraction 0), or the
// point (1 − fraction)·x_step + fraction·x_{step+1} of a segment.
//
// Rows, each (depth² − b²)/(2b) with depth = (aim + b − d)⁺ and b the band (so c ≤ 0 ⟺ d ≥ aim
// for one pair, C¹ where pairs enter the band): one per tracked pair (its own aim), and one for
// the sum over every other pair (aim = safety distance + margin). A tracked pair missing from the
// query is farther than its aim + band: depth 0.
struct TrajectoryProblem::ClearancePoint {
  struct Tracked {
    std::int64_t key = 0;
    double aim = 0.0;
  };
  int step = 1;
  double fraction = 0.0;
  bool valid = false;
  Eigen::VectorXd x;            // segment points only (waypoints use their WaypointCache)
  KinematicsData kinematics;    // segment points only
  std::vector<ClearancePair> pairs;
  std::vector<double> gradients;  // n per pair
  std::vector<Tracked> tracked;
  double others_aim = 0.0;
  Eigen::VectorXd values;         // tracked rows, then the others row
  Eigen::MatrixXd row_gradients;  // n × rows
  double query_distance() const {
    double reach = others_aim;
    for (const Tracked& t : tracked) reach = std::max(reach, t.aim);
    return reach;
  }
  int rows() const { return static_cast<int>(tracked.size()) + 1; }
};

TrajectoryProblem::TrajectoryProblem(const Model& model, std::optional<ClosedChain> chain,
                                     StepGoal goal,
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
      chain_tolerance_(options.chain_tolerance),
      max_step_(max_step),
      max_step_change_(max_step_change),
      clearance_(clearance) {
  UAMP_DEMAND(ValidateOptimizationOptions(options, n_).empty(), "invalid optimisation options");
  UAMP_DEMAND(start_.size() == n_, "start has the wrong size");
  UAMP_DEMAND(max_step_ > 0.0 && max_step_change_ > 0.0, "step limits must be positive");
  // The sums as integrals over a trajectory of unit duration (Δt = 1/(T−1)):
  // ∫‖ẋ‖² ≈ (T−1) Σ‖Δx‖², ∫‖ẍ‖² ≈ (T−1)³ Σ‖Δ²x‖², so the weights mean the same for any T.
  const double steps = num_waypoints_ - 1.0;
  velocity_scale_ = options.velocity_weight * (options.time_normalized_objective ? steps : 1.0);
  acceleration_scale_ = options.acceleration_weight *
                        (options.time_normalized_objective ? steps * steps * steps : 1.0);
  weights_sq_ = options.variable_weights.size() == 0
                    ? Eigen::VectorXd::Ones(n_)
                    : Eigen::VectorXd(options.variable_weights.array().square());
  safety_distance_ = options.safety_distance.value_or(0.0);
  aim_ = safety_distance_ + options.clearance_margin;
  band_ = options.collision_band;
  goal_tolerance_ = {goal_.position_tolerance, goal_.orientation_tolerance,
                     goal_.variable_tolerance};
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

  model_lower_ = model_.PositionLowerLimits();
  model_upper_ = model_.PositionUpperLimits();
  const Eigen::VectorXd& lower = model_lower_;
  const Eigen::VectorXd& upper = model_upper_;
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
  }
  if (clearance_) {
    for (int t = 1; t < num_waypoints_; ++t) {
      auto p = std::make_unique<ClearancePoint>();
      p->step = t;
      p->others_aim = aim_;
      points_.push_back(std::move(p));
    }
    for (int t = 0; t + 1 < num_waypoints_; ++t) {
      for (int k = 1; k <= options.segment_checks; ++k) {
        AddSegmentClearance(t, static_cast<double>(k) / (options.segment_checks + 1));
      }
    }
  }
  CountClearanceRows();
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
  if (clearance_) QueryClearance(points_[t - 1].get(), c.kinematics);
}

void TrajectoryProblem::QueryClearance(ClearancePoint* p, const KinematicsData& kinematics) {
  p->pairs.clear();
  p->gradients.clear();
  const Eigen::VectorXd& x = p->fraction == 0.0 ? cache_[p->step]->x : p->x;
  clearance_->Calc(x, kinematics, p->query_distance() + band_, &p->pairs, &p->gradients);
  UAMP_DEMAND(p->gradients.size() == p->pairs.size() * static_cast<std::size_t>(n_),
              "clearance function returned gradients of the wrong size");
  p->valid = true;
  ComputeClearanceRows(p);
}

void TrajectoryProblem::ComputeClearanceRows(ClearancePoint* p) const {
  const int rows = p->rows();
  const int others = rows - 1;
  p->values.setConstant(rows, -0.5 * band_);  // depth 0
  p->row_gradients.setZero(n_, rows);
  double others_sum = 0.0;
  for (std::size_t k = 0; k < p->pairs.size(); ++k) {
    const ClearancePair& pair = p->pairs[k];
    int row = others;
    double aim = p->others_aim;
    for (int j = 0; j < others; ++j) {
      if (p->tracked[j].key == pair.key) {
        row = j;
        aim = p->tracked[j].aim;
        break;
      }
    }
    const double depth = aim + band_ - pair.distance;
    if (depth <= 0.0) continue;
    const Eigen::Map<const Eigen::VectorXd> gradient(p->gradients.data() + k * n_, n_);
    p->row_gradients.col(row) -= (depth / band_) * gradient;
    if (row == others) {
      others_sum += depth * depth;
    } else {
      p->values[row] = (depth * depth - band_ * band_) / (2.0 * band_);  // one pair per key
    }
  }
  p->values[others] = (others_sum - band_ * band_) / (2.0 * band_);
}

void TrajectoryProblem::CountClearanceRows() {
  num_clearance_rows_ = 0;
  for (const auto& p : points_) num_clearance_rows_ += p->rows();
}

double TrajectoryProblem::clearance_target(int t) const {
  UAMP_DEMAND(t >= 1 && t < num_waypoints_, "waypoint index");
  if (!clearance_) return aim_;
  const ClearancePoint& p = *points_[t - 1];
  double aim = p.others_aim;
  for (const ClearancePoint::Tracked& tracked : p.tracked) aim = std::min(aim, tracked.aim);
  return aim;
}

int TrajectoryProblem::num_segment_points() const {
  return clearance_ ? static_cast<int>(points_.size()) - (num_waypoints_ - 1) : 0;
}

void TrajectoryProblem::TrackClearancePairs(const Eigen::Ref<const Eigen::VectorXd>& z,
                                            bool raise) {
  if (!clearance_) return;
  Update(z);
  for (auto& point : points_) {
    ClearancePoint& p = *point;
    if (raise) {
      // Give tracked pairs back the margin where z leaves room (a pair missing from the query is
      // farther than any aim).
      for (ClearancePoint::Tracked& t : p.tracked) {
        double d = std::numeric_limits<double>::infinity();
        for (const ClearancePair& pair : p.pairs) {
          if (pair.key == t.key) d = pair.distance;
        }
        t.aim = std::max(t.aim, std::min(d, aim_));
      }
    }
    // The query reached at least the others' aim + band: every pair that row could feel.
    for (const ClearancePair& pair : p.pairs) {
      if (pair.distance >= p.others_aim + band_) continue;
      // Relaxing, a new pair may stay as close as z has it; raising (z the last answer, which the
      // new rows are meant to correct), it gets the whole margin.
      const double aim = raise ? aim_ : std::clamp(pair.distance, safety_distance_, aim_);
      bool known = false;
      for (ClearancePoint::Tracked& t : p.tracked) {
        if (t.key == pair.key) {
          if (!raise) t.aim = std::min(t.aim, aim);
          known = true;
        }
      }
      if (!known) p.tracked.push_back({pair.key, aim});
    }
    ComputeClearanceRows(&p);
  }
  CountClearanceRows();
}

void TrajectoryProblem::RelaxToSeed(const Eigen::Ref<const Eigen::VectorXd>& z) {
  Update(z);
  for (GoalRow& g : goal_rows_) {
    const int offset = g.kind == GoalRow::Kind::kPosition ? 0 : 3;
    const double error = goal_error_[g.target].segment<3>(offset).norm();
    const double full = g.kind == GoalRow::Kind::kPosition ? goal_tolerance_[0]
                                                           : goal_tolerance_[1];
    g.radius = std::max(g.radius, std::min(error, full));
  }
  const int last = (num_waypoints_ - 2) * n_;
  for (const auto& [index, value] : goal_.variable_targets) {
    const double x = z[last + index];
    if (x < lower_[last + index]) {
      lower_[last + index] = std::max({x, value - goal_tolerance_[2], model_lower_[index]});
    }
    if (x > upper_[last + index]) {
      upper_[last + index] = std::min({x, value + goal_tolerance_[2], model_upper_[index]});
    }
  }
  TrackClearancePairs(z, false);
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
    if (c.valid && c.x == x) {
      // Rows may have been added (tracking) since this waypoint's last query.
      if (clearance_ && !points_[t - 1]->valid) QueryClearance(points_[t - 1].get(), c.kinematics);
      continue;
    }
    UpdateWaypoint(t, x);
    if (t == num_waypoints_ - 1) goal_valid_ = false;
  }
  if (!goal_valid_) UpdateGoal();
  for (std::size_t k = num_waypoints_ - 1; k < points_.size(); ++k) {
    ClearancePoint& p = *points_[k];
    const Eigen::VectorXd& a = p.step == 0 ? start_ : cache_[p.step]->x;
    const Eigen::VectorXd& b = cache_[p.step + 1]->x;
    scratch_x_ = a + p.fraction * (b - a);
    if (p.valid && p.x == scratch_x_) continue;
    p.x = scratch_x_;
    CalcForwardKinematics(model_, Eigen::Isometry3d::Identity(), p.x, &p.kinematics);
    QueryClearance(&p, p.kinematics);
  }
}

void TrajectoryProblem::AddSegmentClearance(int step, double fraction) {
  UAMP_DEMAND(clearance_ != nullptr, "segment clearance points need a clearance function");
  UAMP_DEMAND(step >= 0 && step + 1 < num_waypoints_, "segment index");
  UAMP_DEMAND(fraction > 0.0 && fraction < 1.0, "segment fraction must be in (0, 1)");
  auto p = std::make_unique<ClearancePoint>();
  p->step = step;
  p->fraction = fraction;
  p->others_aim = aim_;
  p->x = Eigen::VectorXd::Zero(n_);
  p->kinematics = MakeKinematicsData(model_);
  points_.push_back(std::move(p));
  CountClearanceRows();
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
      const double w = velocity_scale_ * weights_sq_[i];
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
      const double w = acceleration_scale_ * weights_sq_[i];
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
                                            Eigen::Ref<RowMajorMatrixXd> jacobian,
                                            std::vector<JacobianBlock>* written) {
  const int m = num_equality_constraints();
  UAMP_DEMAND(c.size() == m, "equality constraint vector size");
  const bool want_jacobian = jacobian.size() > 0;
  UAMP_DEMAND(!want_jacobian || (jacobian.rows() == m && jacobian.cols() == num_variables()),
              "equality Jacobian size");
  if (m == 0) return;
  Update(z);
  if (want_jacobian && !written) jacobian.setZero();
  const int k = static_cast<int>(chain_axes_.size());
  for (int t = 1; t < num_waypoints_; ++t) {
    const WaypointCache& w = *cache_[t];
    for (int j = 0; j < k; ++j) {
      const int row = (t - 1) * k + j;
      c[row] = w.chain_h[chain_axes_[j]];
      if (want_jacobian) {
        jacobian.row(row).segment((t - 1) * n_, n_) = w.chain_J.row(chain_axes_[j]);
        if (written) written->push_back({row, (t - 1) * n_, n_});
      }
    }
  }
}

int TrajectoryProblem::num_inequality_constraints() const {
  return num_goal_rows() + num_clearance_rows_ + static_cast<int>(step_rows_.size());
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
                                              Eigen::Ref<RowMajorMatrixXd> jacobian,
                                              std::vector<JacobianBlock>* written) {
  const int m = num_inequality_constraints();
  UAMP_DEMAND(c.size() == m, "inequality constraint vector size");
  const bool want_jacobian = jacobian.size() > 0;
  UAMP_DEMAND(!want_jacobian || (jacobian.rows() == m && jacobian.cols() == num_variables()),
              "inequality Jacobian size");
  if (m == 0) return;
  Update(z);
  if (want_jacobian && !written) jacobian.setZero();
  auto note = [&](int row, int column, int length) {
    if (written) written->push_back({row, column, length});
  };
  int row = 0;
  const int last = (num_waypoints_ - 2) * n_;  // column of x_{T−1}
  for (const GoalRow& g : goal_rows_) {
    const int offset = g.kind == GoalRow::Kind::kPosition ? 0 : 3;
    const Eigen::Vector3d e = goal_error_[g.target].segment<3>(offset);
    c[row] = (e.squaredNorm() - g.radius * g.radius) / (2.0 * g.radius);
    if (want_jacobian) {
      jacobian.row(row).segment(last, n_) =
          (e.transpose() * goal_jacobian_[g.target].middleRows<3>(offset)) / g.radius;
      note(row, last, n_);
    }
    ++row;
  }
  for (const auto& point : points_) {
    const ClearancePoint& p = *point;
    for (int j = 0; j < p.rows(); ++j) {
      c[row] = p.values[j];
      if (want_jacobian) {
        if (p.fraction == 0.0) {
          jacobian.row(row).segment((p.step - 1) * n_, n_) = p.row_gradients.col(j).transpose();
          note(row, (p.step - 1) * n_, n_);
        } else {
          // x(s) = (1 − s) x_t + s x_{t+1}.
          if (p.step >= 1) {
            jacobian.row(row).segment((p.step - 1) * n_, n_) =
                (1.0 - p.fraction) * p.row_gradients.col(j).transpose();
            note(row, (p.step - 1) * n_, n_);
          }
          jacobian.row(row).segment(p.step * n_, n_) =
              p.fraction * p.row_gradients.col(j).transpose();
          note(row, p.step * n_, n_);
        }
      }
      ++row;
    }
  }
  for (const StepLimitRow& s : step_rows_) {
    c[row] = StepLimitValue(s, z);
    if (want_jacobian) {
      const int t = s.step, i = s.variable;
      if (s.kind == StepLimitRow::Kind::kVelocity) {
        const double g = (WaypointValue(z, t + 1, i) - WaypointValue(z, t, i)) / max_step_;
        jacobian(row, t * n_ + i) += g;
        note(row, t * n_ + i, 1);
        if (t >= 1) {
          jacobian(row, (t - 1) * n_ + i) -= g;
          note(row, (t - 1) * n_ + i, 1);
        }
      } else {
        const double g = (WaypointValue(z, t + 1, i) - 2.0 * WaypointValue(z, t, i) +
                          WaypointValue(z, t - 1, i)) /
                         max_step_change_;
        jacobian(row, t * n_ + i) += g;
        jacobian(row, (t - 1) * n_ + i) -= 2.0 * g;
        note(row, t * n_ + i, 1);
        note(row, (t - 1) * n_ + i, 1);
        if (t >= 2) {
          jacobian(row, (t - 2) * n_ + i) += g;
          note(row, (t - 2) * n_ + i, 1);
        }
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
  if (row < num_clearance_rows_) {
    for (const auto& point : points_) {
      const ClearancePoint& p = *point;
      if (row >= p.rows()) {
        row -= p.rows();
        continue;
      }
      if (p.fraction == 0.0) {
        s << "clearance t=" << p.step;
      } else {
        s << "clearance between t=" << p.step << " and t=" << p.step + 1 << " at " << p.fraction;
      }
      if (row < static_cast<int>(p.tracked.size())) {
        s << ": " << clearance_->DescribePair(p.tracked[row].key);
      } else {
        s << ": other pairs";
      }
      return s.str();
    }
  }
  row -= num_clearance_rows_;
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
  for (int k = 0; k < num_clearance_rows_; ++k) {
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
