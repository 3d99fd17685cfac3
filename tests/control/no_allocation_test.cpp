// Proof that the control loop does not allocate: this executable replaces malloc (and friends)
// and the global operator new/delete with counting versions, then runs every controller for
// thousands of updates after warm-up and asserts that nothing was allocated.

#include <gtest/gtest.h>

#include <cerrno>
#include <cstdlib>
#include <new>
#include <vector>

#include "test_platform.h"
#include "uamp/control/arm.h"
#include "uamp/control/gimbal.h"
#include "uamp/control/vehicle_controller.h"
#include "uamp/control/reference.h"

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define UAMP_COUNT_ALLOCATIONS 0  // The sanitizers own malloc.
#else
#define UAMP_COUNT_ALLOCATIONS 1
#endif

namespace {
bool g_counting = false;
long g_allocations = 0;
void Count() {
  if (g_counting) ++g_allocations;
}
}  // namespace

#if UAMP_COUNT_ALLOCATIONS
// glibc's documented way to replace malloc: define the whole family and forward to __libc_*.
extern "C" {
void* __libc_malloc(std::size_t size);
void __libc_free(void* p);
void* __libc_calloc(std::size_t n, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);

void* malloc(std::size_t size) {
  Count();
  return __libc_malloc(size);
}
void free(void* p) { __libc_free(p); }
void* calloc(std::size_t n, std::size_t size) {
  Count();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) {
  Count();
  return __libc_realloc(p, size);
}
void* memalign(std::size_t alignment, std::size_t size) {
  Count();
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  Count();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** p, std::size_t alignment, std::size_t size) {
  Count();
  *p = __libc_memalign(alignment, size);
  return *p != nullptr ? 0 : ENOMEM;
}
}

void* operator new(std::size_t size) {
  Count();
  if (void* p = __libc_malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) {
  Count();
  if (void* p = __libc_malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete[](void* p) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t) noexcept { __libc_free(p); }
#endif

namespace uamp::control {
namespace {

class CountAllocations {
 public:
  CountAllocations() {
    g_allocations = 0;
    g_counting = true;
  }
  ~CountAllocations() { g_counting = false; }
  long count() const { return g_allocations; }
};

TEST(NoAllocation, TheCounterSeesAllocations) {
  if (!UAMP_COUNT_ALLOCATIONS) GTEST_SKIP() << "allocation counting is off under sanitizers";
  long seen = 0;
  {
    CountAllocations counter;
    std::vector<double> v(100, 1.0);
    Eigen::VectorXd x = Eigen::VectorXd::Ones(50);  // Eigen's own std::malloc path.
    seen = counter.count() + static_cast<long>(v.size() * 0 + x.size() * 0);
  }
  EXPECT_GE(seen, 2);
}

TEST(NoAllocation, ControlLoopsDoNotAllocateAfterWarmUp) {
  if (!UAMP_COUNT_ALLOCATIONS) GTEST_SKIP() << "allocation counting is off under sanitizers";
  const PlatformModel platform = PlatformModel::FromModel(test::MakeTestUamModel());
  std::vector<VehicleController> high;
  for (AllocationMethod method : {AllocationMethod::kDownwashAware, AllocationMethod::kNullspace,
                                  AllocationMethod::kPseudoInverse}) {
    VehicleControllerOptions options;
    options.allocation.method = method;
    high.emplace_back(platform, options);
  }
  high.emplace_back(platform, [] {
    VehicleControllerOptions o;
    o.model = PlatformDynamicsModel::kRigidBody;
    return o;
  }());
  std::vector<VehicleControllerWorkspace> high_ws;
  for (const auto& c : high) high_ws.push_back(c.MakeWorkspace());
  VehicleCommand high_out;
  std::vector<GimbalController> gimbals;
  for (int i = 0; i < kNumGenerators; ++i) gimbals.emplace_back(platform, i);
  std::array<GimbalWorkspace, kNumGenerators> gimbal_ws{};
  GimbalOutput gimbal_out;
  const ArmController arm(platform);
  ArmControllerWorkspace arm_ws = arm.MakeWorkspace();
  ArmControllerOutput arm_out;
  ControlAllocator direct(platform);
  AllocationWorkspace direct_ws = direct.MakeWorkspace();
  AllocationResult direct_result;
  // A planner trajectory of the base and the arm, sampled for the references.
  const std::vector<std::string> names = {"base_x", "base_y", "base_z", "base_roll", "base_pitch",
                                          "base_yaw", "arm_1", "arm_2", "arm_3"};
  Eigen::VectorXd q1(9);
  q1 << 1.0, -0.5, 1.5, 0.3, 1.3, 2.0, 0.5, -0.8, 0.4;
  auto trajectory = std::make_shared<planner::Trajectory>(
      std::vector<double>{0.0, 10.0}, std::vector<Eigen::VectorXd>{Eigen::VectorXd::Zero(9), q1},
      std::vector<Eigen::VectorXd>{Eigen::VectorXd::Zero(9), Eigen::VectorXd::Zero(9)}, names);
  const TrajectoryReference reference(trajectory, platform);
  TrajectoryReferenceWorkspace reference_ws = reference.MakeWorkspace();
  VehicleReference base;
  Eigen::VectorXd q_r(3), v_r(3), a_r(3), q(3), v(3);
  VehicleState state;

  const auto run = [&](int steps) {
    for (int k = 0; k < steps; ++k) {
      const double t = 0.01 * k;
      reference.Sample(t, &reference_ws, &base, q_r, v_r, a_r);
      // The measured state lags the reference (errors, attitude up to 75° of pitch).
      state.p_WB = base.p_WB + Eigen::Vector3d(0.05 * std::sin(t), 0.02, -0.03);
      state.R_WB = base.R_WB * Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitX()).toRotationMatrix();
      state.v_WB = base.v_WB;
      state.w_BB = base.w_BB;
      q = q_r + Eigen::VectorXd::Constant(3, 0.01);
      v = v_r;
      for (std::size_t c = 0; c < high.size(); ++c) {
        high_out = high[c].Update(state, base, q, 0.01, &high_ws[c]);
      }
      for (int i = 0; i < kNumGenerators; ++i) {
        const GeneratorCommand& cmd = high_out.generators[i];
        gimbals[i].Update(cmd, {cmd.alpha - 0.01, cmd.beta + 0.01, 0.1, -0.1}, 0.002, &gimbal_ws[i],
                          &gimbal_out);
      }
      arm.Update(q, v, q_r, v_r, a_r, state.R_WB.transpose() * Eigen::Vector3d(0, 0, -kGravity),
                 0.002, &arm_ws, &arm_out);
      // Saturating and downwash-infeasible wrenches take the allocator's other branches.
      Vector6d u = Vector6d::Zero();
      u[k % 2 == 0 ? 5 : 0] = k % 2 == 0 ? 20.0 : -41.0;
      direct.Allocate(u, 0.01, &direct_ws, &direct_result);
    }
  };
  run(20);  // Warm-up.
  long allocations = 0;
  {
    CountAllocations counter;
    run(1000);
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0) << "allocations in 1000 updates of every controller";
  EXPECT_EQ(direct_result.status, AllocationStatus::kDownwashViolated);
}

}  // namespace
}  // namespace uamp::control
