// method = "auto" (StiffnessSwitching of stiffness_switching.hpp): dopri5's bits where the
// run is not stiff, one switch to RODAS4 where a spin viscosity makes it stiff, with the
// motion of a tight reference, ROS34PW2 where the steps are held at h_max (after RODAS4 or
// after dopri5), and a switch back when the stiffness goes.
#include <cmath>
#include <utility>

#include <gtest/gtest.h>

#include "softpinch/simulator.hpp"
#include "softpinch/stiffness_switching.hpp"
#include "method_checks.hpp"
#include "oscillator.hpp"
#include "stiff_relaxation.hpp"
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

// The tight reference of a 10 s run: METHOD at RTOL, atol 1e-15, h_max 1 ms.
SimulationResult reference_run(const test::Scenario& sc, Method method, double rtol) {
  SimulationOptions ref = ten_seconds(method);
  ref.control.rtol = rtol;
  ref.control.atol = 1e-15;
  ref.control.h_max = 1e-3;
  return simulate(sc.model, sc.y0, ref);
}

// The undamped run is never stiff (its steps are set by accuracy: 13,549 for 10 s), and the
// paper's is not before its steps reach h_max (4.52 s): auto is dopri5 there, to the bit.
TEST(StiffnessSwitching, ANonStiffRunIsDopri5ToTheBit) {
  Parameters undamped;
  undamped.c_phi = 0;
  for (const auto& [p, t_end] : {std::pair{undamped, 10.0}, std::pair{Parameters{}, 4.0}}) {
    const test::Scenario sc(p);
    SimulationOptions opt = ten_seconds(Method::automatic);
    opt.t_end = t_end;
    const SimulationResult a = simulate(sc.model, sc.y0, opt);
    opt.method = Method::dopri5;
    const SimulationResult b = simulate(sc.model, sc.y0, opt);
    ASSERT_EQ(a.status, Status::held);
    EXPECT_EQ(a.method_switches, 0);
    EXPECT_EQ(a.stiff_steps + a.ros34pw2_steps, 0);
    EXPECT_EQ(a.steps, b.steps);
    EXPECT_EQ(a.rhs_evaluations, b.rhs_evaluations);
    EXPECT_EQ(a.final_state, b.final_state);
  }
}

// The paper's 10 s: from 4.52 s dopri5 is held by its stability boundary at 8.5 ms, near
// h_max = 10 ms, and ROS34PW2 takes h_max at the cost of a dopri5 step. Measured: 549
// ROS34PW2 steps against dopri5's 630 over the same stretch, no rejection, and the final
// state 6.6e-14 of its largest component off the reference (dopri5 alone: 2.0e-11).
TEST(StiffnessSwitching, StepsHeldAtHMaxGoToTheWMethod) {
  const test::Scenario sc;
  const SimulationResult a = simulate(sc.model, sc.y0, ten_seconds(Method::automatic));
  const SimulationResult b = simulate(sc.model, sc.y0, ten_seconds(Method::dopri5));
  ASSERT_EQ(a.status, Status::held) << a.failure_message;
  ASSERT_EQ(a.method_switches, 1);
  EXPECT_EQ(a.recorded_switches[0].to, AutoMethod::ros34pw2);
  EXPECT_GT(a.recorded_switches[0].t, 4.0);
  EXPECT_EQ(a.stiff_steps, 0);
  const double held = 10.0 - a.recorded_switches[0].t;
  EXPECT_NEAR(static_cast<double>(a.ros34pw2_steps), held / 0.01, 2) << "every step at h_max";
  EXPECT_LT(a.steps, b.steps);
  const SimulationResult c = reference_run(sc, Method::dop853, 1e-13);
  const double scale = c.final_state.cwiseAbs().maxCoeff();
  EXPECT_LT((a.final_state - c.final_state).cwiseAbs().maxCoeff(),
            (b.final_state - c.final_state).cwiseAbs().maxCoeff() + 1e-12 * scale)
      << "no less accurate than dopri5";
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
  EXPECT_EQ(a.recorded_switches[0].to, AutoMethod::rodas4);
  EXPECT_LT(a.recorded_switches[0].t, 0.1);
  EXPECT_GT(a.stiff_steps, 0);
  EXPECT_LT(5 * a.steps, b.steps);
  EXPECT_LT(a.max_energy_identity_error, 1e-2 * a.energy_tolerance);
  const double scale = b.final_state.cwiseAbs().maxCoeff();
  constexpr double kAgreeTol = 1e-8;  // as rodas4 alone (test_rodas4)
  EXPECT_LT((a.final_state - b.final_state).cwiseAbs().maxCoeff(), kAgreeTol * scale);
}

// c_φ = 10, the paper's 10 s: RODAS4 through the transient, and once its steps have room
// beyond h_max, ROS34PW2 at h_max with RODAS4's last Jacobian.
// Measured: the hand-over at 1.92 s, 1,281 RODAS4 and 804 ROS34PW2 steps against 2,116 for
// RODAS4 alone; the final state 2.6e-13 of its largest component off the reference
// (RODAS4 alone: 2.2e-13).
TEST(StiffnessSwitching, AStiffRunEndsWithTheWMethodAtHMax) {
  Parameters p;
  p.c_phi = 10;
  const test::Scenario sc(p);
  const SimulationResult a = simulate(sc.model, sc.y0, ten_seconds(Method::automatic));
  const SimulationResult b = simulate(sc.model, sc.y0, ten_seconds(Method::rodas4));
  ASSERT_EQ(a.status, Status::held) << a.failure_message;
  ASSERT_GE(a.method_switches, 2);
  EXPECT_EQ(a.recorded_switches[0].to, AutoMethod::rodas4);
  EXPECT_EQ(a.recorded_switches[1].to, AutoMethod::ros34pw2);
  EXPECT_EQ(a.recorded_switches[a.method_switches - 1].to, AutoMethod::ros34pw2);
  EXPECT_GT(a.ros34pw2_steps, 500);
  EXPECT_LT(a.stiff_steps, b.steps - 500);
  EXPECT_LT(a.max_energy_identity_error, 1e-2 * a.energy_tolerance);
  const SimulationResult c = reference_run(sc, Method::rodas4, 1e-12);
  const double scale = c.final_state.cwiseAbs().maxCoeff();
  constexpr double kAgreeTol = 1e-11;  // some 40 × either's distance
  EXPECT_LT((a.final_state - c.final_state).cwiseAbs().maxCoeff(), kAgreeTol * scale);
  EXPECT_LT((b.final_state - c.final_state).cwiseAbs().maxCoeff(), kAgreeTol * scale);
}

// A stiffness λ that falls from 1e6 to 1 about τ = 1 on Prothero–Robinson's problem
// (stiff_relaxation.hpp): stiff first, then not.
struct FadingStiffness {
  static double lambda(double tau) { return 1 + 1e6 / (1 + std::exp(20 * (tau - 1))); }
  static double dlambda(double tau) {
    const double e = std::exp(20 * (tau - 1));
    return -1e6 * 20 * e / ((1 + e) * (1 + e));
  }
};

TEST(StiffnessSwitching, SwitchesBackWhenTheStiffnessGoes) {
  StepControl ctl;
  ctl.rtol = 1e-8;
  ctl.atol = 1e-10;
  ctl.h_max = 0.1;
  StiffnessSwitching<2, test::Relaxation<FadingStiffness>, test::RelaxationJacobian<FadingStiffness>,
                     test::NoProjection<Vec2>>
      s({}, {}, {}, ctl);
  s.reset(0.0, Vec2(0.0, 1.0));
  double worst = 0;
  while (s.t() < 20.0) {
    ASSERT_TRUE(s.step(20.0));
    worst = std::max(worst, std::abs(s.y()[1] - std::cos(s.y()[0])));
  }
  ASSERT_GE(s.switches(), 2);
  EXPECT_EQ(s.recorded_switches()[0].to, AutoMethod::rodas4);
  EXPECT_LT(s.recorded_switches()[0].t, 1e-3);
  EXPECT_EQ(s.recorded_switches()[1].to, AutoMethod::dopri5);
  EXPECT_GT(s.recorded_switches()[1].t, 1.0) << "back only once λ has fallen";
  EXPECT_FALSE(s.stiff_active());
  EXPECT_EQ(s.switches(), 2) << "no chattering";
  EXPECT_LT(s.accepted(), 5000) << "dopri5 alone would need λ/3.25 ≈ 3e5 steps per unit of τ";
  EXPECT_LT(worst, 1e-6);
}

}  // namespace
}  // namespace softpinch
