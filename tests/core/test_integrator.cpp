// The Runge–Kutta steppers of integrator.hpp on problems with exact solutions: the
// harmonic oscillator y' = A y. Dormand–Prince 5(4): accuracy of the steps and of the
// dense output, their orders, step control; classical RK4: fourth-order convergence.
#include <cmath>
#include <cstdlib>
#include <numbers>

#include <gtest/gtest.h>

#include "softpinch/integrator.hpp"
#include "oscillator.hpp"

namespace softpinch {
namespace {

using test::exact;
using test::Oscillator;
using test::scaled_error;
using test::Vec2;
using NoProjection = test::NoProjection<Vec2>;

using DP5 = DormandPrince5<2, Oscillator, NoProjection>;
using RK4 = RungeKutta4<2, Oscillator, NoProjection>;

using test::Errors;
template <class Stepper>
Errors run(Stepper& s, double t_end) { return test::run_oscillator(s, t_end); }

// Three periods at rtol 1e-10: the global error is ≈ 6e-11 at the step ends, and the dense
// output, fourth order inside each step, stays at the same level; 1e-9 bounds both.
TEST(DormandPrince5, AdaptiveStepsAndDenseOutputAreAccurate) { test::expect_accurate_adaptive_run<DP5>(20); }

TEST(DormandPrince5, ErrorFollowsTheTolerance) {
  double prev = 0;
  for (double rtol : {1e-6, 1e-8, 1e-10}) {
    StepControl ctl;
    ctl.rtol = rtol;
    ctl.atol = rtol * 1e-2;
    ctl.h_max = 1.0;  // let the tolerance alone set the steps
    DP5 s(Oscillator{}, {}, ctl);
    const Errors e = run(s, 2.0);
    // Global error ∝ tolerance under step-size control: 100× tighter, ~100× smaller; require 30×.
    constexpr double kMinGain = 30;
    if (prev > 0) {
      EXPECT_GT(prev, kMinGain * e.dense) << "rtol " << rtol;
    }
    prev = e.dense;
  }
}

// With the step fixed (h_initial = h_max = h, tolerance loose enough to accept every step)
// the steps are fifth order and the dense output's error, O(h⁵) per step, too. The steps
// are powers of two so that t accumulates exactly (see LastStepAfterRoundingShortfall).
TEST(DormandPrince5, FixedStepOrders) {
  Errors prev;
  for (int n : {16, 32, 64}) {
    StepControl ctl;
    ctl.rtol = ctl.atol = 1.0;
    ctl.h_initial = ctl.h_max = 1.0 / n;
    DP5 s(Oscillator{}, {}, ctl);
    const Errors e = run(s, 1.0);
    EXPECT_EQ(s.rejected(), 0);
    EXPECT_EQ(e.steps, n);
    if (prev.steps > 0) {
      // Halving h: ×2⁵ = 32 for fifth order; require the order to be at least 4.6.
      EXPECT_GT(prev.at_steps / e.at_steps, std::pow(2.0, 4.6)) << "n = " << n;
      EXPECT_GT(prev.dense / e.dense, std::pow(2.0, 4.6)) << "n = " << n;
    }
    prev = e;
  }
}

// Powers-of-two steps, so that t accumulates exactly: with steps like 1/400 the sum falls
// short of t_end by more than RungeKutta4::step's slack (1e-15 relative) and a last step
// of ~1e-13 s is added (harmless, but the step count is then n + 1).
TEST(RungeKutta4, FourthOrderConvergence) {
  double prev = 0;
  for (int n : {64, 128, 256, 512}) {
    RK4 s(Oscillator{}, {}, 1.0 / n);
    s.reset(0.0, exact(0));
    long steps = 0;
    while (s.t() < 1.0) {
      ASSERT_TRUE(s.step(1.0));
      ++steps;
    }
    EXPECT_EQ(steps, n);
    EXPECT_EQ(s.t(), 1.0);
    const double err = scaled_error(s.y(), 1.0);
    if (prev > 0) {
      // Halving h: ×2⁴ = 16; the observed order lies within 0.1 of 4.
      const double order = std::log2(prev / err);
      EXPECT_NEAR(order, 4.0, 0.1) << "n = " << n;
    }
    prev = err;
  }
}

// The caller's projection runs after every accepted step.
TEST(DormandPrince5, ProjectionAppliesAfterEachStep) { test::expect_projection_after_each_step<DormandPrince5>(); }

TEST(DormandPrince5, LastStepAfterRoundingShortfall) { test::expect_last_step_after_rounding_shortfall<DP5>(); }

TEST(DormandPrince5Death, ZeroAbsoluteToleranceDoesNotHang) { test::expect_zero_absolute_tolerance_returns<DP5>(); }

TEST(DormandPrince5, StepSizeUnderflowIsReported) { test::expect_step_size_underflow_reported<DP5>(); }

}  // namespace
}  // namespace softpinch
