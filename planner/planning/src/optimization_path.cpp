// Algorithm names, option validation, arc-length resampling and path measures.

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "uamp/planner/optimization.h"

namespace uamp::planner {

const char* OptimizerAlgorithmName(OptimizerAlgorithm algorithm) {
  switch (algorithm) {
    case OptimizerAlgorithm::kNone:
      return "none";
    case OptimizerAlgorithm::kSlsqp:
      return "SLSQP";
    case OptimizerAlgorithm::kAuglag:
      return "AUGLAG";
    case OptimizerAlgorithm::kCcsaq:
      return "CCSAQ";
  }
  return "unknown";
}

std::vector<std::string> OptimizerAlgorithmNames() {
  return {"none", "SLSQP", "AUGLAG", "CCSAQ"};
}

OptimizerAlgorithm ParseOptimizerAlgorithm(const std::string& name) {
  for (OptimizerAlgorithm a : {OptimizerAlgorithm::kNone, OptimizerAlgorithm::kSlsqp,
                               OptimizerAlgorithm::kAuglag, OptimizerAlgorithm::kCcsaq}) {
    if (name == OptimizerAlgorithmName(a)) return a;
  }
  std::ostringstream s;
  s << "unknown optimizer \"" << name << "\" (valid: ";
  const std::vector<std::string> names = OptimizerAlgorithmNames();
  for (std::size_t i = 0; i < names.size(); ++i) s << (i ? ", " : "") << '"' << names[i] << '"';
  s << ")";
  throw std::invalid_argument(s.str());
}

std::vector<std::string> ValidateOptimizationOptions(const OptimizationOptions& o,
                                                     int num_positions) {
  std::vector<std::string> problems;
  auto require = [&](bool ok, const std::string& message) {
    if (!ok) problems.push_back(message);
  };
  auto finite_positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  auto finite_non_negative = [](double v) { return std::isfinite(v) && v >= 0.0; };
  require(o.waypoints >= 2, "waypoints must be at least 2 (got " + std::to_string(o.waypoints) + ")");
  require(finite_non_negative(o.velocity_weight), "velocity_weight must be finite and ≥ 0");
  require(finite_non_negative(o.acceleration_weight), "acceleration_weight must be finite and ≥ 0");
  require(o.velocity_weight + o.acceleration_weight > 0.0,
          "velocity_weight and acceleration_weight must not both be 0");
  if (o.variable_weights.size() != 0) {
    require(o.variable_weights.size() == num_positions,
            "variable_weights must have one value per chain variable (" +
                std::to_string(num_positions) + "), got " +
                std::to_string(o.variable_weights.size()));
    require(o.variable_weights.allFinite() && (o.variable_weights.array() > 0.0).all(),
            "variable_weights must all be finite and > 0");
  }
  require(!o.safety_distance || finite_non_negative(*o.safety_distance),
          "safety_distance must be finite and ≥ 0 m");
  require(finite_non_negative(o.clearance_margin), "clearance_margin must be finite and ≥ 0 m");
  require(finite_positive(o.collision_band), "collision_band must be finite and > 0 m");
  require(o.segment_checks >= 0 && o.segment_checks <= 10, "segment_checks must be in [0, 10]");
  require(o.goal_tolerance_fraction > 0.0 && o.goal_tolerance_fraction <= 1.0,
          "goal_tolerance_fraction must be in (0, 1]");
  require(finite_positive(o.max_chain_error), "max_chain_error must be finite and > 0");
  require(finite_positive(o.chain_tolerance) && o.chain_tolerance < o.max_chain_error,
          "chain_tolerance must be > 0 and below max_chain_error");
  require(!std::isnan(o.max_step) && o.max_step >= 0.0, "max_step must be ≥ 0 (0 = automatic)");
  require(!std::isnan(o.max_step_change) && o.max_step_change >= 0.0,
          "max_step_change must be ≥ 0 (0 = automatic)");
  require(o.max_evaluations >= 1, "max_evaluations must be at least 1");
  require(finite_positive(o.time_limit_s), "time_limit_s must be finite and > 0 s");
  require(finite_positive(o.objective_tolerance), "objective_tolerance must be finite and > 0");
  require(finite_positive(o.check_resolution), "check_resolution must be finite and > 0");
  return problems;
}

namespace {

void CheckPath(const std::vector<Eigen::VectorXd>& path, const Eigen::VectorXd& weights,
               const char* function) {
  if (path.empty()) throw std::invalid_argument(std::string(function) + ": the path is empty");
  const Eigen::Index n = path[0].size();
  for (std::size_t i = 1; i < path.size(); ++i) {
    if (path[i].size() != n) {
      throw std::invalid_argument(std::string(function) + ": point " + std::to_string(i) +
                                  " has " + std::to_string(path[i].size()) +
                                  " values, point 0 has " + std::to_string(n));
    }
  }
  if (weights.size() != 0 && weights.size() != n) {
    throw std::invalid_argument(std::string(function) + ": " + std::to_string(weights.size()) +
                                " weights for points of " + std::to_string(n) + " values");
  }
}

double WeightedNorm(const Eigen::VectorXd& v, const Eigen::VectorXd& weights) {
  return weights.size() == 0 ? v.norm() : v.cwiseProduct(weights).norm();
}

}  // namespace

std::vector<Eigen::VectorXd> ResampleByArcLength(const std::vector<Eigen::VectorXd>& path,
                                                 int num_waypoints,
                                                 const Eigen::VectorXd& weights) {
  CheckPath(path, weights, "ResampleByArcLength");
  if (num_waypoints < 2) {
    throw std::invalid_argument("ResampleByArcLength: need at least 2 waypoints, got " +
                                std::to_string(num_waypoints));
  }
  std::vector<double> s(path.size(), 0.0);  // cumulative arc length at each point
  for (std::size_t i = 1; i < path.size(); ++i) {
    s[i] = s[i - 1] + WeightedNorm(path[i] - path[i - 1], weights);
  }
  const double total = s.back();
  std::vector<Eigen::VectorXd> out(num_waypoints, path.front());
  if (!(total > 0.0)) return out;
  std::size_t segment = 1;
  for (int k = 1; k + 1 < num_waypoints; ++k) {
    const double target = total * k / (num_waypoints - 1);
    while (segment + 1 < path.size() && s[segment] < target) ++segment;
    const double length = s[segment] - s[segment - 1];
    const double u = length > 0.0 ? std::clamp((target - s[segment - 1]) / length, 0.0, 1.0) : 1.0;
    out[k] = path[segment - 1] + u * (path[segment] - path[segment - 1]);
  }
  out.back() = path.back();
  return out;
}

std::vector<Eigen::VectorXd> ResampleKeepingVertices(const std::vector<Eigen::VectorXd>& path,
                                                     int num_waypoints,
                                                     const Eigen::VectorXd& weights) {
  CheckPath(path, weights, "ResampleKeepingVertices");
  if (num_waypoints < 2) {
    throw std::invalid_argument("ResampleKeepingVertices: need at least 2 waypoints, got " +
                                std::to_string(num_waypoints));
  }
  // Drop repeated points: they would take waypoints and add nothing.
  std::vector<Eigen::VectorXd> vertices{path.front()};
  std::vector<double> lengths;
  for (std::size_t i = 1; i < path.size(); ++i) {
    const double length = WeightedNorm(path[i] - vertices.back(), weights);
    if (length > 0.0) {
      vertices.push_back(path[i]);
      lengths.push_back(length);
    }
  }
  const int segments = static_cast<int>(lengths.size());
  if (segments == 0 || segments > num_waypoints - 1) {
    return ResampleByArcLength(path, num_waypoints, weights);
  }
  // Every segment gets at least one step; the others go by length, largest remainder first.
  const double total = std::accumulate(lengths.begin(), lengths.end(), 0.0);
  const int spare = num_waypoints - 1 - segments;
  std::vector<int> steps(segments, 1);
  std::vector<std::pair<double, int>> remainders;
  int given = 0;
  for (int i = 0; i < segments; ++i) {
    const double share = spare * lengths[i] / total;
    const int whole = static_cast<int>(std::floor(share));
    steps[i] += whole;
    given += whole;
    remainders.emplace_back(share - whole, i);
  }
  std::sort(remainders.begin(), remainders.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first > b.first : a.second < b.second;
  });
  for (int k = 0; k < spare - given; ++k) ++steps[remainders[k].second];
  std::vector<Eigen::VectorXd> out;
  out.reserve(num_waypoints);
  out.push_back(vertices.front());
  for (int i = 0; i < segments; ++i) {
    for (int k = 1; k <= steps[i]; ++k) {
      out.push_back(vertices[i] + (static_cast<double>(k) / steps[i]) * (vertices[i + 1] - vertices[i]));
    }
    out.back() = vertices[i + 1];
  }
  return out;
}

double PathLength(const std::vector<Eigen::VectorXd>& path, const Eigen::VectorXd& weights) {
  CheckPath(path, weights, "PathLength");
  double length = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) {
    length += WeightedNorm(path[i] - path[i - 1], weights);
  }
  return length;
}

double PathSmoothness(const std::vector<Eigen::VectorXd>& path, const Eigen::VectorXd& weights) {
  CheckPath(path, weights, "PathSmoothness");
  double sum = 0.0;
  for (std::size_t i = 1; i + 1 < path.size(); ++i) {
    const double a = WeightedNorm(path[i + 1] - 2.0 * path[i] + path[i - 1], weights);
    sum += a * a;
  }
  return sum;
}

}  // namespace uamp::planner
