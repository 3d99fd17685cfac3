#include "uamp/control/allocation.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "active_set_qp.h"
#include "uamp/model/demand.h"

namespace uamp::control {

using Vector12d = Eigen::Matrix<double, 12, 1>;
using Matrix12x6 = Eigen::Matrix<double, 12, 6>;
using Matrix6x12 = Eigen::Matrix<double, 6, 12>;

namespace {

// Constraint categories of the downwash-aware program, in priority order. Each has one elastic
// slack (the maximum violation of its rows) with an exact-penalty weight.
constexpr int kThrustCategory = 0;
constexpr int kGimbalCategory = 1;
constexpr int kDownwashCategory = 2;
constexpr int kNumCategories = 3;
constexpr std::array<double, kNumCategories> kPenalty = {1e4, 1e3, 1e2};
constexpr double kSlackCurvature = 1.0;

constexpr int kMaxConesPerGenerator = 5;  // 3 downwash + 2 twist limits.
constexpr int kDownwashVariables = 6 + kNumCategories;
constexpr int kDownwashMaxRows = kNumGenerators * (2 + kMaxConesPerGenerator + 2) + kNumCategories;

constexpr double kTinyThrust = 1e-9;         // [N] below this a generator's direction is undefined.
constexpr double kExactTolerance = 1e-9;     // Relative wrench error counted as exact.
constexpr double kFeasibleTolerance = 1e-8;  // [N] violation counted as satisfied.

double RelativeWrenchError(const Vector6d& achieved, const Vector6d& requested) {
  return (achieved - requested).norm() / std::max(requested.norm(), 1.0);
}

// Distance from f to the outside of the cone {angle(f, e) < h} (0 when outside).
double ConeViolation(const Eigen::Vector3d& f, const Eigen::Vector3d& e, double cos_h,
                     double sin_h) {
  const double rho = f.norm();
  if (rho < 1e-300) return 0.0;
  const double c = e.dot(f) / rho;
  if (c <= cos_h) return 0.0;
  const double s = std::sqrt(std::max(0.0, 1.0 - c * c));
  if (cos_h * c + sin_h * s <= 0.0) return rho;  // h − φ ≥ 90°: the nearest feasible point is 0.
  return rho * (sin_h * c - cos_h * s);
}

// Angular distance from angle a to the interval [lo, hi] (0 inside), over a's 2π-equivalents.
double AngleOutside(double a, double lo, double hi) {
  double best = std::numeric_limits<double>::infinity();
  for (int k = -1; k <= 1; ++k) {
    const double c = a + 2.0 * M_PI * k;
    if (c >= lo && c <= hi) return 0.0;
    best = std::min({best, std::abs(c - lo), std::abs(c - hi)});
  }
  return best;
}

// Distance from f to the wedge of directions with tilt angle in [lo, hi].
double WedgeViolation(const Eigen::Vector3d& f, const AngleLimits& tilt) {
  if (tilt.unbounded()) return 0.0;
  const double rho_yz = std::hypot(f.y(), f.z());
  if (rho_yz < 1e-300) return 0.0;
  const double outside = AngleOutside(std::atan2(-f.y(), f.z()), tilt.lower, tilt.upper);
  return rho_yz * std::sin(std::min(outside, 0.5 * M_PI));
}

// α = atan2(−f_y, f_z) moved by 2πk next to `reference`, then into the limits: by another turn
// when `allow_wrap` (the gimbal may swing round to the other side of its stop), else clamped.
double UnwrapTilt(double alpha, double reference, const AngleLimits& tilt, bool allow_wrap) {
  alpha += 2.0 * M_PI * std::round((reference - alpha) / (2.0 * M_PI));
  if (allow_wrap) {
    if (alpha > tilt.upper && alpha - 2.0 * M_PI >= tilt.lower) alpha -= 2.0 * M_PI;
    if (alpha < tilt.lower && alpha + 2.0 * M_PI <= tilt.upper) alpha += 2.0 * M_PI;
  }
  return std::clamp(alpha, tilt.lower, tilt.upper);
}

// Gimbal angles and thrust reproducing f (arm frame) as closely as the limits allow. Where the
// direction is undefined (T ≈ 0, or α at β = ±90°) the reference angles are kept.
GeneratorCommand CommandFromForce(const Eigen::Vector3d& f, const Generator& g,
                                  const GeneratorCommand& reference, bool allow_wrap = true) {
  GeneratorCommand c = reference;
  const double T = f.norm();
  c.thrust = std::clamp(T, g.min_thrust, g.max_thrust);
  if (T < kTinyThrust) return c;
  const double rho_yz = std::hypot(f.y(), f.z());
  c.beta = std::clamp(std::atan2(f.x(), rho_yz), g.twist.lower, g.twist.upper);
  if (rho_yz > 1e-12 * T) {
    c.alpha = UnwrapTilt(std::atan2(-f.y(), f.z()), reference.alpha, g.tilt, allow_wrap);
  } else {
    c.alpha = std::clamp(reference.alpha, g.tilt.lower, g.tilt.upper);
  }
  return c;
}

Eigen::Vector3d ForceFromCommand(const GeneratorCommand& c) {
  return c.thrust * ThrustDirection(c.alpha, c.beta);
}

// ∂f/∂(T, α, β) in the arm frame.
Eigen::Matrix3d ForceJacobian(const GeneratorCommand& c) {
  const double sa = std::sin(c.alpha), ca = std::cos(c.alpha);
  const double sb = std::sin(c.beta), cb = std::cos(c.beta);
  Eigen::Matrix3d J;
  J.col(0) << sb, -sa * cb, ca * cb;
  J.col(1) << 0.0, -c.thrust * ca * cb, -c.thrust * sa * cb;
  J.col(2) << c.thrust * cb, c.thrust * sa * sb, -c.thrust * ca * sb;
  return J;
}

}  // namespace

const char* AllocationMethodName(AllocationMethod method) {
  switch (method) {
    case AllocationMethod::kPseudoInverse:
      return "pseudo_inverse";
    case AllocationMethod::kNullspace:
      return "nullspace";
    case AllocationMethod::kDownwashAware:
      return "downwash_aware";
  }
  return "unknown";
}

const char* AllocationStatusName(AllocationStatus status) {
  switch (status) {
    case AllocationStatus::kExact:
      return "exact";
    case AllocationStatus::kDownwashViolated:
      return "downwash_violated";
    case AllocationStatus::kRateExceeded:
      return "rate_exceeded";
    case AllocationStatus::kSaturated:
      return "saturated";
  }
  return "unknown";
}

// ----------------------------------------------------------------------------------------------
// Workspace.

struct SqpPoint {
  Eigen::Matrix<double, 6, 1> z = Eigen::Matrix<double, 6, 1>::Zero();
  Vector12d F = Vector12d::Zero();
  double objective = 0.0;
  std::array<double, kNumCategories> violation{};
  double merit = 0.0;
  bool converged = false;  // The SQP stopped on a negligible model decrease or step.
};

struct AllocationWorkspace::Impl {
  bool has_previous = false;
  Vector12d F_previous = Vector12d::Zero();  // Previous solution, arm frames.
  GeneratorCommands actuators{};             // Previous commands.
  detail::ActiveSetQp<kDownwashVariables, kDownwashMaxRows> downwash_qp;
  detail::ActiveSetQp<12, 24> nullspace_qp;
  // Exit direction forced for one cone in the first SQP iteration (alternative starts).
  int hint_generator = -1;
  int hint_cone = -1;
  Eigen::Vector3d hint_direction = Eigen::Vector3d::Zero();
  SqpPoint candidate;
  SqpPoint best;
  SqpPoint warm;
  SqpPoint trial;
  unsigned explore_counter = 0;
};

AllocationWorkspace::AllocationWorkspace() : impl_(std::make_unique<Impl>()) {}
AllocationWorkspace::~AllocationWorkspace() = default;
AllocationWorkspace::AllocationWorkspace(AllocationWorkspace&&) noexcept = default;
AllocationWorkspace& AllocationWorkspace::operator=(AllocationWorkspace&&) noexcept = default;

// ----------------------------------------------------------------------------------------------
// Construction.

ControlAllocator::ControlAllocator(const PlatformModel& platform, const AllocationOptions& options)
    : platform_(platform), options_(options) {
  const AllocationOptions& o = options_;
  if (!(o.downwash_margin >= 0.0 && o.smoothing_time_s >= 0.0 && o.thrust_regularisation > 0.0 && o.thrust_smoothing > 0.0 &&
        o.switch_margin >= 0.0 && o.max_sqp_iterations >= 1 && o.max_alternative_starts >= 0 &&
        (o.wrench_weights.array() > 0.0).all() && o.preference_weight >= 0.0 &&
        o.gauss_newton_iterations >= 1)) {
    throw std::invalid_argument(
        "allocation options: margins and weights must be non-negative, the thrust "
        "regularisation, smoothing and wrench weights positive, iteration counts at least 1");
  }
  A_ = platform_.AllocationMatrix();
  Eigen::JacobiSVD<Matrix6x12> svd(A_, Eigen::ComputeFullV);
  const auto& sigma = svd.singularValues();
  if (!(sigma[5] > 1e-9 * sigma[0])) {
    throw std::invalid_argument(
        "the generators' forces do not span every body wrench (allocation matrix rank < 6)");
  }
  N_ = svd.matrixV().rightCols<6>();
  A_pinv_ = A_.transpose() * (A_ * A_.transpose()).inverse();

  const double r = platform_.quadcopter().downwash_radius;
  for (int i = 0; i < kNumGenerators; ++i) {
    const Generator& gi = platform_.generator(i);
    std::vector<Cone>& cones = cones_[i];
    if (gi.twist.upper < 0.5 * M_PI - 1e-12) {
      cones.push_back({Eigen::Vector3d::UnitX(), 0.5 * M_PI - gi.twist.upper,
                       0.5 * M_PI - gi.twist.upper, 1.0, 0.0, kGimbalCategory, -1});
    }
    if (gi.twist.lower > -0.5 * M_PI + 1e-12) {
      cones.push_back({-Eigen::Vector3d::UnitX(), 0.5 * M_PI + gi.twist.lower,
                       0.5 * M_PI + gi.twist.lower, 1.0, 0.0, kGimbalCategory, -1});
    }
    for (int j = 0; j < kNumGenerators; ++j) {
      if (j == i) continue;
      const Eigen::Vector3d d = gi.p_BG - platform_.generator(j).p_BG;
      const double distance = d.norm();
      if (!(r < distance)) {
        throw std::invalid_argument("the downwash radius " + std::to_string(r) +
                                    " m is not smaller than the distance between " + gi.name +
                                    " and " + platform_.generator(j).name);
      }
      const double h = std::asin(r / distance);
      downwash_half_angle_[i][j] = h;
      if (h + o.downwash_margin >= 0.5 * M_PI - 1e-6) {
        throw std::invalid_argument("downwash cone plus margin reaches 90°: reduce the margin");
      }
      if (r > 0.0) {
        cones.push_back({gi.R_BA.transpose() * d / distance, h + o.downwash_margin, h, 1.0, 0.0,
                         kDownwashCategory, j});
      }
    }
    for (Cone& cone : cones) {
      cone.cos_half_angle = std::cos(cone.half_angle);
      cone.sin_half_angle = std::sin(cone.half_angle);
    }
  }
}

AllocationWorkspace ControlAllocator::MakeWorkspace() const { return AllocationWorkspace(); }

void ControlAllocator::Reset(AllocationWorkspace* workspace) const {
  workspace->impl().has_previous = false;
}

void ControlAllocator::SetActuatorState(const GeneratorCommands& measured,
                                        AllocationWorkspace* workspace) const {
  AllocationWorkspace::Impl& ws = workspace->impl();
  for (int i = 0; i < kNumGenerators; ++i) {
    const Generator& g = platform_.generator(i);
    GeneratorCommand c = measured[i];
    c.thrust = std::clamp(c.thrust, g.min_thrust, g.max_thrust);
    c.alpha = std::clamp(c.alpha, g.tilt.lower, g.tilt.upper);
    c.beta = std::clamp(c.beta, g.twist.lower, g.twist.upper);
    ws.actuators[i] = c;
    ws.F_previous.segment<3>(3 * i) = ForceFromCommand(c);
  }
  ws.has_previous = true;
}

double ControlAllocator::DownwashHalfAngle(int i, int j) const {
  UAMP_DEMAND(i >= 0 && i < kNumGenerators && j >= 0 && j < kNumGenerators && i != j,
              "generator index out of range");
  return downwash_half_angle_[i][j];
}

// ----------------------------------------------------------------------------------------------
// Downwash-aware: sequential QP in the nullspace coordinates z, F(z) = F0 + N z.

namespace {

class DownwashSolver {
 public:
  DownwashSolver(const ControlAllocator& allocator, AllocationWorkspace::Impl& ws,
                 const Vector12d& F0)
      : allocator_(allocator),
        platform_(allocator.platform()),
        options_(allocator.options()),
        ws_(ws),
        F0_(F0) {}

  /// Adds (κ/2)‖z − z_previous‖² to the objective: the internal forces (the nullspace part of F)
  /// move from the previous solution only as far as the thrust saving pays for (κ [1/N]).
  void SetProximal(double weight, const Eigen::Matrix<double, 6, 1>& z_previous) {
    proximal_weight_ = weight;
    z_previous_ = z_previous;
  }

  void Evaluate(const Eigen::Matrix<double, 6, 1>& z, SqpPoint* p) const {
    p->z = z;
    p->F.noalias() = allocator_.nullspace() * z;
    p->F += F0_;
    const double eps2 = options_.thrust_smoothing * options_.thrust_smoothing;
    double objective = 0.5 * options_.thrust_regularisation * p->F.squaredNorm();
    if (proximal_weight_ > 0.0) objective += 0.5 * proximal_weight_ * (z - z_previous_).squaredNorm();
    p->violation.fill(0.0);
    for (int i = 0; i < kNumGenerators; ++i) {
      const Generator& g = platform_.generator(i);
      const Eigen::Vector3d f = p->F.segment<3>(3 * i);
      const double rho = f.norm();
      objective += std::sqrt(rho * rho + eps2);
      double& thrust = p->violation[kThrustCategory];
      thrust = std::max(thrust, rho - g.max_thrust);
      if (g.min_thrust > 0.0) thrust = std::max(thrust, g.min_thrust - rho);
      p->violation[kGimbalCategory] =
          std::max(p->violation[kGimbalCategory], WedgeViolation(f, g.tilt));
      for (const ControlAllocator::Cone& cone : allocator_.cones(i)) {
        double& v = p->violation[cone.category];
        v = std::max(v, ConeViolation(f, cone.axis_A, cone.cos_half_angle, cone.sin_half_angle));
      }
    }
    p->objective = objective;
    p->merit = objective;
    for (int c = 0; c < kNumCategories; ++c) p->merit += kPenalty[c] * p->violation[c];
  }

  // Runs SQP iterations from *p (already evaluated); returns the number of iterations.
  int Solve(SqpPoint* p) {
    int iterations = 0;
    thrust_multiplier_.fill(0.0);
    p->converged = false;
    for (; iterations < options_.max_sqp_iterations; ++iterations) {
      BuildQp(*p, /*use_hint=*/iterations == 0);
      const double decrease = SolveQp();
      if (!(decrease < -1e-12 * (1.0 + std::abs(p->merit)))) {
        p->converged = true;
        break;
      }
      bool accepted = false;
      Evaluate(p->z + step_, &ws_.trial);
      if (ws_.trial.merit <= p->merit + 1e-4 * decrease) {
        accepted = true;
      } else if (ws_.trial.violation[kThrustCategory] > p->violation[kThrustCategory]) {
        // Second-order correction: the tangent planes of the thrust balls let the step leave
        // them by ~|step|²/2T; shift those rows by the measured excess and solve again.
        const Eigen::Matrix<double, 6, 1> first_step = step_;
        const Matrix12x6& N = allocator_.nullspace();
        for (int i = 0; i < kNumGenerators; ++i) {
          const Eigen::Vector3d f = p->F.segment<3>(3 * i);
          const double rho = f.norm();
          if (rho <= kTinyThrust) continue;
          const double linear = rho + f.dot(N.middleRows<3>(3 * i) * first_step) / rho;
          const double excess = ws_.trial.F.segment<3>(3 * i).norm() - linear;
          if (excess > 0.0) ws_.downwash_qp.d[thrust_row_[i]] += excess;
        }
        SolveQp();
        Evaluate(p->z + step_, &ws_.trial);
        if (ws_.trial.merit <= p->merit + 1e-4 * decrease) {
          accepted = true;
        } else {
          step_ = first_step;
        }
      }
      // Armijo backtracking on the exact-penalty merit.
      double s = 0.5;
      for (int k = 0; k < 16 && !accepted; ++k, s *= 0.5) {
        Evaluate(p->z + s * step_, &ws_.trial);
        accepted = ws_.trial.merit <= p->merit + 1e-4 * s * decrease;
      }
      if (!accepted) {
        // No progress possible at round-off level is convergence too.
        p->converged = decrease > -1e-9 * (1.0 + std::abs(p->merit));
        break;
      }
      const double moved = (ws_.trial.z - p->z).lpNorm<Eigen::Infinity>();
      *p = ws_.trial;
      if (moved < 1e-11) {
        p->converged = true;
        break;
      }
    }
    return iterations;
  }

 private:
  // Linearises the program at p into the QP (step δz, slacks t).
  void BuildQp(const SqpPoint& p, bool use_hint) {
    auto& qp = ws_.downwash_qp;
    const Matrix12x6& N = allocator_.nullspace();
    int rows = kNumCategories;
    for (int i = 0; i < kNumGenerators; ++i) {
      const Generator& g = platform_.generator(i);
      rows += 1 + (g.min_thrust > 0.0 ? 1 : 0) + static_cast<int>(allocator_.cones(i).size());
      if (!g.tilt.unbounded()) rows += g.tilt.upper - g.tilt.lower <= M_PI ? 2 : 1;
    }
    qp.Resize(rows);
    const double w = options_.thrust_regularisation;
    const double eps2 = options_.thrust_smoothing * options_.thrust_smoothing;
    int row = 0;
    const auto add_row = [&](const Eigen::Matrix<double, 1, 6>& a, int category, double rhs) {
      qp.C.row(row).head<6>() = a;
      qp.C(row, 6 + category) = 1.0;
      qp.d[row] = rhs;
      row_category_[row] = category;
      ++row;
    };
    qp.H.topLeftCorner<6, 6>() = (w + proximal_weight_) * Eigen::Matrix<double, 6, 6>::Identity();
    Eigen::Matrix<double, 6, 1> gradient = w * (N.transpose() * p.F);
    if (proximal_weight_ > 0.0) gradient += proximal_weight_ * (p.z - z_previous_);
    for (int i = 0; i < kNumGenerators; ++i) {
      const Generator& g = platform_.generator(i);
      const Eigen::Vector3d f = p.F.segment<3>(3 * i);
      const Eigen::Matrix<double, 3, 6> Ni = N.middleRows<3>(3 * i);
      const double rho = f.norm();
      const double phi = std::sqrt(rho * rho + eps2);
      const Eigen::Matrix3d Hf = (Eigen::Matrix3d::Identity() - f * f.transpose() / (phi * phi)) / phi;
      // Lagrangian curvature of the convex row ‖f_i‖ ≤ T_max (multiplier of the previous QP):
      // without it, steps along the tangent plane leave the ball and the line search crawls.
      const Eigen::Matrix3d Hl =
          rho > kTinyThrust
              ? Eigen::Matrix3d(thrust_multiplier_[i] / rho *
                                (Eigen::Matrix3d::Identity() - f * f.transpose() / (rho * rho)))
              : Eigen::Matrix3d::Zero();
      qp.H.topLeftCorner<6, 6>().noalias() += Ni.transpose() * (Hf + Hl) * Ni;
      gradient.noalias() += Ni.transpose() * (f / phi);
      const Eigen::Vector3d u = rho > kTinyThrust ? Eigen::Vector3d(f / rho)
                                                  : Eigen::Vector3d::UnitZ();
      thrust_row_[i] = row;
      add_row(-u.transpose() * Ni, kThrustCategory, rho - g.max_thrust);
      if (g.min_thrust > 0.0) add_row(u.transpose() * Ni, kThrustCategory, g.min_thrust - rho);
      const auto& cones = allocator_.cones(i);
      for (int c = 0; c < static_cast<int>(cones.size()); ++c) {
        const ControlAllocator::Cone& cone = cones[c];
        const Eigen::Vector3d& e = cone.axis_A;
        // Tangent plane through the boundary ray nearest to f: n = cos h · w − sin h · e with w
        // the unit component of f perpendicular to the axis; n·f ≥ 0 keeps f outside the cone.
        Eigen::Vector3d perpendicular = f - e.dot(f) * e;
        if (use_hint && ws_.hint_generator == i && ws_.hint_cone == c) {
          perpendicular = ws_.hint_direction;
        } else if (perpendicular.norm() <= 1e-9 * std::max(rho, 1e-9)) {
          perpendicular = Eigen::Vector3d::UnitZ() - e.z() * e;
          if (perpendicular.norm() < 1e-6) perpendicular = Eigen::Vector3d::UnitY() - e.y() * e;
        }
        perpendicular.normalize();
        const Eigen::Vector3d n = cone.cos_half_angle * perpendicular - cone.sin_half_angle * e;
        add_row(n.transpose() * Ni, cone.category, -n.dot(f));
      }
      if (!g.tilt.unbounded()) {
        // The feasible tilt wedge is bounded by the half-planes at α = lower and α = upper.
        const Eigen::Vector3d n_lower(0.0, -std::cos(g.tilt.lower), -std::sin(g.tilt.lower));
        const Eigen::Vector3d n_upper(0.0, std::cos(g.tilt.upper), std::sin(g.tilt.upper));
        if (g.tilt.upper - g.tilt.lower <= M_PI) {
          add_row(n_lower.transpose() * Ni, kGimbalCategory, -n_lower.dot(f));
          add_row(n_upper.transpose() * Ni, kGimbalCategory, -n_upper.dot(f));
        } else {
          // Wider than π: the union of the two half-spaces; keep the one f is deeper in.
          const Eigen::Vector3d& n = n_lower.dot(f) >= n_upper.dot(f) ? n_lower : n_upper;
          add_row(n.transpose() * Ni, kGimbalCategory, -n.dot(f));
        }
      }
    }
    for (int c = 0; c < kNumCategories; ++c) {
      qp.C(row, 6 + c) = 1.0;
      qp.d[row] = 0.0;
      ++row;
      qp.H(6 + c, 6 + c) = kSlackCurvature;
      qp.g[6 + c] = kPenalty[c];
    }
    UAMP_DEMAND(row == rows, "row count mismatch");
    qp.g.head<6>() = gradient;
    num_rows_ = rows;
  }

  // Solves the QP from δz = 0 with the smallest feasible slacks; stores the step in step_ and
  // returns the model decrease (≤ 0).
  double SolveQp() {
    auto& qp = ws_.downwash_qp;
    const Matrix12x6& N = allocator_.nullspace();
    x_.setZero();
    for (int r = 0; r < num_rows_ - kNumCategories; ++r) {
      const int c = row_category_[r];
      x_[6 + c] = std::max(x_[6 + c], qp.d[r]);
    }
    x0_ = x_;
    // Slacks that start at zero start on their bound: put those rows in the working set.
    int initial[kNumCategories];
    int num_initial = 0;
    for (int c = 0; c < kNumCategories; ++c) {
      if (x_[6 + c] == 0.0) initial[num_initial++] = num_rows_ - kNumCategories + c;
    }
    qp.Solve(&x_, 8 * kDownwashVariables + 4 * num_rows_, initial, num_initial);
    for (int i = 0; i < kNumGenerators; ++i) {
      thrust_multiplier_[i] = std::min(qp.multipliers()[thrust_row_[i]], kPenalty[kGimbalCategory]);
    }
    // Limit the change of any generator's force to half its range (a trust region): scaling the
    // step towards the (feasible) start keeps it feasible.
    double largest = 0.0;
    for (int i = 0; i < kNumGenerators; ++i) {
      largest = std::max(largest, (N.middleRows<3>(3 * i) * x_.head<6>()).norm() /
                                      platform_.generator(i).max_thrust);
    }
    if (largest > 0.5) x_ = x0_ + (0.5 / largest) * (x_ - x0_);
    step_ = x_.head<6>();
    const auto model = [&](const auto& x) {
      return qp.g.dot(x) + 0.5 * x.dot(qp.H * x);
    };
    return model(x_) - model(x0_);
  }

  const ControlAllocator& allocator_;
  const PlatformModel& platform_;
  const AllocationOptions& options_;
  AllocationWorkspace::Impl& ws_;
  const Vector12d& F0_;
  double proximal_weight_ = 0.0;
  Eigen::Matrix<double, 6, 1> z_previous_ = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Matrix<double, kDownwashVariables, 1> x_;
  Eigen::Matrix<double, kDownwashVariables, 1> x0_;
  Eigen::Matrix<double, 6, 1> step_ = Eigen::Matrix<double, 6, 1>::Zero();
  std::array<double, kNumGenerators> thrust_multiplier_{};
  std::array<int, kNumGenerators> thrust_row_{};
  std::array<int, kDownwashMaxRows> row_category_{};
  int num_rows_ = 0;
};

bool Feasible(const SqpPoint& p) {
  return p.violation[kThrustCategory] <= kFeasibleTolerance &&
         p.violation[kGimbalCategory] <= kFeasibleTolerance;
}

// Lexicographic on (hard-limit feasibility, merit).
bool Better(const SqpPoint& a, const SqpPoint& b) {
  if (Feasible(a) != Feasible(b)) return Feasible(a);
  return a.merit < b.merit;
}


// True when a reverse-convex constraint (downwash or twist cone, a tilt range wider than π, a
// positive minimum thrust) is active or violated at p, or a generator is off (f_i = 0 touches all
// of them). When none is, a converged point is a KKT point of the convex program without them,
// hence its global minimum, and feasible for the full program: no other start can do better.
bool HasActiveNonconvex(const ControlAllocator& allocator, const SqpPoint& p) {
  constexpr double kAngle = 1e-5;
  for (int i = 0; i < kNumGenerators; ++i) {
    const Generator& g = allocator.platform().generator(i);
    const Eigen::Vector3d f = p.F.segment<3>(3 * i);
    const double rho = f.norm();
    if (rho < 1e-6) return true;
    if (g.min_thrust > 0.0 && rho < g.min_thrust + 1e-6) return true;
    for (const ControlAllocator::Cone& cone : allocator.cones(i)) {
      if (cone.axis_A.dot(f) / rho >= cone.cos_half_angle - kAngle * cone.sin_half_angle) {
        return true;
      }
    }
    if (!g.tilt.unbounded() && g.tilt.upper - g.tilt.lower > M_PI) {
      const double alpha = std::atan2(-f.y(), f.z());
      for (int k = -1; k <= 1; ++k) {
        const double a = alpha + 2.0 * M_PI * k;
        if (std::abs(a - g.tilt.lower) < kAngle || std::abs(a - g.tilt.upper) < kAngle) return true;
      }
    }
  }
  return false;
}

// Solves the downwash-aware program for the wrench u. Starts: the previous solution projected onto
// the new wrench (warm), the pseudo-inverse, and "alternative" starts that pass an active downwash
// cone on another side. A full search runs every start; a warm search (closed loop) runs the warm
// start and one of the others in turn per call. Result in ws.best.
int SolveDownwash(const ControlAllocator& allocator, const Vector6d& u, AllocationWorkspace::Impl& ws,
                  bool full_search, double proximal_weight = 0.0) {
  const Vector12d F0 = allocator.pseudo_inverse() * u;
  DownwashSolver solver(allocator, ws, F0);
  int iterations = 0;
  ws.hint_generator = -1;
  const bool have_warm = ws.has_previous;
  if (have_warm) {
    const Eigen::Matrix<double, 6, 1> z_previous = allocator.nullspace().transpose() * (ws.F_previous - F0);
    solver.SetProximal(proximal_weight, z_previous);
    solver.Evaluate(z_previous, &ws.warm);
    iterations += solver.Solve(&ws.warm);
    ws.best = ws.warm;
  } else {
    solver.Evaluate(Eigen::Matrix<double, 6, 1>::Zero(), &ws.best);
    iterations += solver.Solve(&ws.best);
  }
  if (Feasible(ws.best) && ws.best.converged && !HasActiveNonconvex(allocator, ws.best)) {
    return iterations;
  }

  // Alternative starts around the active downwash cones of the current best, most loaded first.
  struct Active {
    int generator;
    int cone;
    double thrust;
    Eigen::Vector3d perpendicular;
  };
  std::array<Active, kNumGenerators * kMaxConesPerGenerator> active{};
  int num_active = 0;
  const SqpPoint reference = ws.best;
  for (int i = 0; i < kNumGenerators; ++i) {
    const Eigen::Vector3d f = reference.F.segment<3>(3 * i);
    const double rho = f.norm();
    if (rho < 0.02 * allocator.platform().generator(i).max_thrust) continue;
    const auto& cones = allocator.cones(i);
    for (int c = 0; c < static_cast<int>(cones.size()); ++c) {
      if (cones[c].category != kDownwashCategory) continue;
      const Eigen::Vector3d& e = cones[c].axis_A;
      const double angle = std::acos(std::clamp(e.dot(f) / rho, -1.0, 1.0));
      if (angle > cones[c].half_angle + 1e-3) continue;
      Eigen::Vector3d perpendicular = f - e.dot(f) * e;
      if (perpendicular.norm() < 1e-9 * rho) continue;
      active[num_active++] = {i, c, rho, perpendicular.normalized()};
    }
  }
  std::sort(active.begin(), active.begin() + num_active,
            [](const Active& a, const Active& b) { return a.thrust > b.thrust; });
  // Start 0: the pseudo-inverse (when the warm start was used); then each active cone passed on
  // the opposite side, then a quarter turn either way.
  const int num_alternatives =
      std::min(allocator.options().max_alternative_starts, 3 * num_active);
  const int num_starts = (have_warm ? 1 : 0) + num_alternatives;
  const auto run_start = [&](int start) {
    if (have_warm && start == 0) {
      solver.Evaluate(Eigen::Matrix<double, 6, 1>::Zero(), &ws.candidate);
    } else {
      const int k = start - (have_warm ? 1 : 0);
      const Active& a = active[k % num_active];
      const int turn = k / num_active;
      const Eigen::Vector3d& e = allocator.cones(a.generator)[a.cone].axis_A;
      const Eigen::Vector3d q = e.cross(a.perpendicular);
      ws.hint_generator = a.generator;
      ws.hint_cone = a.cone;
      ws.hint_direction = turn == 0 ? Eigen::Vector3d(-a.perpendicular)
                          : turn == 1 ? q
                                      : Eigen::Vector3d(-q);
      solver.Evaluate(reference.z, &ws.candidate);
    }
    iterations += solver.Solve(&ws.candidate);
    ws.hint_generator = -1;
    if (Better(ws.candidate, ws.best)) ws.best = ws.candidate;
  };
  if (num_starts > 0) {
    if (full_search || !have_warm) {
      for (int start = 0; start < num_starts; ++start) run_start(start);
    } else {
      run_start(static_cast<int>(ws.explore_counter++ % static_cast<unsigned>(num_starts)));
    }
  }
  // Hysteresis: stay with the warm-started branch unless another is clearly cheaper.
  if (have_warm && Feasible(ws.warm) == Feasible(ws.best) &&
      ws.warm.violation[kDownwashCategory] <= ws.best.violation[kDownwashCategory] + 1e-9 &&
      ws.warm.merit <= ws.best.merit + allocator.options().switch_margin) {
    ws.best = ws.warm;
  }
  return iterations;
}

}  // namespace

// ----------------------------------------------------------------------------------------------
// Allocate.

void ControlAllocator::Allocate(const Vector6d& u_B, double dt, AllocationWorkspace* workspace,
                                AllocationResult* result) const {
  UAMP_DEMAND(u_B.allFinite(), "the wrench to allocate must be finite");
  UAMP_DEMAND(dt > 0.0 && std::isfinite(dt), "the allocation period must be positive");
  AllocationWorkspace::Impl& ws = workspace->impl();
  result->wrench_requested = u_B;
  result->force_scale = 1.0;
  result->torque_scale = 1.0;
  result->iterations = 0;
  result->rate_excess = 0.0;

  GeneratorCommands previous = ws.actuators;
  if (!ws.has_previous) {
    for (auto& c : previous) c = GeneratorCommand{};
  }
  const Vector12d F0 = A_pinv_ * u_B;
  Vector12d F = F0;
  bool scaled = false;

  switch (options_.method) {
    case AllocationMethod::kPseudoInverse:
      break;

    case AllocationMethod::kDownwashAware: {
      result->iterations += SolveDownwash(*this, u_B, ws, !ws.has_previous,
                                          options_.smoothing_time_s / dt);
      if (!Feasible(ws.best)) {
        // Not reachable within the thrust and gimbal limits: keep the force and scale the torque;
        // if even the pure force is out of reach, scale the force (bisection on the scale).
        scaled = true;
        Vector6d u_try = u_B;
        u_try.tail<3>().setZero();
        const Vector12d F_start = ws.F_previous;
        const bool had_previous = ws.has_previous;
        result->iterations += SolveDownwash(*this, u_try, ws, false);
        const bool scale_torque = Feasible(ws.best);
        double low = 0.0;
        double high = 1.0;
        SqpPoint feasible = ws.best;
        if (!scale_torque) {
          result->torque_scale = 0.0;
          feasible.F.setZero();
        }
        ws.has_previous = true;
        for (int k = 0; k < 12; ++k) {
          const double s = 0.5 * (low + high);
          u_try = u_B;
          if (scale_torque) {
            u_try.tail<3>() *= s;
          } else {
            u_try.head<3>() *= s;
            u_try.tail<3>().setZero();
          }
          ws.F_previous = feasible.F;
          result->iterations += SolveDownwash(*this, u_try, ws, false);
          if (Feasible(ws.best)) {
            low = s;
            feasible = ws.best;
          } else {
            high = s;
          }
        }
        (scale_torque ? result->torque_scale : result->force_scale) = low;
        ws.best = feasible;
        ws.F_previous = F_start;
        ws.has_previous = had_previous;
      }
      F = ws.best.F;
      break;
    }

    case AllocationMethod::kNullspace: {
      GeneratorCommands x_p = previous;
      GeneratorCommands preferred;
      for (int i = 0; i < kNumGenerators; ++i) {
        preferred[i] = CommandFromForce(F0.segment<3>(3 * i), platform_.generator(i), x_p[i]);
      }
      if (!ws.has_previous) x_p = preferred;
      // Actuator vector x = (T_i, α_i, β_i); box of admissible changes for this period. The QP
      // works on changes scaled by the rate step (y = δ / (rate · dt)) for conditioning.
      Eigen::Matrix<double, 12, 1> lower, upper, scale, x_prev, x_pref;
      for (int i = 0; i < kNumGenerators; ++i) {
        const Generator& g = platform_.generator(i);
        const double values[3] = {x_p[i].thrust, x_p[i].alpha, x_p[i].beta};
        const double prefs[3] = {preferred[i].thrust, preferred[i].alpha, preferred[i].beta};
        const double rates[3] = {g.thrust_rate, g.tilt.rate, g.twist.rate};
        const double lo[3] = {g.min_thrust, g.tilt.lower, g.twist.lower};
        const double hi[3] = {g.max_thrust, g.tilt.upper, g.twist.upper};
        for (int k = 0; k < 3; ++k) {
          const int j = 3 * i + k;
          const double step = rates[k] * dt;
          lower[j] = std::min(0.0, std::max(lo[k] - values[k], -step)) / step;
          upper[j] = std::max(0.0, std::min(hi[k] - values[k], step)) / step;
          scale[j] = step;
          x_prev[j] = values[k];
          x_pref[j] = prefs[k];
        }
      }
      constexpr double kChangeWeight = 1e-2;  // Per (rate step)² of change.
      auto& qp = ws.nullspace_qp;
      Eigen::Matrix<double, 12, 1> y = Eigen::Matrix<double, 12, 1>::Zero();
      GeneratorCommands x = x_p;
      for (int it = 0; it < options_.gauss_newton_iterations; ++it) {
        ++result->iterations;
        Matrix6x12 M;
        Vector12d F_x;
        for (int i = 0; i < kNumGenerators; ++i) {
          for (int k = 0; k < 3; ++k) {
            const int j = 3 * i + k;
            (k == 0 ? x[i].thrust : k == 1 ? x[i].alpha : x[i].beta) = x_prev[j] + scale[j] * y[j];
          }
          F_x.segment<3>(3 * i) = ForceFromCommand(x[i]);
          M.middleCols<3>(3 * i).noalias() = A_.middleCols<3>(3 * i) * ForceJacobian(x[i]);
        }
        M = M * scale.asDiagonal();
        const Vector6d residual = u_B - A_ * F_x;
        qp.Resize(24);
        qp.H.noalias() = M.transpose() * options_.wrench_weights.asDiagonal() * M;
        qp.H.diagonal().array() += (1.0 + options_.preference_weight) * kChangeWeight;
        qp.g.noalias() = -M.transpose() * options_.wrench_weights.asDiagonal() * residual;
        qp.g += kChangeWeight * y + options_.preference_weight * kChangeWeight *
                                        (x_prev - x_pref).cwiseQuotient(scale);
        qp.g += options_.preference_weight * kChangeWeight * y;
        for (int j = 0; j < 12; ++j) {
          qp.C(2 * j, j) = 1.0;
          qp.d[2 * j] = lower[j] - y[j];
          qp.C(2 * j + 1, j) = -1.0;
          qp.d[2 * j + 1] = y[j] - upper[j];
        }
        Eigen::Matrix<double, 12, 1> change = Eigen::Matrix<double, 12, 1>::Zero();
        qp.Solve(&change, 200);
        y += change;
        if (change.lpNorm<Eigen::Infinity>() < 1e-12) break;
      }
      const Eigen::Matrix<double, 12, 1> delta = scale.cwiseProduct(y);
      Vector12d F_new;
      for (int i = 0; i < kNumGenerators; ++i) {
        x[i] = {x_prev[3 * i] + delta[3 * i], x_prev[3 * i + 1] + delta[3 * i + 1],
                x_prev[3 * i + 2] + delta[3 * i + 2]};
        F_new.segment<3>(3 * i) = ForceFromCommand(x[i]);
      }
      // Exactness projection onto {A⁺u + N z}.
      F = F_new + A_pinv_ * (u_B - A_ * F_new);
      previous = x;
      // Rate excess relative to the previous actuator state.
      double excess = -1.0;
      for (int i = 0; i < kNumGenerators; ++i) {
        const Generator& g = platform_.generator(i);
        const GeneratorCommand c = CommandFromForce(F.segment<3>(3 * i), g, x[i], false);
        excess = std::max({excess, std::abs(c.thrust - x_p[i].thrust) / (g.thrust_rate * dt) - 1.0,
                           std::abs(c.alpha - x_p[i].alpha) / (g.tilt.rate * dt) - 1.0,
                           std::abs(c.beta - x_p[i].beta) / (g.twist.rate * dt) - 1.0});
      }
      result->rate_excess = ws.has_previous ? excess : -1.0;
      break;
    }
  }

  // Commands, achieved wrench and status.
  std::array<double, 4> thrust, alpha, beta;
  double total = 0.0;
  for (int i = 0; i < kNumGenerators; ++i) {
    // Rate-limited allocation never swings a gimbal round its stop within one period.
    const GeneratorCommand c =
        CommandFromForce(F.segment<3>(3 * i), platform_.generator(i), previous[i],
                         options_.method != AllocationMethod::kNullspace);
    result->commands[i] = c;
    thrust[i] = c.thrust;
    alpha[i] = c.alpha;
    beta[i] = c.beta;
    total += c.thrust;
  }
  result->total_thrust = total;
  result->wrench_achieved = WrenchFromActuators(platform_, thrust, alpha, beta);
  double clearance = std::numeric_limits<double>::infinity();
  for (int i = 0; i < kNumGenerators; ++i) {
    if (thrust[i] < kTinyThrust) continue;
    const Eigen::Vector3d direction = ThrustDirection(alpha[i], beta[i]);
    for (const Cone& cone : cones_[i]) {
      if (cone.category != kDownwashCategory) continue;
      const double angle = std::acos(std::clamp(direction.dot(cone.axis_A), -1.0, 1.0));
      clearance = std::min(clearance, angle - cone.true_half_angle);
    }
  }
  result->downwash_clearance = std::isfinite(clearance) ? clearance : M_PI;

  const bool exact = RelativeWrenchError(result->wrench_achieved, u_B) <= kExactTolerance;
  if (scaled || !exact) {
    result->status = AllocationStatus::kSaturated;
  } else if (options_.method == AllocationMethod::kNullspace && result->rate_excess > 1e-6) {
    result->status = AllocationStatus::kRateExceeded;
  } else if (result->downwash_clearance < -1e-9) {
    result->status = AllocationStatus::kDownwashViolated;
  } else {
    result->status = AllocationStatus::kExact;
  }

  ws.actuators = result->commands;
  for (int i = 0; i < kNumGenerators; ++i) {
    ws.F_previous.segment<3>(3 * i) = ForceFromCommand(result->commands[i]);
  }
  ws.has_previous = true;
}

}  // namespace uamp::control
