// y' = 1 + y², y(0) = 0, so y = tan t: the nonlinear scalar problem on which the tests of the
// higher-order steppers (test_dop853, test_rodas4) measure the orders of their steps and of
// their continuous extensions. Nonlinear, so every elementary differential of the order
// conditions is non-zero (a linear problem would test only the stability function).
#pragma once

#include <cmath>
#include <initializer_list>

#include <Eigen/Core>
#include <gtest/gtest.h>

#include "oscillator.hpp"

namespace softpinch::test {

using Vec1 = Eigen::Matrix<double, 1, 1>;

struct Riccati {
  void operator()(double, const Vec1& y, Vec1& dy) const { dy[0] = 1 + y[0] * y[0]; }
};
struct RiccatiJacobian {
  void operator()(double, const Vec1& y, Eigen::Matrix<double, 1, 1>& J) const { J(0, 0) = 2 * y[0]; }
};

// n fixed steps from y(0) = 0 to T_END for each n of NS, by the stepper MAKE(h) returns
// (made with fixed_step(h)): exactly n steps each, CHECK(s, n) on the stepper after them, and
// the global error's rate log2(e(n/2) / e(n)) within WITHIN of ORDER at every halving.
template <class Make, class Check>
void expect_global_order(Make&& make, double t_end, std::initializer_list<int> ns, double order, double within,
                         Check&& check) {
  double prev = 0;
  for (int n : ns) {
    auto s = make(t_end / n);
    s.reset(0.0, Vec1(0.0));
    expect_fixed_steps_to(s, t_end, n);
    check(s, n);
    const double err = std::abs(s.y()[0] - std::tan(t_end));
    if (prev > 0) {
      EXPECT_NEAR(std::log2(prev / err), order, within) << "n = " << n << ", error " << err;
    }
    prev = err;
  }
}

// The local error rates of one step of h = H / n from the exact y(T0), for each n of NS, by
// the stepper MAKE(h) returns, at θ = 0.3, 0.5 and 0.7: the continuous extension's at
// t0 + θ h, log2 e(n/2) / e(n), within WITHIN of INSIDE_RATE at the halvings to n ≥ INSIDE_FROM
// (the nearest to the asymptotic rate); the step end's above END_RATE at those to
// n ≤ END_UNTIL (beyond: rounding).
template <class Make>
void expect_one_step_rates(Make&& make, double t0, double H, std::initializer_list<int> ns, double inside_rate,
                           double within, int inside_from, double end_rate, int end_until) {
  for (double theta : {0.3, 0.5, 0.7}) {
    double prev = 0, prev_end = 0;
    for (int n : ns) {
      const double h = H / n;
      auto s = make(h);
      s.reset(t0, Vec1(std::tan(t0)));
      ASSERT_TRUE(s.step(1e9));
      const double t = t0 + theta * h;
      const double err = std::abs(s.interpolate(t)[0] - std::tan(t));
      const double err_end = std::abs(s.y()[0] - std::tan(t0 + h));
      if (prev > 0 && n >= inside_from) {
        EXPECT_NEAR(std::log2(prev / err), inside_rate, within) << "theta " << theta << ", n = " << n << ", error " << err;
      }
      if (prev_end > 0 && n <= end_until) {
        EXPECT_GT(std::log2(prev_end / err_end), end_rate) << "n = " << n << ", error " << err_end;
      }
      prev = err;
      prev_end = err_end;
    }
  }
}

// The stepper MAKE(h) returns, one step of h = 0.05 from the exact y(T0): its dense output
// is the step's start and end exactly at t_prev and t.
template <class Make>
void expect_dense_output_ends_at_the_step(Make&& make, double t0) {
  auto s = make(0.05);
  s.reset(t0, Vec1(std::tan(t0)));
  ASSERT_TRUE(s.step(1e9));
  EXPECT_EQ(s.interpolate(s.t())[0], s.y()[0]);
  EXPECT_EQ(s.interpolate(s.t_prev())[0], std::tan(t0));
}

}  // namespace softpinch::test
