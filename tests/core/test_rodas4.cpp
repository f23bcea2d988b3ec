// RODAS4 (Rodas4 of rodas4.hpp, method rodas4 of simulate): the orders of the steps and of
// the continuous extension on a nonlinear problem with an exact solution, L-stability on a
// problem of stiffness 1e8, the Jacobian kept across rejections; on the closed loop: the
// run's energy identity and rolling constraint at every step, agreement with dopri5 at a
// large spin viscosity where dopri5 needs a hundred times the steps, events located as
// with dopri5, bit-identical reruns.
#include <cmath>

#include <gtest/gtest.h>

#include "softpinch/integrator.hpp"
#include "softpinch/simulator.hpp"
#include "method_checks.hpp"
#include "oscillator.hpp"
#include "riccati.hpp"
#include "stiff_relaxation.hpp"
#include "test_support.hpp"

namespace softpinch {
namespace {

using test::NoProjection;
using test::Riccati;
using test::RiccatiJacobian;
using test::Vec1;
using RodasRiccati = Rodas4<1, Riccati, RiccatiJacobian, NoProjection<Vec1>>;
RodasRiccati riccati_with_step(double h) { return RodasRiccati(Riccati{}, RiccatiJacobian{}, {}, test::fixed_step(h)); }

using test::fixed_step;

// Global error at t = 1 of n fixed steps on tan t: fourth order, ×2⁴ per halving.
// Measured 4.22, 4.12 and 4.07 over n = 40 … 320 (errors 2e-8 … 4e-12); within 0.25 of 4.
// (At t = 1.4 two error terms cancel near n = 60, so the rates there are not asymptotic.)
TEST(Rodas4, StepsAreFourthOrder) {
  test::expect_global_order(riccati_with_step, 1.0, {40, 80, 160, 320}, 4.0, 0.25, [](const RodasRiccati& s, int n) {
    EXPECT_EQ(s.jacobians(), n) << "one Jacobian per step";
  });
}

// One step of h = 0.2/n from the exact y(t0), t0 = 1.0: the continuous extension's local
// error at θ is O(h⁴) (order 3), ×2⁴ per halving (measured 4.18 … 4.03 over n = 8 … 64;
// within 0.2 of 4 from n = 16); the step's end at least O(h⁵) (order 4; on this scalar
// problem the measured rate is 6.4 to 6.6).
TEST(Rodas4, DenseOutputIsThirdOrder) {
  constexpr double t0 = 1.0;
  test::expect_one_step_rates(riccati_with_step, t0, 0.2, {8, 16, 32, 64}, 4.0, 0.2, 32, 4.7, 32);
  test::expect_dense_output_ends_at_the_step(riccati_with_step, t0);
}

// Prothero–Robinson with λ = 1e8 (stiff_relaxation.hpp): an explicit method would need
// λ T / 3.3 ≈ 3e8 steps on [0, 10]; the L-stable method follows the smooth solution at its
// accuracy in a few hundred.
using ProtheroRobinson = test::Relaxation<test::ConstantStiffness>;
using ProtheroRobinsonJacobian = test::RelaxationJacobian<test::ConstantStiffness>;

// The largest error of the steps' ends and of the extension at three inner points over
// [0, 10], with steps of at most h_max.
struct StiffErrors {
  long steps = 0;
  double at_steps = 0, dense = 0;
};
StiffErrors run_prothero_robinson(double h_max) {
  StepControl ctl;
  ctl.rtol = 1e-6;
  ctl.atol = 1e-8;
  ctl.h_max = h_max;
  Rodas4<2, ProtheroRobinson, ProtheroRobinsonJacobian, NoProjection<test::Vec2>> s({}, {}, {}, ctl);
  s.reset(0.0, test::Vec2(0.0, 1.0));
  StiffErrors e;
  while (s.t() < 10.0) {
    EXPECT_TRUE(s.step(10.0));
    e.at_steps = std::max(e.at_steps, std::abs(s.y()[1] - std::cos(s.y()[0])));
    for (double theta : {0.25, 0.5, 0.75}) {
      const test::Vec2 y = s.interpolate(s.t_prev() + theta * (s.t() - s.t_prev()));
      e.dense = std::max(e.dense, std::abs(y[1] - std::cos(y[0])));
    }
  }
  e.steps = s.accepted();
  return e;
}

// Stiffly accurate: the steps' ends follow the smooth solution (measured 9e-10 with 14 steps
// of h = 1).
TEST(Rodas4, LStableOnAStiffProblem) {
  const StiffErrors e = run_prothero_robinson(1.0);
  EXPECT_LT(e.steps, 100);
  constexpr double kTol = 1e-6;  // rtol on |v| ≤ 1
  EXPECT_LT(e.at_steps, kTol);
}

// In the stiff limit the continuous extension loses an order (error O(h³), not O(h⁴); HNW II,
// §IV.7 and VI.4): measured 1.3e-2 with h = 1, 1.3e-5 with h = 0.1, and the rate 3 per
// halving here. The error estimate does not see it, so h_max is what bounds it; the
// closed loop's h_max (10 ms) keeps it far below its tolerances.
TEST(Rodas4, DenseOutputInTheStiffLimitIsSecondOrder) {
  const StiffErrors a = run_prothero_robinson(0.1), b = run_prothero_robinson(0.05);
  EXPECT_LT(a.dense, 2e-5);
  EXPECT_NEAR(std::log2(a.dense / b.dense), 3.0, 0.3) << a.dense << " then " << b.dense;
  EXPECT_LT(b.at_steps, 1e-9);
}

// A rejected step keeps the Jacobian (only h changes: one more factorisation, no Jacobian).
TEST(Rodas4, KeepsTheJacobianAcrossRejections) {
  StepControl ctl;
  ctl.rtol = 1e-10;
  ctl.atol = 1e-12;
  ctl.h_initial = 0.5;  // far too large: rejected first
  ctl.h_max = 1.0;
  RodasRiccati s(Riccati{}, RiccatiJacobian{}, {}, ctl);
  s.reset(0.0, Vec1(0.0));
  ASSERT_TRUE(s.step(1.4));
  EXPECT_GT(s.rejected(), 0);
  EXPECT_EQ(s.jacobians(), 1);
  EXPECT_EQ(s.decompositions(), s.rejected() + 1);
  while (s.t() < 1.4) ASSERT_TRUE(s.step(1.4));
  EXPECT_EQ(s.jacobians(), s.accepted());
  EXPECT_NEAR(s.y()[0], std::tan(1.4), 1e-7);  // tan 1.4 = 5.8: rtol 1e-10 on a global error
}

// ---- On the closed loop ----------------------------------------------------------------

using test::expect_healthy_samples;
using test::run;
using test::run_with;

TEST(Rodas4Simulation, PaperRunIsHealthy) {
  const test::Scenario sc;
  expect_healthy_samples(sc, run(sc.model, sc.y0, run_with(Method::rodas4, 6.0, 0.01)), 6.0);
}

TEST(Rodas4Simulation, UndampedTenSecondsAreHealthy) {
  Parameters p;
  p.c_phi = 0;
  const test::Scenario sc(p, PoseSpec{}, Vec5<double>(0, 0, 0, 0, 5.0));
  expect_healthy_samples(sc, run(sc.model, sc.y0, run_with(Method::rodas4, 10.0, 0.01)), 10.0);
}

// c_φ = 10 makes the spin rate's own time constant I/c_φ tiny: dopri5 takes its
// stability-limited steps (126,571 here), rodas4 the steps the motion needs at rtol 1e-10
// (3,753), and both reach the same state.
TEST(Rodas4Simulation, AStiffSpinViscosityInFewStepsAndTheSameMotion) {
  test::expect_stiff_viscosity_as_dopri5(Method::rodas4, 20);
}

TEST(Rodas4Simulation, AnyLargeSpinViscosityRuns) { test::expect_huge_viscosity_runs(Method::rodas4, 5000); }

TEST(Rodas4Simulation, RerunsAreBitIdentical) { test::expect_bit_identical_reruns(Method::rodas4); }

// Events located on the third-order extension: at rtol 1e-8 it is accurate to about 1e-8 of
// the motion over a step, so the event times agree with dopri5's to 1e-8 s.
constexpr double kEventTimeTol = 1e-8;

TEST(Rodas4Simulation, PastRimIsLocated) { test::expect_past_rim_as_dopri5(Method::rodas4, kEventTimeTol); }

TEST(Rodas4Simulation, ContactLostIsLocated) { test::expect_contact_lost_as_dopri5(Method::rodas4, kEventTimeTol); }

}  // namespace
}  // namespace softpinch
