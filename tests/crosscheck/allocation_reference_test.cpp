// The downwash-aware allocation against an independent optimiser: its total thrust is compared
// with the best of many NLopt SLSQP starts on the exact nonconvex program. Its own executable, so
// that the control tests link no NLopt (the control library does not use it).

#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <limits>
#include <nlopt.hpp>
#include <random>
#include <vector>

#include "allocation_test_util.h"
#include "uamp/control/allocation.h"

namespace uamp::control {
namespace {

// --- NLopt multi-start reference for the minimal total thrust with every constraint (true cones,
// or the solver's cones with margin). Constraint values are re-checked here, not trusted.
struct ReferenceProblem {
  const ControlAllocator* allocator;
  Eigen::Matrix<double, 12, 1> F0;
  bool with_margin;
  Eigen::Matrix<double, 12, 1> Forces(const double* z) const {
    return F0 + allocator->nullspace() * Eigen::Map<const Eigen::Matrix<double, 6, 1>>(z);
  }
};

double ReferenceObjective(unsigned, const double* z, double* grad, void* data) {
  const auto* p = static_cast<const ReferenceProblem*>(data);
  const auto F = p->Forces(z);
  double total = 0.0;
  Eigen::Matrix<double, 12, 1> dF;
  for (int i = 0; i < kNumGenerators; ++i) {
    const double phi = std::sqrt(F.segment<3>(3 * i).squaredNorm() + 1e-10);
    total += phi;
    dF.segment<3>(3 * i) = F.segment<3>(3 * i) / phi;
  }
  if (grad != nullptr) {
    Eigen::Map<Eigen::Matrix<double, 6, 1>> gradient(grad);
    gradient = p->allocator->nullspace().transpose() * dF;
  }
  return total;
}

// Row layout: per generator, T ≤ T_max then one row per cone (all ≤ 0 when satisfied).
int NumReferenceRows(const ControlAllocator& a) {
  int rows = 0;
  for (int i = 0; i < kNumGenerators; ++i) rows += 1 + static_cast<int>(a.cones(i).size());
  return rows;
}

void ReferenceConstraints(unsigned m, double* result, unsigned, const double* z, double* grad,
                          void* data) {
  const auto* p = static_cast<const ReferenceProblem*>(data);
  const auto F = p->Forces(z);
  const auto& N = p->allocator->nullspace();
  unsigned row = 0;
  for (int i = 0; i < kNumGenerators; ++i) {
    const Eigen::Vector3d f = F.segment<3>(3 * i);
    const double rho = std::max(f.norm(), 1e-12);
    const Eigen::Vector3d u = f / rho;
    result[row] = rho - p->allocator->platform().generator(i).max_thrust;
    if (grad != nullptr) {
      Eigen::Map<Eigen::Matrix<double, 1, 6>> gradient(grad + 6 * row);
      gradient = u.transpose() * N.middleRows<3>(3 * i);
    }
    ++row;
    for (const ControlAllocator::Cone& cone : p->allocator->cones(i)) {
      const double h = p->with_margin ? cone.half_angle : cone.true_half_angle;
      // e·f − cos h ‖f‖ ≤ 0 keeps f outside the cone.
      result[row] = cone.axis_A.dot(f) - std::cos(h) * rho;
      if (grad != nullptr) {
        Eigen::Map<Eigen::Matrix<double, 1, 6>> gradient(grad + 6 * row);
        gradient = (cone.axis_A - std::cos(h) * u).transpose() * N.middleRows<3>(3 * i);
      }
      ++row;
    }
  }
  EXPECT_EQ(row, m);
}

// Best feasible total thrust over many SLSQP starts (the solver's own solution among them).
double ReferenceMinimumThrust(const ControlAllocator& allocator, const Vector6d& u,
                              const Eigen::Matrix<double, 12, 1>& F_start, bool with_margin,
                              std::mt19937& rng) {
  ReferenceProblem problem{&allocator, allocator.pseudo_inverse() * u, with_margin};
  const int rows = NumReferenceRows(allocator);
  nlopt::opt opt(nlopt::LD_SLSQP, 6);
  opt.set_min_objective(ReferenceObjective, &problem);
  opt.add_inequality_mconstraint(ReferenceConstraints, &problem, std::vector<double>(rows, 1e-10));
  opt.set_xtol_rel(1e-10);
  opt.set_maxeval(400);
  std::normal_distribution<double> n(0.0, 3.0);
  double best = std::numeric_limits<double>::infinity();
  for (int start = 0; start < 24; ++start) {
    std::vector<double> z(6, 0.0);
    if (start == 1) {
      Eigen::Map<Eigen::Matrix<double, 6, 1>>(z.data()) =
          allocator.nullspace().transpose() * (F_start - problem.F0);
    } else if (start > 1) {
      for (double& v : z) v = n(rng);
    }
    double value = 0.0;
    try {
      opt.optimize(z, value);
    } catch (const std::exception&) {
      // Failed starts simply do not count.
    }
    std::vector<double> c(rows);
    ReferenceConstraints(rows, c.data(), 6, z.data(), nullptr, &problem);
    if (*std::max_element(c.begin(), c.end()) > 1e-7) continue;
    const auto F = problem.Forces(z.data());
    double total = 0.0;
    for (int i = 0; i < kNumGenerators; ++i) total += F.segment<3>(3 * i).norm();
    best = std::min(best, total);
  }
  return best;
}

// Total thrust against the best of 24 SLSQP starts on the exact nonconvex program.
TEST(Allocation, DownwashAwareThrustIsNearTheMinimum) {
  const PlatformModel platform = TestPlatform();
  const ControlAllocator allocator(platform);
  AllocationWorkspace ws = allocator.MakeWorkspace();
  AllocationResult r;
  std::mt19937 rng(7);
  double worst_excess = 0.0, worst_excess_true = 0.0, mean_excess = 0.0;
  int count = 0;
  for (int k = 0; k < 400; ++k) {
    const Eigen::Matrix3d R = Attitude(rng, kTilts[k % 4]);
    const Vector6d u = FeasibleWrench(rng, allocator, R);
    allocator.Reset(&ws);
    allocator.Allocate(u, 0.01, &ws, &r);
    ASSERT_EQ(r.status, AllocationStatus::kExact);
    Eigen::Matrix<double, 12, 1> F;
    for (int i = 0; i < kNumGenerators; ++i) {
      F.segment<3>(3 * i) =
          r.commands[i].thrust * ThrustDirection(r.commands[i].alpha, r.commands[i].beta);
    }
    const double reference = ReferenceMinimumThrust(allocator, u, F, true, rng);
    const double reference_true = ReferenceMinimumThrust(allocator, u, F, false, rng);
    ASSERT_TRUE(std::isfinite(reference)) << "case " << k;
    const double excess = (r.total_thrust - reference) / reference;
    worst_excess = std::max(worst_excess, excess);
    worst_excess_true =
        std::max(worst_excess_true, (r.total_thrust - reference_true) / reference_true);
    mean_excess += excess;
    ++count;
    // Documented margin (control/README.md): ≤ 2 % above the minimum with the same cones.
    EXPECT_LE(r.total_thrust, 1.02 * reference) << "case " << k << " (" << kTiltNames[k % 4] << ")";
  }
  std::cout << "total thrust above the multi-start minimum: worst " << 100 * worst_excess
            << " %, mean " << 100 * mean_excess / count << " % (same cones); worst "
            << 100 * worst_excess_true << " % against cones without the margin\n";
}

}  // namespace
}  // namespace uamp::control
