// method = "auto" (StiffnessSwitching of stiffness_switching.hpp): dopri5's bits where the
// run is not stiff, one switch to RODAS4 where a spin viscosity makes it stiff, with the
// motion of a tight reference, and a switch back when the stiffness goes.
#include <cmath>

#include <gtest/gtest.h>

#include "softpinch/simulator.hpp"
#include "softpinch/stiffness_switching.hpp"
#include "method_checks.hpp"
#include "oscillator.hpp"
#include "test_support.hpp"

namespace softpinch {
namespace {

using test::Vec2;

SimulationOptions ten_seconds(Method method) {
  SimulationOptions opt;
  opt.t_end = 10.0;
  opt.dt_out = 0;
  opt.method = method;
  return opt;
}

// The paper's run is not stiff enough to pay for the implicit method (dopri5's stable step
// is within h_max/10 of h_max): auto is dopri5, to the bit.
TEST(StiffnessSwitching, ANonStiffRunIsDopri5ToTheBit) {
  const test::Scenario sc;
  const SimulationResult a = simulate(sc.model, sc.y0, ten_seconds(Method::automatic));
  const SimulationResult b = simulate(sc.model, sc.y0, ten_seconds(Method::dopri5));
  ASSERT_EQ(a.status, Status::held);
  EXPECT_EQ(a.method_switches, 0);
  EXPECT_EQ(a.stiff_steps, 0);
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.rhs_evaluations, b.rhs_evaluations);
  EXPECT_EQ(a.final_state, b.final_state);
}

// c_φ = 10 at rtol 1e-10: dopri5's test fires once the start's transient no longer holds
// its steps (measured t = 0.047 s), and RODAS4 takes the rest; 14,364 steps in all against
// dopri5's 125,289, reaching dopri5's state.
TEST(StiffnessSwitching, AStiffRunSwitchesOnceAndKeepsTheMotion) {
  Parameters p;
  p.c_phi = 10;
  const test::Scenario sc(p);
  const auto [a, b] = test::beside_dopri5(sc, Method::automatic, 0.5);
  ASSERT_EQ(a.status, Status::held) << a.failure_message;
  ASSERT_EQ(a.method_switches, 1);
  EXPECT_TRUE(a.recorded_switches[0].to_stiff);
  EXPECT_LT(a.recorded_switches[0].t, 0.1);
  EXPECT_GT(a.stiff_steps, 0);
  EXPECT_LT(5 * a.steps, b.steps);
  EXPECT_LT(a.max_energy_identity_error, 1e-2 * a.energy_tolerance);
  const double scale = b.final_state.cwiseAbs().maxCoeff();
  constexpr double kAgreeTol = 1e-8;  // as rodas4 alone (test_rodas4)
  EXPECT_LT((a.final_state - b.final_state).cwiseAbs().maxCoeff(), kAgreeTol * scale);
}

// y = (τ, v), τ' = 1, v' = −λ(τ) (v − cos τ) − sin τ (solution v = cos τ), with a stiffness λ
// that falls from 1e6 to 1 about τ = 1: stiff first, then not.
struct FadingStiffness {
  static double lambda(double tau) { return 1 + 1e6 / (1 + std::exp(20 * (tau - 1))); }
  static double dlambda(double tau) {
    const double e = std::exp(20 * (tau - 1));
    return -1e6 * 20 * e / ((1 + e) * (1 + e));
  }
  void operator()(double, const Vec2& y, Vec2& dy) const {
    dy[0] = 1;
    dy[1] = -lambda(y[0]) * (y[1] - std::cos(y[0])) - std::sin(y[0]);
  }
};
struct FadingStiffnessJacobian {
  void operator()(double, const Vec2& y, Eigen::Matrix2d& J) const {
    const double l = FadingStiffness::lambda(y[0]);
    J << 0, 0, -FadingStiffness::dlambda(y[0]) * (y[1] - std::cos(y[0])) - l * std::sin(y[0]) - std::cos(y[0]), -l;
  }
};

TEST(StiffnessSwitching, SwitchesBackWhenTheStiffnessGoes) {
  StepControl ctl;
  ctl.rtol = 1e-8;
  ctl.atol = 1e-10;
  ctl.h_max = 0.1;
  StiffnessSwitching<2, FadingStiffness, FadingStiffnessJacobian, test::NoProjection<Vec2>> s({}, {}, {}, ctl);
  s.reset(0.0, Vec2(0.0, 1.0));
  double worst = 0;
  while (s.t() < 20.0) {
    ASSERT_TRUE(s.step(20.0));
    worst = std::max(worst, std::abs(s.y()[1] - std::cos(s.y()[0])));
  }
  ASSERT_GE(s.switches(), 2);
  EXPECT_TRUE(s.recorded_switches()[0].to_stiff);
  EXPECT_LT(s.recorded_switches()[0].t, 1e-3);
  EXPECT_FALSE(s.recorded_switches()[1].to_stiff);
  EXPECT_GT(s.recorded_switches()[1].t, 1.0) << "back only once λ has fallen";
  EXPECT_FALSE(s.stiff_active());
  EXPECT_EQ(s.switches(), 2) << "no chattering";
  EXPECT_LT(s.accepted(), 5000) << "dopri5 alone would need λ/3.25 ≈ 3e5 steps per unit of τ";
  EXPECT_LT(worst, 1e-6);
}

}  // namespace
}  // namespace softpinch
