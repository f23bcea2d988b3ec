// The hot path allocates nothing: closed_loop_rhs and a Dormand–Prince step (5 and 8) on the closed
// loop, with Eigen's runtime malloc check armed (EIGEN_RUNTIME_NO_MALLOC, assertions on:
// see tests/CMakeLists.txt) and, because the kernels called here are compiled once in the
// library (extern templates, built without that check), every malloc of the process
// counted as well.
#include <cstddef>
#include <cstdlib>
#include <atomic>
#include <new>
#include <type_traits>

#include <gtest/gtest.h>

#include "softpinch/closed_loop.hpp"
#include "softpinch/integrator.hpp"
#include "softpinch/stiffness_switching.hpp"
#include "test_support.hpp"

// AddressSanitizer (and ThreadSanitizer, MemorySanitizer) bring their own malloc: replacing
// it here would break them. Under a sanitizer the counting allocator is left out and the
// tests that need it skip themselves; Eigen's own check stays armed.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define SOFTPINCH_COUNT_MALLOC 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || __has_feature(memory_sanitizer)
#define SOFTPINCH_COUNT_MALLOC 0
#endif
#endif
#ifndef SOFTPINCH_COUNT_MALLOC
#define SOFTPINCH_COUNT_MALLOC 1
#endif

// Counting allocator: the executable's malloc family wraps glibc's. Every allocation of the
// process (operator new, Eigen's aligned_malloc, the library's code) goes through here.
namespace {
std::atomic<long> g_allocations{0};
constexpr bool kCounting = SOFTPINCH_COUNT_MALLOC;
constexpr const char* kNoCounting = "a sanitizer replaces malloc: allocations are not counted in this build";
}  // namespace
#if SOFTPINCH_COUNT_MALLOC
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);

void* malloc(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t s) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(n, s);
}
void* realloc(void* p, std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, n);
}
void* aligned_alloc(std::size_t a, std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(a, n);
}
int posix_memalign(void** p, std::size_t a, std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  *p = __libc_memalign(a, n);
  return *p ? 0 : 12;  // ENOMEM
}
void free(void* p) { __libc_free(p); }
}
#endif

namespace softpinch {
namespace {

// Allocations between construction and count(), with Eigen's own check armed meanwhile.
class NoMallocScope {
 public:
  NoMallocScope() : start_(g_allocations.load()) { Eigen::internal::set_is_malloc_allowed(false); }
  ~NoMallocScope() { Eigen::internal::set_is_malloc_allowed(true); }
  long count() const { return g_allocations.load() - start_; }

 private:
  long start_;
};

TEST(Allocation, CounterSeesAllocations) {  // the check can fail
  if (!kCounting) GTEST_SKIP() << kNoCounting;
  long n;
  {
    const long before = g_allocations.load();
    int* volatile p = new int(3);
    n = g_allocations.load() - before;
    delete p;
  }
  EXPECT_EQ(n, 1);
  // Allocations made inside the library's compiled code are seen too (the message strings
  // and the exception of a rejected parameter).
  const long before = g_allocations.load();
  Parameters bad;
  bad.M = -1;
  EXPECT_THROW(Model{bad}, InvalidValue);
  EXPECT_GT(g_allocations.load() - before, 0);
}

TEST(AllocationDeathTest, EigenCheckIsArmed) {  // the check can fail
  EXPECT_DEATH(
      {
        Eigen::internal::set_is_malloc_allowed(false);
        Eigen::VectorXd v(100);
        v.setZero();
      },
      "");
}

TEST(Allocation, ClosedLoopRhsAllocatesNothing) {
  const test::Scenario sc(Parameters{}, PoseSpec{}, Vec5<double>(0.3, -0.2, 0.1, 0.002, 0.5));
  Workspace<double> ws;
  StateVector<double> yd;
  closed_loop_rhs(sc.model, sc.y0, ws, yd);  // warm-up outside the scope
  long n;
  {
    NoMallocScope scope;
    for (int i = 0; i < 100; ++i) closed_loop_rhs(sc.model, sc.y0, ws, yd);
    n = scope.count();
  }
  EXPECT_TRUE(yd.allFinite());
  if (!kCounting) GTEST_SKIP() << kNoCounting << " (Eigen's check was armed)";
  EXPECT_EQ(n, 0);
}

template <template <int, class, class> class Stepper>
auto make_stepper(const Model& m, Workspace<double>& ws, JacobianWorkspace& dual_ws) {
  using S = Stepper<kNy, ClosedLoopOde, NormaliseQuaternion>;
  if constexpr (std::is_constructible_v<S, ClosedLoopOde, ClosedLoopJacobian, NormaliseQuaternion, StepControl>)
    return S(ClosedLoopOde{&m, &ws}, ClosedLoopJacobian{&m, &dual_ws}, {}, StepControl{});
  else
    return S(ClosedLoopOde{&m, &ws}, {}, StepControl{});
}

// Ten accepted steps of STEPPER on the closed loop, each with a dense-output sample (for
// dop853: the extension's stages), under the malloc counter.
template <template <int, class, class> class Stepper>
void expect_steps_allocate_nothing() {
  const test::Scenario sc(Parameters{}, PoseSpec{}, Vec5<double>(0.3, -0.2, 0.1, 0.002, 0.5));
  Workspace<double> ws;
  JacobianWorkspace dual_ws;
  auto stepper = make_stepper<Stepper>(sc.model, ws, dual_ws);
  stepper.reset(0.0, sc.y0);
  ASSERT_TRUE(stepper.step(1.0));  // warm-up
  long n;
  bool stepped = true;
  StateVector<double> mid = StateVector<double>::Zero();
  {
    NoMallocScope scope;
    for (int i = 0; i < 10; ++i) {
      stepped = stepper.step(1.0) && stepped;
      mid += stepper.interpolate(0.5 * (stepper.t_prev() + stepper.t()));
    }
    n = scope.count();
  }
  EXPECT_TRUE(stepped);
  EXPECT_TRUE(mid.allFinite());
  EXPECT_GT(stepper.t(), 0.0);
  if (!kCounting) GTEST_SKIP() << kNoCounting << " (Eigen's check was armed)";
  EXPECT_EQ(n, 0);
}

TEST(Allocation, DormandPrinceStepAllocatesNothing) { expect_steps_allocate_nothing<DormandPrince5>(); }

TEST(Allocation, DormandPrince853StepAndDenseOutputAllocateNothing) {
  expect_steps_allocate_nothing<DormandPrince853>();
}

// The stiff method: the dual-number Jacobian, the LU factorisation and the solves.
template <int N, class Rhs, class Project>
using ClosedLoopRodas4 = Rodas4<N, Rhs, ClosedLoopJacobian, Project>;
TEST(Allocation, Rodas4StepWithItsJacobianAllocatesNothing) { expect_steps_allocate_nothing<ClosedLoopRodas4>(); }

// The W-method: its Jacobian, factorisation, inverse and products.
template <int N, class Rhs, class Project>
using ClosedLoopRos34pw2 = Ros34pw2<N, Rhs, ClosedLoopJacobian, Project>;
TEST(Allocation, Ros34pw2StepAllocatesNothing) { expect_steps_allocate_nothing<ClosedLoopRos34pw2>(); }

}  // namespace
}  // namespace softpinch

namespace softpinch {
namespace {

// method = auto through a switch to RODAS4, its checks of the spectral radius and the switch
// on to ROS34PW2 (c_φ = 10: stiff after the start's transient, the steps held at h_max from
// about 2 s): steps under the counter until ROS34PW2 has taken 100.
TEST(Allocation, AutoThroughASwitchAllocatesNothing) {
  Parameters p;
  p.c_phi = 10;
  const test::Scenario sc(p, PoseSpec{}, Vec5<double>(0.3, -0.2, 0.1, 0.002, 0.5));
  Workspace<double> ws;
  JacobianWorkspace dual_ws;
  StiffnessSwitching<kNy, ClosedLoopOde, ClosedLoopJacobian, NormaliseQuaternion> stepper(
      ClosedLoopOde{&sc.model, &ws}, ClosedLoopJacobian{&sc.model, &dual_ws}, {}, StepControl{});
  stepper.reset(0.0, sc.y0);
  long n;
  bool stepped = true;
  {
    NoMallocScope scope;
    for (int i = 0; i < 10000 && stepper.ros34pw2_steps() < 100; ++i) stepped = stepper.step(10.0) && stepped;
    n = scope.count();
  }
  EXPECT_TRUE(stepped);
  EXPECT_GE(stepper.switches(), 2);
  EXPECT_GT(stepper.stiff_steps(), 200);
  EXPECT_EQ(stepper.ros34pw2_steps(), 100);
  if (!kCounting) GTEST_SKIP() << kNoCounting << " (Eigen's check was armed)";
  EXPECT_EQ(n, 0);
}

}  // namespace
}  // namespace softpinch
