// Microseconds per call of each allocation method (cold random wrenches, and a warm-started
// closed-loop sequence), of the NLopt SLSQP alternative on the same program, of one full
// high-level update, of the four gimbal loops and of the arm controller.

#include <benchmark/benchmark.h>

#include <nlopt.hpp>

#include <random>
#include <vector>

#include "test_platform.h"
#include "uamp/control/allocation.h"
#include "uamp/control/arm.h"
#include "uamp/control/gimbal.h"
#include "uamp/control/vehicle_controller.h"

namespace uamp::control {
namespace {

const PlatformModel& Platform() {
  static const PlatformModel platform = PlatformModel::FromModel(test::MakeTestUamModel());
  return platform;
}

// Hover wrenches at random attitudes (tilt 0–90°) with random extra force and torque.
std::vector<Vector6d> RandomWrenches(int count, double max_tilt) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vector6d> wrenches;
  for (int k = 0; k < count; ++k) {
    const Eigen::Vector3d axis(u(rng), u(rng), 0.0);
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(max_tilt * std::abs(u(rng)), axis.normalized()).toRotationMatrix();
    Vector6d w;
    w.head<3>() = Platform().mass() * (R.transpose() * Eigen::Vector3d(0, 0, kGravity) +
                                       2.0 * Eigen::Vector3d(u(rng), u(rng), u(rng)));
    w.tail<3>() = 0.2 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    wrenches.push_back(w);
  }
  return wrenches;
}

// A closed-loop-like sequence: attitude sweeping from 0 to 85° pitch and back at 100 Hz.
std::vector<Vector6d> SweepWrenches() {
  std::vector<Vector6d> wrenches;
  for (int k = 0; k < 1000; ++k) {
    const double pitch = 85.0 * M_PI / 180.0 * 0.5 * (1.0 - std::cos(2.0 * M_PI * k / 1000.0));
    const Eigen::Matrix3d R = Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()).toRotationMatrix();
    Vector6d w;
    w.head<3>() = Platform().mass() * R.transpose() * Eigen::Vector3d(0, 0, kGravity);
    w.tail<3>() = 0.05 * Eigen::Vector3d(std::sin(0.1 * k), std::cos(0.07 * k), 0.3);
    wrenches.push_back(w);
  }
  return wrenches;
}

void Allocate(benchmark::State& state, AllocationMethod method, bool cold, bool sweep) {
  AllocationOptions options;
  options.method = method;
  const ControlAllocator allocator(Platform(), options);
  AllocationWorkspace ws = allocator.MakeWorkspace();
  AllocationResult result;
  const std::vector<Vector6d> wrenches = sweep ? SweepWrenches() : RandomWrenches(1000, 1.4);
  std::size_t k = 0;
  long iterations = 0;
  long saturated = 0;
  for (auto _ : state) {
    if (cold) allocator.Reset(&ws);
    allocator.Allocate(wrenches[k], 0.01, &ws, &result);
    iterations += result.iterations;
    saturated += result.status == AllocationStatus::kSaturated;
    k = (k + 1) % wrenches.size();
  }
  state.counters["sqp_iterations"] =
      benchmark::Counter(static_cast<double>(iterations), benchmark::Counter::kAvgIterations);
  state.counters["saturated"] =
      benchmark::Counter(static_cast<double>(saturated), benchmark::Counter::kAvgIterations);
}

void BM_PseudoInverse(benchmark::State& s) { Allocate(s, AllocationMethod::kPseudoInverse, true, false); }
void BM_NullspaceSweep(benchmark::State& s) { Allocate(s, AllocationMethod::kNullspace, false, true); }
void BM_NullspaceRandom(benchmark::State& s) { Allocate(s, AllocationMethod::kNullspace, false, false); }
void BM_DownwashColdRandom(benchmark::State& s) { Allocate(s, AllocationMethod::kDownwashAware, true, false); }
void BM_DownwashWarmSweep(benchmark::State& s) { Allocate(s, AllocationMethod::kDownwashAware, false, true); }
void BM_DownwashColdSweep(benchmark::State& s) { Allocate(s, AllocationMethod::kDownwashAware, true, true); }
BENCHMARK(BM_PseudoInverse)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_NullspaceSweep)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_NullspaceRandom)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DownwashColdRandom)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DownwashWarmSweep)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DownwashColdSweep)->Unit(benchmark::kMicrosecond);

// The solver alternative: NLopt's SLSQP on the same program (nullspace coordinates z, smoothed
// Σ T_i + (w/2) Σ T_i², thrust balls and the downwash and twist cones as smooth inequalities
// e·f − cos h ‖f‖ ≤ 0), one start from the pseudo-inverse (z = 0) or from the previous solution.
struct SlsqpProblem {
  const ControlAllocator* allocator;
  Eigen::Matrix<double, 12, 1> F0;
  Eigen::Matrix<double, 12, 1> Forces(const double* z) const {
    return F0 + allocator->nullspace() * Eigen::Map<const Eigen::Matrix<double, 6, 1>>(z);
  }
};

double SlsqpObjective(unsigned, const double* z, double* grad, void* data) {
  const auto* p = static_cast<const SlsqpProblem*>(data);
  const AllocationOptions& o = p->allocator->options();
  const Eigen::Matrix<double, 12, 1> F = p->Forces(z);
  double total = 0.5 * o.thrust_regularisation * F.squaredNorm();
  Eigen::Matrix<double, 12, 1> dF = o.thrust_regularisation * F;
  for (int i = 0; i < kNumGenerators; ++i) {
    const double phi = std::sqrt(F.segment<3>(3 * i).squaredNorm() +
                                 o.thrust_smoothing * o.thrust_smoothing);
    total += phi;
    dF.segment<3>(3 * i) += F.segment<3>(3 * i) / phi;
  }
  if (grad != nullptr) {
    Eigen::Map<Eigen::Matrix<double, 6, 1>> gradient(grad);
    gradient = p->allocator->nullspace().transpose() * dF;
  }
  return total;
}

int SlsqpRows(const ControlAllocator& a) {
  int rows = 0;
  for (int i = 0; i < kNumGenerators; ++i) rows += 1 + static_cast<int>(a.cones(i).size());
  return rows;
}

void SlsqpConstraints(unsigned, double* result, unsigned, const double* z, double* grad,
                      void* data) {
  const auto* p = static_cast<const SlsqpProblem*>(data);
  const Eigen::Matrix<double, 12, 1> F = p->Forces(z);
  const auto& N = p->allocator->nullspace();
  int row = 0;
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
      result[row] = cone.axis_A.dot(f) - cone.cos_half_angle * rho;
      if (grad != nullptr) {
        Eigen::Map<Eigen::Matrix<double, 1, 6>> gradient(grad + 6 * row);
        gradient = (cone.axis_A - cone.cos_half_angle * u).transpose() * N.middleRows<3>(3 * i);
      }
      ++row;
    }
  }
}

void Slsqp(benchmark::State& state, bool warm, bool sweep) {
  const ControlAllocator allocator(Platform());
  const std::vector<Vector6d> wrenches = sweep ? SweepWrenches() : RandomWrenches(1000, 1.4);
  SlsqpProblem problem{&allocator, Eigen::Matrix<double, 12, 1>::Zero()};
  nlopt::opt opt(nlopt::LD_SLSQP, 6);
  opt.set_min_objective(SlsqpObjective, &problem);
  const int rows = SlsqpRows(allocator);
  opt.add_inequality_mconstraint(SlsqpConstraints, &problem, std::vector<double>(rows, 1e-9));
  opt.set_xtol_abs(1e-9);
  opt.set_ftol_abs(1e-10);
  opt.set_maxeval(200);
  std::vector<double> z(6, 0.0);
  Eigen::Matrix<double, 12, 1> F_previous = Eigen::Matrix<double, 12, 1>::Zero();
  std::size_t k = 0;
  long failures = 0;
  for (auto _ : state) {
    problem.F0 = allocator.pseudo_inverse() * wrenches[k];
    Eigen::Map<Eigen::Matrix<double, 6, 1>> zm(z.data());
    if (warm) {
      zm = allocator.nullspace().transpose() * (F_previous - problem.F0);
    } else {
      zm.setZero();
    }
    double value = 0.0;
    try {
      opt.optimize(z, value);
    } catch (const std::exception&) {
      ++failures;
    }
    F_previous = problem.Forces(z.data());
    k = (k + 1) % wrenches.size();
  }
  state.counters["failures"] =
      benchmark::Counter(static_cast<double>(failures), benchmark::Counter::kAvgIterations);
}
void BM_SlsqpColdRandom(benchmark::State& s) { Slsqp(s, false, false); }
void BM_SlsqpWarmSweep(benchmark::State& s) { Slsqp(s, true, true); }
BENCHMARK(BM_SlsqpColdRandom)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SlsqpWarmSweep)->Unit(benchmark::kMicrosecond);

// One full high-level update (errors, J(q_M) and τ_g(q_M), feedback linearisation, allocation) in
// closed-loop-like conditions: the reference sweeps the attitude from 0 to 85° pitch and back
// (10 s at 100 Hz) while the measured state deviates from it, the arm moves.
void VehicleUpdate(benchmark::State& state, AllocationMethod method) {
  VehicleControllerOptions options;
  options.allocation.method = method;
  const VehicleController controller(Platform(), options);
  VehicleControllerWorkspace ws = controller.MakeWorkspace();
  std::vector<VehicleState> states;
  std::vector<VehicleReference> references;
  std::vector<Eigen::VectorXd> arms;
  for (int k = 0; k < 1000; ++k) {
    const double t = 0.01 * k;
    const double pitch = 85.0 * M_PI / 180.0 * 0.5 * (1.0 - std::cos(2.0 * M_PI * k / 1000.0));
    VehicleReference r;
    r.p_WB = Eigen::Vector3d(0.3 * std::sin(t), 0.2 * std::cos(t), 1.0);
    r.v_WB = Eigen::Vector3d(0.3 * std::cos(t), -0.2 * std::sin(t), 0.0);
    r.a_WB = Eigen::Vector3d(-0.3 * std::sin(t), -0.2 * std::cos(t), 0.0);
    r.R_WB = Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()).toRotationMatrix();
    r.w_BB = Eigen::Vector3d(0.0, 0.27 * std::sin(2.0 * M_PI * k / 1000.0), 0.0);
    VehicleState x;
    // Tracking errors of a few cm and degrees with zero mean (the integrators stay small).
    x.p_WB = r.p_WB + Eigen::Vector3d(0.02 * std::sin(1.3 * t), -0.01 * std::cos(0.9 * t),
                                      0.03 * std::sin(2.1 * t));
    x.v_WB = r.v_WB + Eigen::Vector3d(0.026 * std::cos(1.3 * t), 0.0, 0.0);
    x.R_WB = r.R_WB * Eigen::AngleAxisd(0.03 * std::sin(1.7 * t), Eigen::Vector3d(1, 1, 0).normalized())
                          .toRotationMatrix();
    x.w_BB = r.w_BB + Eigen::Vector3d(0.05 * std::cos(1.7 * t), 0.0, -0.02 * std::sin(t));
    states.push_back(x);
    references.push_back(r);
    arms.push_back(Eigen::Vector3d(0.5 * std::sin(t), -0.6 + 0.3 * std::cos(t), 0.2));
  }
  std::size_t k = 0;
  long saturated = 0;
  for (auto _ : state) {
    const VehicleCommand command = controller.Update(states[k], references[k], arms[k], 0.01, &ws);
    benchmark::DoNotOptimize(command.generators[0].thrust);
    saturated += command.status == AllocationStatus::kSaturated;
    k = (k + 1) % states.size();
    // Each pass is a new flight: the wrap-around of the sequence is a reference jump.
    if (k == 0) controller.Reset(&ws);
  }
  state.counters["saturated"] =
      benchmark::Counter(static_cast<double>(saturated), benchmark::Counter::kAvgIterations);
}
void BM_VehicleUpdateDownwash(benchmark::State& s) { VehicleUpdate(s, AllocationMethod::kDownwashAware); }
void BM_VehicleUpdateNullspace(benchmark::State& s) { VehicleUpdate(s, AllocationMethod::kNullspace); }
void BM_VehicleUpdatePseudoInverse(benchmark::State& s) { VehicleUpdate(s, AllocationMethod::kPseudoInverse); }
BENCHMARK(BM_VehicleUpdateDownwash)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_VehicleUpdateNullspace)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_VehicleUpdatePseudoInverse)->Unit(benchmark::kMicrosecond);

// The four gimbal loops of one 500 Hz tick.
void BM_GimbalLoops(benchmark::State& state) {
  std::vector<GimbalController> loops;
  for (int i = 0; i < kNumGenerators; ++i) loops.emplace_back(Platform(), i);
  std::array<GimbalWorkspace, kNumGenerators> ws{};
  GimbalOutput out;
  double t = 0.0;
  for (auto _ : state) {
    for (int i = 0; i < kNumGenerators; ++i) {
      const GeneratorCommand command{3.0 + std::sin(t), 0.5 * std::sin(t + i), 0.3 * std::cos(t)};
      loops[i].Update(command, {0.5 * std::sin(t + i) - 0.01, 0.3 * std::cos(t) + 0.01, 0.1, -0.1},
                      0.002, &ws[i], &out);
      benchmark::DoNotOptimize(out.motor_thrust[0]);
    }
    t += 0.002;
  }
}
BENCHMARK(BM_GimbalLoops)->Unit(benchmark::kMicrosecond);

// One computed-torque update of the 3-joint arm.
void BM_ArmController(benchmark::State& state) {
  const ArmController arm(Platform());
  ArmControllerWorkspace ws = arm.MakeWorkspace();
  ArmControllerOutput out;
  Eigen::VectorXd q(3), v(3), q_r(3), v_r(3), a_r(3);
  double t = 0.0;
  for (auto _ : state) {
    q_r << 0.5 * std::sin(t), -0.6, 0.2;
    v_r << 0.5 * std::cos(t), 0.0, 0.0;
    a_r << -0.5 * std::sin(t), 0.0, 0.0;
    q = q_r.array() + 0.01;
    v = v_r;
    arm.Update(q, v, q_r, v_r, a_r, Eigen::Vector3d(0, 0, -kGravity), 0.002, &ws, &out);
    benchmark::DoNotOptimize(out.tau[0]);
    t += 0.002;
  }
}
BENCHMARK(BM_ArmController)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace uamp::control

BENCHMARK_MAIN();
