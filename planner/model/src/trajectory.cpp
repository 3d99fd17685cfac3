#include "uamp/model/trajectory.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include "uamp/model/demand.h"
#include "uamp/model/vkc.h"

namespace uamp::planner {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Relative margin the parameterisation keeps below every limit, so that evaluating the curve in
// a different order of operations (Evaluate, a client's own formula) stays within the limit.
constexpr double kLimitMargin = 1e-9;

// A segment's velocity and acceleration at its two ends and its velocity vertex.
struct SegmentPeaks {
  double velocity = 0.0;      // max |q̇| over the segment.
  double acceleration = 0.0;  // max |q̈| over the segment.
};

// Exact peaks of one variable on a Hermite segment of duration h from (q_a, v_a) to (q_b, v_b):
// q̈ is linear in s, so its extremes are at the ends; q̇ is quadratic, so its extreme is at an
// end or where q̈ changes sign.
SegmentPeaks CalcSegmentPeaks(double h, double delta, double v_a, double v_b) {
  const double d = delta / h;
  const double a_0 = (6.0 * d - 4.0 * v_a - 2.0 * v_b) / h;
  const double a_1 = (-6.0 * d + 2.0 * v_a + 4.0 * v_b) / h;
  SegmentPeaks peaks;
  peaks.acceleration = std::max(std::abs(a_0), std::abs(a_1));
  peaks.velocity = std::max(std::abs(v_a), std::abs(v_b));
  if ((a_0 > 0.0 && a_1 < 0.0) || (a_0 < 0.0 && a_1 > 0.0)) {
    const double s = a_0 / (a_0 - a_1);
    const double v = 6.0 * s * (1.0 - s) * d + (3.0 * s * s - 4.0 * s + 1.0) * v_a +
                     (3.0 * s * s - 2.0 * s) * v_b;
    peaks.velocity = std::max(peaks.velocity, std::abs(v));
  }
  return peaks;
}

double HermitePosition(double s, double h, double q_a, double v_a, double q_b, double v_b) {
  const double s2 = s * s;
  const double s3 = s2 * s;
  return (2.0 * s3 - 3.0 * s2 + 1.0) * q_a + (s3 - 2.0 * s2 + s) * h * v_a +
         (-2.0 * s3 + 3.0 * s2) * q_b + (s3 - s2) * h * v_b;
}

std::string VariableLabel(int i, const std::vector<std::string>& names) {
  std::ostringstream s;
  s << "variable " << i;
  if (i < static_cast<int>(names.size())) s << " (" << names[i] << ")";
  return s.str();
}

[[noreturn]] void Fail(std::string_view where, const std::string& what) {
  throw std::invalid_argument(std::string(where) + ": " + what);
}

// The clamped C² cubic spline through the knots of `positions` (n × K) with segment durations
// taken from `times`: writes the knot velocities (n × K, zero at both ends). The interior
// equations
//   h_k v_{k−1} + 2(h_{k−1} + h_k) v_k + h_{k−1} v_{k+1} = 3(h_k d_{k−1} + h_{k−1} d_k),
// with h_k = t_{k+1} − t_k and d_k = (q_{k+1} − q_k)/h_k, equate q̈ on both sides of knot k.
// The system is strictly diagonally dominant, so the Thomas algorithm is stable without pivoting.
class SplineSolver {
 public:
  SplineSolver(int n, int num_knots)
      : h_(num_knots - 1), c_prime_(num_knots), rhs_(n, num_knots), velocities_(n, num_knots) {}

  const Eigen::MatrixXd& velocities() const { return velocities_; }
  const std::vector<double>& durations() const { return h_; }

  void Solve(const std::vector<double>& times, const Eigen::MatrixXd& positions) {
    const int num_knots = static_cast<int>(times.size());
    for (int k = 0; k + 1 < num_knots; ++k) h_[k] = times[k + 1] - times[k];
    velocities_.setZero();
    if (num_knots < 3) return;
    // Forward elimination; rhs_ column j holds r'_j.
    for (int j = 1; j + 1 < num_knots; ++j) {
      const double h_prev = h_[j - 1];
      const double h_next = h_[j];
      const double sub = h_next;
      const double diagonal = 2.0 * (h_prev + h_next);
      const double super = h_prev;
      const double denominator = (j == 1) ? diagonal : diagonal - sub * c_prime_[j - 1];
      c_prime_[j] = super / denominator;
      rhs_.col(j) = (3.0 * h_next / h_prev) * (positions.col(j) - positions.col(j - 1)) +
                    (3.0 * h_prev / h_next) * (positions.col(j + 1) - positions.col(j));
      if (j > 1) rhs_.col(j) -= sub * rhs_.col(j - 1);
      rhs_.col(j) /= denominator;
    }
    velocities_.col(num_knots - 2) = rhs_.col(num_knots - 2);
    for (int j = num_knots - 3; j >= 1; --j) {
      velocities_.col(j) = rhs_.col(j) - c_prime_[j] * velocities_.col(j + 1);
    }
  }

 private:
  std::vector<double> h_;
  std::vector<double> c_prime_;
  Eigen::MatrixXd rhs_;
  Eigen::MatrixXd velocities_;
};

// Per segment, how far over (> 1) or under (< 1) its limits the segment is:
//   r_k = max_i max(peak |q̇_i| / v_max_i, sqrt(peak |q̈_i| / a_max_i)).
// Scaling the segment's duration by r_k alone would make it exactly tight if it were isolated;
// scaling every duration by λ scales every r_k by exactly 1/λ.
void CalcSegmentRatios(const Eigen::MatrixXd& positions, const SplineSolver& spline,
                       const Eigen::VectorXd& inverse_velocity_squared,
                       const Eigen::VectorXd& inverse_acceleration, std::vector<double>* ratios) {
  const int n = static_cast<int>(positions.rows());
  const std::vector<double>& h = spline.durations();
  const Eigen::MatrixXd& v = spline.velocities();
  for (std::size_t k = 0; k < h.size(); ++k) {
    const int a = static_cast<int>(k);
    double ratio_squared = 0.0;
    for (int i = 0; i < n; ++i) {
      const SegmentPeaks peaks =
          CalcSegmentPeaks(h[k], positions(i, a + 1) - positions(i, a), v(i, a), v(i, a + 1));
      ratio_squared = std::max(
          ratio_squared, std::max(peaks.velocity * peaks.velocity * inverse_velocity_squared[i],
                                  peaks.acceleration * inverse_acceleration[i]));
    }
    (*ratios)[k] = std::sqrt(ratio_squared);
  }
}

void CumulativeTimes(const std::vector<double>& durations, std::vector<double>* times) {
  (*times)[0] = 0.0;
  for (std::size_t k = 0; k < durations.size(); ++k) (*times)[k + 1] = (*times)[k] + durations[k];
}

}  // namespace

Trajectory::Trajectory(std::vector<double> times, std::vector<Eigen::VectorXd> positions,
                       std::vector<Eigen::VectorXd> velocities,
                       std::vector<std::string> variable_names)
    : times_(std::move(times)),
      positions_(std::move(positions)),
      velocities_(std::move(velocities)),
      names_(std::move(variable_names)) {
  constexpr std::string_view kWhere = "Trajectory";
  if (times_.empty()) Fail(kWhere, "no knots (at least one time is needed)");
  if (positions_.size() != times_.size() || velocities_.size() != times_.size()) {
    std::ostringstream s;
    s << times_.size() << " times but " << positions_.size() << " positions and "
      << velocities_.size() << " velocities (one of each per knot)";
    Fail(kWhere, s.str());
  }
  const Eigen::Index n = positions_[0].size();
  if (n == 0) Fail(kWhere, "the knots have no variables (positions[0] is empty)");
  if (!names_.empty() && static_cast<Eigen::Index>(names_.size()) != n) {
    std::ostringstream s;
    s << names_.size() << " variable names for " << n << " variables";
    Fail(kWhere, s.str());
  }
  if (times_[0] != 0.0) {
    std::ostringstream s;
    s << "times[0] must be 0, got " << times_[0];
    Fail(kWhere, s.str());
  }
  for (std::size_t k = 0; k < times_.size(); ++k) {
    if (!std::isfinite(times_[k]) || (k > 0 && !(times_[k] > times_[k - 1]))) {
      std::ostringstream s;
      s.precision(17);
      s << "times must be finite and strictly increasing: times[" << k << "] = " << times_[k];
      if (k > 0) s << " after times[" << k - 1 << "] = " << times_[k - 1];
      Fail(kWhere, s.str());
    }
    for (const auto* list : {&positions_, &velocities_}) {
      const char* kind = list == &positions_ ? "positions" : "velocities";
      const Eigen::VectorXd& x = (*list)[k];
      if (x.size() != n) {
        std::ostringstream s;
        s << kind << "[" << k << "] has " << x.size() << " entries, expected " << n;
        Fail(kWhere, s.str());
      }
      for (Eigen::Index i = 0; i < n; ++i) {
        if (!std::isfinite(x[i])) {
          std::ostringstream s;
          s << kind << "[" << k << "], " << VariableLabel(static_cast<int>(i), names_)
            << " is not finite (" << x[i] << ")";
          Fail(kWhere, s.str());
        }
      }
    }
  }
  if (times_.size() == 1 && !velocities_[0].isZero(0.0)) {
    Fail(kWhere, "a single-knot (zero-duration) trajectory must have zero velocity");
  }
}

void Trajectory::Evaluate(double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                          Eigen::Ref<Eigen::VectorXd> qdd) const {
  const Eigen::Index n = positions_.front().size();
  UAMP_DEMAND(!std::isnan(t), "Trajectory::Evaluate: t is NaN");
  UAMP_DEMAND(q.size() == n && qd.size() == n && qdd.size() == n,
              "Trajectory::Evaluate: outputs must have num_variables() entries");
  if (t < 0.0 || t > duration() || times_.size() == 1) {
    const Eigen::VectorXd& rest = t > duration() ? positions_.back() : positions_.front();
    q = rest;
    qd.setZero();
    qdd.setZero();
    return;
  }
  // Segment k with t_k ≤ t < t_{k+1}; t == duration() uses the last segment.
  const auto upper = std::upper_bound(times_.begin(), times_.end(), t);
  const std::size_t k =
      std::min<std::size_t>(static_cast<std::size_t>(upper - times_.begin()), times_.size() - 1) -
      1;
  const double h = times_[k + 1] - times_[k];
  const double s = (t - times_[k]) / h;
  const double s2 = s * s;
  const double s3 = s2 * s;
  const Eigen::VectorXd& q_a = positions_[k];
  const Eigen::VectorXd& q_b = positions_[k + 1];
  const Eigen::VectorXd& v_a = velocities_[k];
  const Eigen::VectorXd& v_b = velocities_[k + 1];
  const double h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
  const double h10 = (s3 - 2.0 * s2 + s) * h;
  const double h01 = -2.0 * s3 + 3.0 * s2;
  const double h11 = (s3 - s2) * h;
  const double g_d = 6.0 * s * (1.0 - s) / h;
  const double g_a = 3.0 * s2 - 4.0 * s + 1.0;
  const double g_b = 3.0 * s2 - 2.0 * s;
  const double a_d = (6.0 - 12.0 * s) / (h * h);
  const double a_a = (6.0 * s - 4.0) / h;
  const double a_b = (6.0 * s - 2.0) / h;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double delta = q_b[i] - q_a[i];
    q[i] = h00 * q_a[i] + h10 * v_a[i] + h01 * q_b[i] + h11 * v_b[i];
    qd[i] = g_d * delta + g_a * v_a[i] + g_b * v_b[i];
    qdd[i] = a_d * delta + a_a * v_a[i] + a_b * v_b[i];
  }
}

Eigen::VectorXd Trajectory::PeakVelocity() const {
  const int n = num_variables();
  Eigen::VectorXd peak = Eigen::VectorXd::Zero(n);
  for (std::size_t k = 0; k + 1 < times_.size(); ++k) {
    const double h = times_[k + 1] - times_[k];
    for (int i = 0; i < n; ++i) {
      const SegmentPeaks p = CalcSegmentPeaks(h, positions_[k + 1][i] - positions_[k][i],
                                              velocities_[k][i], velocities_[k + 1][i]);
      peak[i] = std::max(peak[i], p.velocity);
    }
  }
  return peak;
}

Eigen::VectorXd Trajectory::PeakAcceleration() const {
  const int n = num_variables();
  Eigen::VectorXd peak = Eigen::VectorXd::Zero(n);
  for (std::size_t k = 0; k + 1 < times_.size(); ++k) {
    const double h = times_[k + 1] - times_[k];
    for (int i = 0; i < n; ++i) {
      const SegmentPeaks p = CalcSegmentPeaks(h, positions_[k + 1][i] - positions_[k][i],
                                              velocities_[k][i], velocities_[k + 1][i]);
      peak[i] = std::max(peak[i], p.acceleration);
    }
  }
  return peak;
}

void Trajectory::PositionBounds(Eigen::Ref<Eigen::VectorXd> lower,
                                Eigen::Ref<Eigen::VectorXd> upper) const {
  const int n = num_variables();
  UAMP_DEMAND(lower.size() == n && upper.size() == n,
              "Trajectory::PositionBounds: outputs must have num_variables() entries");
  lower = positions_.front();
  upper = positions_.front();
  for (std::size_t k = 0; k + 1 < times_.size(); ++k) {
    const double h = times_[k + 1] - times_[k];
    for (int i = 0; i < n; ++i) {
      const double q_a = positions_[k][i];
      const double q_b = positions_[k + 1][i];
      const double v_a = velocities_[k][i];
      const double v_b = velocities_[k + 1][i];
      lower[i] = std::min(lower[i], q_b);
      upper[i] = std::max(upper[i], q_b);
      // Interior extremes where q̇(s) = A s² + B s + C vanishes.
      const double d = (q_b - q_a) / h;
      const double a = -6.0 * d + 3.0 * v_a + 3.0 * v_b;
      const double b = 6.0 * d - 4.0 * v_a - 2.0 * v_b;
      const double c = v_a;
      double roots[2];
      int num_roots = 0;
      if (a == 0.0) {
        if (b != 0.0) roots[num_roots++] = -c / b;
      } else {
        const double discriminant = b * b - 4.0 * a * c;
        if (discriminant >= 0.0) {
          const double w = -0.5 * (b + std::copysign(std::sqrt(discriminant), b));
          roots[num_roots++] = w / a;
          if (w != 0.0) roots[num_roots++] = c / w;
        }
      }
      for (int r = 0; r < num_roots; ++r) {
        if (!(roots[r] > 0.0 && roots[r] < 1.0)) continue;
        const double q = HermitePosition(roots[r], h, q_a, v_a, q_b, v_b);
        lower[i] = std::min(lower[i], q);
        upper[i] = std::max(upper[i], q);
      }
    }
  }
}

Trajectory TimeParameterize(const std::vector<Eigen::VectorXd>& waypoints,
                            const TimingLimits& limits,
                            const TimeParameterizationOptions& options) {
  constexpr std::string_view kWhere = "TimeParameterize";
  const Eigen::Index n = limits.max_velocity.size();
  const std::vector<std::string>& names = limits.variable_names;
  if (n == 0 || limits.max_acceleration.size() != n) {
    std::ostringstream s;
    s << "limits have " << n << " max_velocity and " << limits.max_acceleration.size()
      << " max_acceleration entries; both must have one entry per variable (≥ 1)";
    Fail(kWhere, s.str());
  }
  if (!names.empty() && static_cast<Eigen::Index>(names.size()) != n) {
    std::ostringstream s;
    s << "limits have " << names.size() << " variable names for " << n << " variables";
    Fail(kWhere, s.str());
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    for (const auto* limit : {&limits.max_velocity, &limits.max_acceleration}) {
      const double value = (*limit)[i];
      if (!(value > 0.0)) {
        std::ostringstream s;
        s << (limit == &limits.max_velocity ? "max_velocity" : "max_acceleration") << " of "
          << VariableLabel(static_cast<int>(i), names) << " must be > 0 (+inf = unlimited), got "
          << value;
        Fail(kWhere, s.str());
      }
    }
  }
  auto check_scale = [&](const char* name, double value) {
    if (!(value > 0.0 && value <= 1.0)) {
      std::ostringstream s;
      s << "options." << name << " must be in (0, 1], got " << value;
      Fail(kWhere, s.str());
    }
  };
  check_scale("velocity_scale", options.velocity_scale);
  check_scale("acceleration_scale", options.acceleration_scale);
  if (!(options.min_segment_duration > 0.0 && std::isfinite(options.min_segment_duration))) {
    std::ostringstream s;
    s << "options.min_segment_duration must be finite and > 0 s, got "
      << options.min_segment_duration;
    Fail(kWhere, s.str());
  }
  if (options.max_iterations < 0) {
    std::ostringstream s;
    s << "options.max_iterations must be ≥ 0, got " << options.max_iterations;
    Fail(kWhere, s.str());
  }
  if (waypoints.empty()) Fail(kWhere, "no waypoints (at least one is needed)");
  for (std::size_t w = 0; w < waypoints.size(); ++w) {
    if (waypoints[w].size() != n) {
      std::ostringstream s;
      s << "waypoint " << w << " has " << waypoints[w].size() << " entries, expected " << n
        << " (one per variable of the limits)";
      Fail(kWhere, s.str());
    }
    for (Eigen::Index i = 0; i < n; ++i) {
      if (!std::isfinite(waypoints[w][i])) {
        std::ostringstream s;
        s << "waypoint " << w << ", " << VariableLabel(static_cast<int>(i), names)
          << " is not finite (" << waypoints[w][i] << ")";
        Fail(kWhere, s.str());
      }
    }
  }

  // Distinct consecutive waypoints become the knots; knot_waypoint is the last of each run of
  // repeats, so a segment runs between adjacent waypoints.
  std::vector<int> knot_waypoint = {0};
  for (int w = 1; w < static_cast<int>(waypoints.size()); ++w) {
    if (waypoints[w] == waypoints[w - 1]) {
      knot_waypoint.back() = w;
    } else {
      knot_waypoint.push_back(w);
    }
  }
  const int num_knots = static_cast<int>(knot_waypoint.size());
  Eigen::MatrixXd positions(n, num_knots);
  for (int k = 0; k < num_knots; ++k) positions.col(k) = waypoints[knot_waypoint[k]];
  auto make_trajectory = [&](std::vector<double> times, const Eigen::MatrixXd& velocities) {
    std::vector<Eigen::VectorXd> q(num_knots), v(num_knots);
    for (int k = 0; k < num_knots; ++k) {
      q[k] = positions.col(k);
      v[k] = velocities.col(k);
    }
    return Trajectory(std::move(times), std::move(q), std::move(v), names);
  };
  if (num_knots == 1) {
    return make_trajectory({0.0}, Eigen::MatrixXd::Zero(n, 1));
  }

  const Eigen::VectorXd max_velocity = options.velocity_scale * limits.max_velocity;
  const Eigen::VectorXd max_acceleration = options.acceleration_scale * limits.max_acceleration;
  // 1/v_max² and 1/a_max (0 for unlimited) for the ratios.
  const Eigen::VectorXd inverse_velocity_squared = max_velocity.array().square().inverse();
  const Eigen::VectorXd inverse_acceleration = max_acceleration.array().inverse();
  const double min_duration = options.min_segment_duration;
  const int num_segments = num_knots - 1;

  // Initial durations: the time each variable needs at its velocity limit, and the time a
  // rest-to-rest move needs at its acceleration limit (sqrt(Δ/a), a lower-bound scale).
  std::vector<double> durations(num_segments);
  for (int k = 0; k < num_segments; ++k) {
    double h = min_duration;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double delta = std::abs(positions(i, k + 1) - positions(i, k));
      h = std::max(h, delta / max_velocity[i]);
      h = std::max(h, std::sqrt(delta / max_acceleration[i]));
    }
    if (!std::isfinite(h)) {
      std::ostringstream s;
      s << "segment " << k << " (waypoints " << knot_waypoint[k] << " to " << knot_waypoint[k + 1]
        << ") would not end in finite time at these limits";
      Fail(kWhere, s.str());
    }
    durations[k] = h;
  }

  SplineSolver spline(static_cast<int>(n), num_knots);
  std::vector<double> times(num_knots);
  std::vector<double> ratios(num_segments);
  // Fixed-point iteration h_k ← h_k · r_k: each segment is stretched or shrunk towards being
  // tight on its own limits. The coupling through the knot velocities makes this approximate
  // and not monotone, so every iterate is rated by the duration it would have after the uniform
  // scaling below (which makes it feasible), and the best one is kept. It stops when the best
  // has not improved by 1e-4 (relative) for kPatience iterations.
  constexpr int kPatience = 10;
  std::vector<double> best_durations = durations;
  double best_total = kInf;
  double stall_reference = kInf;
  int stalled = 0;
  for (int iteration = 0; iteration <= options.max_iterations; ++iteration) {
    CumulativeTimes(durations, &times);
    spline.Solve(times, positions);
    CalcSegmentRatios(positions, spline, inverse_velocity_squared, inverse_acceleration, &ratios);
    const double worst = *std::max_element(ratios.begin(), ratios.end());
    const double shortest = *std::min_element(durations.begin(), durations.end());
    const double lambda = std::max(worst / (1.0 - kLimitMargin), min_duration / shortest);
    const double total = lambda * times.back();
    if (total < best_total) {
      best_total = total;
      best_durations = durations;
    }
    if (best_total < stall_reference * (1.0 - 1e-4)) {
      stall_reference = best_total;
      stalled = 0;
    } else if (++stalled >= kPatience) {
      break;
    }
    for (int k = 0; k < num_segments; ++k) {
      durations[k] = std::max(min_duration, durations[k] * ratios[k]);
    }
  }
  durations = best_durations;
  // Uniform scaling by λ divides every ratio by λ exactly. The first round takes the smallest λ
  // that meets every limit (with the margin) and keeps every segment at least min_duration
  // long (λ < 1 when the iteration left slack everywhere); later rounds only absorb the rounding
  // of the cumulative times.
  for (int round = 0;; ++round) {
    CumulativeTimes(durations, &times);
    spline.Solve(times, positions);
    CalcSegmentRatios(positions, spline, inverse_velocity_squared, inverse_acceleration, &ratios);
    const double worst = *std::max_element(ratios.begin(), ratios.end());
    if (!std::isfinite(worst) || !std::isfinite(times.back())) {
      Fail(kWhere, "the trajectory's duration overflows at these limits");
    }
    if (round > 0 && worst <= 1.0) break;
    UAMP_DEMAND(round < 8, "TimeParameterize: uniform scaling did not meet the limits");
    double lambda = worst / (1.0 - kLimitMargin);
    if (round == 0) {
      const double shortest = *std::min_element(durations.begin(), durations.end());
      lambda = std::max(lambda, min_duration / shortest);
    }
    for (double& h : durations) h *= lambda;
  }
  return make_trajectory(times, spline.velocities());
}

TimingLimits MakeTimingLimits(const Model& model, const VehicleLimits& vehicle) {
  constexpr std::string_view kWhere = "MakeTimingLimits";
  if (!model.finalized()) Fail(kWhere, "the model '" + model.name() + "' is not finalized");
  const std::pair<const char*, double> vehicle_values[] = {
      {"max_speed_m_s", vehicle.max_speed_m_s},
      {"max_acceleration_m_s2", vehicle.max_acceleration_m_s2},
      {"max_angular_speed", vehicle.max_angular_speed},
      {"max_angular_acceleration", vehicle.max_angular_acceleration}};
  for (const auto& [name, value] : vehicle_values) {
    if (!(value > 0.0)) {
      std::ostringstream s;
      s << "vehicle." << name << " must be > 0 (+inf = unlimited), got " << value;
      Fail(kWhere, s.str());
    }
  }
  const int n = model.num_positions();
  TimingLimits limits;
  limits.max_velocity.resize(n);
  limits.max_acceleration.resize(n);
  limits.variable_names = model.PositionNames();
  for (int i = 0; i < n; ++i) {
    const Joint& joint = model.joint(model.position_joint(i));
    const auto base = std::find_if(kVirtualBaseJointNames.begin(), kVirtualBaseJointNames.end(),
                                   [&](const char* name) { return joint.name == name; });
    if (base != kVirtualBaseJointNames.end()) {
      const bool translation = base - kVirtualBaseJointNames.begin() < 3;
      limits.max_velocity[i] = translation ? vehicle.max_speed_m_s : vehicle.max_angular_speed;
      limits.max_acceleration[i] =
          translation ? vehicle.max_acceleration_m_s2 : vehicle.max_angular_acceleration;
      continue;
    }
    const bool prismatic = joint.type == JointType::kPrismatic;
    const double urdf_velocity = joint.limits.velocity;
    limits.max_velocity[i] =
        urdf_velocity > 0.0 ? urdf_velocity
                            : (prismatic ? kDefaultPrismaticVelocity : kDefaultRevoluteVelocity);
    limits.max_acceleration[i] =
        prismatic ? kDefaultPrismaticAcceleration : kDefaultRevoluteAcceleration;
  }
  return limits;
}

}  // namespace uamp::planner
