// The harmonic oscillator y' = A y, A = [[0, 1], [−ω², 0]], ω = 2π: the exact solution the
// integrator tests measure a stepper's steps and dense output against, and the checks every
// embedded Runge–Kutta pair passes alike.
#pragma once

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numbers>

#include <Eigen/Core>
#include <gtest/gtest.h>

#include "softpinch/integrator.hpp"

namespace softpinch::test {

using Vec2 = Eigen::Vector2d;
inline constexpr double kOmega = 2 * std::numbers::pi;  // period 1 s

struct Oscillator {
  void operator()(double, const Vec2& y, Vec2& dy) const { dy = Vec2(y[1], -kOmega * kOmega * y[0]); }
};
template <class V>
struct NoProjection {
  void operator()(V&) const {}
};

inline Vec2 exact(double t) { return Vec2(std::cos(kOmega * t), -kOmega * std::sin(kOmega * t)); }
// Error scaled per component (y1 ~ 1, y2 ~ ω).
inline double scaled_error(const Vec2& y, double t) {
  const Vec2 e = y - exact(t);
  return std::max(std::abs(e[0]), std::abs(e[1]) / kOmega);
}

// Largest error at the step ends and inside the steps (dense output at 9 points each).
struct Errors {
  double at_steps = 0, dense = 0;
  long steps = 0;
};
// The stepper S from the exact y(0) to T_END, every step and 9 dense points of each checked.
template <class Stepper>
Errors run_oscillator(Stepper& s, double t_end) {
  Errors e;
  s.reset(0.0, exact(0));
  while (s.t() < t_end) {
    EXPECT_TRUE(s.step(t_end));
    e.at_steps = std::max(e.at_steps, scaled_error(s.y(), s.t()));
    for (int j = 1; j < 10; ++j) {
      const double t = s.t_prev() + 0.1 * j * (s.t() - s.t_prev());
      e.dense = std::max(e.dense, scaled_error(s.interpolate(t), t));
    }
    ++e.steps;
  }
  EXPECT_EQ(s.t(), t_end) << "the last step lands on t_end exactly";
  return e;
}

// Three periods of the oscillator at rtol 1e-10 by an adaptive STEPPER (of that problem):
// 1e-9 bounds the error at the step ends and inside the steps, more than MIN_STEPS steps
// show the control at work, and the dense output reproduces the steps' end points.
template <class Stepper>
void expect_accurate_adaptive_run(long min_steps) {
  StepControl ctl;
  ctl.rtol = 1e-10;
  ctl.atol = 1e-12;
  ctl.h_max = 1.0;
  Stepper s(Oscillator{}, {}, ctl);
  const Errors e = run_oscillator(s, 3.0);
  constexpr double kGlobalTol = 1e-9;
  EXPECT_LT(e.at_steps, kGlobalTol);
  EXPECT_LT(e.dense, kGlobalTol);
  EXPECT_GT(e.steps, min_steps) << "the step control did work";
  EXPECT_EQ(s.interpolate(s.t()), s.y());
  constexpr double kEndPointTol = 1e-14;  // θ = 0: rounding of O(ω) = O(6) numbers
  EXPECT_LT((s.interpolate(s.t_prev()) - s.y_prev()).cwiseAbs().maxCoeff(), kEndPointTol);
}

// A step of h fixed: h_initial = h_max = h, and a tolerance loose enough to accept it.
inline StepControl fixed_step(double h) {
  StepControl ctl;
  ctl.rtol = ctl.atol = 1e6;
  ctl.h_initial = ctl.h_max = h;
  return ctl;
}

// S (made with fixed_step(t_end / n)) from its start to t_end: exactly n steps, none rejected.
template <class Stepper>
void expect_fixed_steps_to(Stepper& s, double t_end, long n) {
  long steps = 0;
  while (s.t() < t_end) {
    ASSERT_TRUE(s.step(t_end));
    ++steps;
  }
  EXPECT_EQ(steps, n);
  EXPECT_EQ(s.rejected(), 0);
}

// Checks every embedded pair of integrator.hpp passes the same way (dopri5: test_integrator,
// dop853: test_dop853).

// Steps of 1/n, n = 7, 10, 80, do not add up to 1 exactly (ten of 0.1 end at
// 0.99999999999999989): the run must still end exactly at t_limit rather than attempt a
// ~1e-16 s step below h_min (reported as a step-size underflow).
template <class Stepper>
void expect_last_step_after_rounding_shortfall() {
  for (int n : {7, 10, 80}) {
    Stepper s(Oscillator{}, {}, fixed_step(1.0 / n));
    s.reset(0.0, exact(0));
    for (int k = 0; k < n + 1 && s.t() < 1.0; ++k) ASSERT_TRUE(s.step(1.0)) << "n = " << n << ", t = " << s.t();
    EXPECT_EQ(s.t(), 1.0);
  }
}

// With atol = 0 a state component that is exactly 0 has error scale 0; 0/0 must not turn
// the step size into NaN and make step() loop forever. The child process is killed by an
// alarm if it hangs.
template <class Stepper>
void expect_zero_absolute_tolerance_returns() {
  EXPECT_EXIT(
      {
        alarm(5);
        StepControl ctl;
        ctl.rtol = 1e-8;
        ctl.atol = 0;
        Stepper s(Oscillator{}, {}, ctl);
        s.reset(0.0, exact(0));  // (1, 0): the second component is exactly 0
        s.step(1.0);             // any outcome, as long as it returns
        std::exit(0);
      },
      ::testing::ExitedWithCode(0), "");
}

// An unattainable tolerance makes the step size underflow: step() reports it and stays put.
template <class Stepper>
void expect_step_size_underflow_reported() {
  StepControl ctl;
  ctl.rtol = 0;
  ctl.atol = 1e-150;  // no step can be that accurate, yet (y/atol)² stays finite
  Stepper s(Oscillator{}, {}, ctl);
  s.reset(0.0, exact(0));
  EXPECT_FALSE(s.step(1.0));
  EXPECT_EQ(s.t(), 0.0);
}

// The caller's projection runs after every accepted step: METHOD<2, Rhs, Project> on the
// rotation y' = (−y2, y1), loose (rtol 1e-3: without the projection |y| would drift by ~1e-4),
// each state put back on the unit circle.
template <template <int, class, class> class Method>
void expect_projection_after_each_step() {
  struct Rotation {
    void operator()(double, const Vec2& y, Vec2& dy) const { dy = Vec2(-y[1], y[0]); }
  };
  struct ToUnitCircle {
    void operator()(Vec2& y) const { y.normalize(); }
  };
  StepControl ctl;
  ctl.rtol = 1e-3;
  Method<2, Rotation, ToUnitCircle> s(Rotation{}, {}, ctl);
  constexpr double kNormTol = 1e-15;  // |y| after normalize(): rounding
  s.reset(0.0, Vec2(1, 0));
  while (s.t() < 5.0) {
    ASSERT_TRUE(s.step(5.0));
    EXPECT_NEAR(s.y().norm(), 1.0, kNormTol);
  }
  constexpr double kLooseTol = 1e-2;  // still the right solution at rtol 1e-3
  EXPECT_NEAR(s.y()[0], std::cos(5.0), kLooseTol);
}

}  // namespace softpinch::test
