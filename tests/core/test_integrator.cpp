// The Runge–Kutta steppers of integrator.hpp on problems with exact solutions: the
// harmonic oscillator y' = A y. Dormand–Prince 5(4): accuracy of the steps and of the
// dense output, their orders, step control; classical RK4: fourth-order convergence.
#include <unistd.h>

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
TEST(DormandPrince5, ProjectionAppliesAfterEachStep) {
  struct Rotation {
    void operator()(double, const Vec2& y, Vec2& dy) const { dy = Vec2(-y[1], y[0]); }
  };
  struct ToUnitCircle {
    void operator()(Vec2& y) const { y.normalize(); }
  };
  StepControl ctl;
  ctl.rtol = 1e-3;  // loose: without the projection |y| would drift by ~1e-4
  DormandPrince5<2, Rotation, ToUnitCircle> s(Rotation{}, {}, ctl);
  constexpr double kNormTol = 1e-15;  // |y| after normalize(): rounding
  s.reset(0.0, Vec2(1, 0));
  while (s.t() < 5.0) {
    ASSERT_TRUE(s.step(5.0));
    EXPECT_NEAR(s.y().norm(), 1.0, kNormTol);
  }
  constexpr double kLooseTol = 1e-2;  // still the right solution at rtol 1e-3
  EXPECT_NEAR(s.y()[0], std::cos(5.0), kLooseTol);
}

// Ten steps of 0.1 end at 0.99999999999999989: the run must still end exactly at t_limit
// rather than attempt a ~1e-16 s step below h_min (reported as a step-size underflow).
TEST(DormandPrince5, LastStepAfterRoundingShortfall) {
  for (int n : {7, 10, 80}) {
    StepControl ctl;
    ctl.rtol = ctl.atol = 1.0;
    ctl.h_initial = ctl.h_max = 1.0 / n;
    DP5 s(Oscillator{}, {}, ctl);
    s.reset(0.0, exact(0));
    for (int k = 0; k < n + 1 && s.t() < 1.0; ++k) ASSERT_TRUE(s.step(1.0)) << "n = " << n << ", t = " << s.t();
    EXPECT_EQ(s.t(), 1.0);
  }
}

// With atol = 0 a state component that is exactly 0 has error scale 0; 0/0 must not turn
// the step size into NaN and make step() loop forever. The child process is killed by an
// alarm if it hangs.
TEST(DormandPrince5Death, ZeroAbsoluteToleranceDoesNotHang) {
  EXPECT_EXIT(
      {
        alarm(5);
        StepControl ctl;
        ctl.rtol = 1e-8;
        ctl.atol = 0;
        DP5 s(Oscillator{}, {}, ctl);
        s.reset(0.0, exact(0));  // (1, 0): the second component is exactly 0
        s.step(1.0);             // any outcome, as long as it returns
        std::exit(0);
      },
      ::testing::ExitedWithCode(0), "");
}

// An unattainable tolerance makes the step size underflow: step() reports it.
TEST(DormandPrince5, StepSizeUnderflowIsReported) {
  StepControl ctl;
  ctl.rtol = 0;
  ctl.atol = 1e-150;  // no step can be that accurate, yet (y/atol)² stays finite
  DP5 s(Oscillator{}, {}, ctl);
  s.reset(0.0, exact(0));
  EXPECT_FALSE(s.step(1.0));
  EXPECT_EQ(s.t(), 0.0);
}

}  // namespace
}  // namespace softpinch
