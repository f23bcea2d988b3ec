// Dormand–Prince 8(5,3) (DormandPrince853 of dop853.hpp, method dop853 of simulate):
// orders of the steps and of the continuous extension on a nonlinear problem with an exact
// solution, adaptive accuracy and step control on the harmonic oscillator, FSAL and the
// cost of the dense output; on the closed loop: the run's energy identity and rolling
// constraint at every step, agreement with dopri5, events located as precisely as with
// dopri5, bit-identical reruns.
#include <cmath>
#include <cstdlib>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "softpinch/integrator.hpp"
#include "softpinch/observables.hpp"
#include "softpinch/simulator.hpp"
#include "method_checks.hpp"
#include "oscillator.hpp"
#include "riccati.hpp"
#include "test_support.hpp"

namespace softpinch {
namespace {

using test::NoProjection;
using test::Riccati;
using test::Vec1;
using test::Vec2;
using DP8Riccati = DormandPrince853<1, Riccati, NoProjection<Vec1>>;
DP8Riccati riccati_with_step(double h) { return DP8Riccati(Riccati{}, {}, test::fixed_step(h)); }

using test::exact;
using test::kOmega;
using test::Oscillator;
using test::scaled_error;
using DP8 = DormandPrince853<2, Oscillator, NoProjection<Vec2>>;

using test::fixed_step;

// Global error at t = 1.4 of n fixed steps on tan t (tan 1.4 = 5.8): eighth order, ×2⁸
// per halving. Measured 7.67 and 7.92 over n = 20 … 80 (the errors 1e-7 … 2e-12, above
// rounding); within 0.4 of 8.
TEST(DormandPrince853, StepsAreEighthOrder) {
  test::expect_global_order(riccati_with_step, 1.4, {20, 40, 80}, 8.0, 0.4, [](const DP8Riccati&, int) {});
}

// The continuous extension, one step of h = 0.25/n from the exact y(t0), t0 = 1.2: its
// local error at θ is O(h⁸) (order 7), so ×2⁸ per halving (errors 2e-6 … 4e-14 over
// n = 2 … 16, the rate falling towards 8 as h does): from n = 8 to 16 within 0.4 of 8. The
// step's own end is more accurate still (local order ≥ 9: O(h⁹), order 8): above ×2^8.7 up
// to n = 8 (n = 16: rounding).
TEST(DormandPrince853, DenseOutputIsSeventhOrder) {
  test::expect_one_step_rates(riccati_with_step, 1.2, 0.25, {2, 4, 8, 16}, 8.0, 0.4, 16, 8.7, 8);
}

using test::Errors;
Errors run_oscillator(DP8& s, double t_end) { return test::run_oscillator(s, t_end); }

// Three periods at rtol 1e-10, the same bounds as dopri5's test.
TEST(DormandPrince853, AdaptiveStepsAndDenseOutputAreAccurate) { test::expect_accurate_adaptive_run<DP8>(10); }

TEST(DormandPrince853, ErrorFollowsTheTolerance) {
  double prev = 0;
  long prev_steps = 0;
  for (double rtol : {1e-6, 1e-8, 1e-10}) {
    StepControl ctl;
    ctl.rtol = rtol;
    ctl.atol = rtol * 1e-2;
    ctl.h_max = 1.0;
    DP8 s(Oscillator{}, {}, ctl);
    const Errors e = run_oscillator(s, 2.0);
    constexpr double kMinGain = 30;  // 100× tighter: ~100× smaller; require 30×, as dopri5's test
    if (prev > 0) {
      EXPECT_GT(prev, kMinGain * e.dense) << "rtol " << rtol;
      // Eighth order: 100× tighter costs about 100^(1/8) = 1.8× the steps, dopri5 100^(1/5) = 2.5×.
      EXPECT_LT(e.steps, 2.5 * prev_steps) << "rtol " << rtol;
    }
    prev = e.dense;
    prev_steps = e.steps;
  }
}

// FSAL: 12 evaluations per accepted step and 11 per rejected one, plus 2 at the start
// (f(y0) and the starting-step probe); the continuous extension adds 3, once per step,
// and only when asked for. Asking does not change the steps.
TEST(DormandPrince853, FsalAndTheCostOfTheDenseOutput) {
  StepControl ctl;
  ctl.rtol = 1e-9;
  ctl.atol = 1e-11;
  ctl.h_max = 1.0;
  DP8 plain(Oscillator{}, {}, ctl), dense(Oscillator{}, {}, ctl);
  plain.reset(0.0, exact(0));
  dense.reset(0.0, exact(0));
  long sampled = 0;
  while (plain.t() < 2.0) {
    ASSERT_TRUE(plain.step(2.0));
    ASSERT_TRUE(dense.step(2.0));
    for (int j = 1; j < 4; ++j) dense.interpolate(dense.t_prev() + 0.25 * j * (dense.t() - dense.t_prev()));
    ++sampled;
    EXPECT_EQ(plain.y(), dense.y());
    EXPECT_EQ(plain.t(), dense.t());
  }
  EXPECT_EQ(plain.evaluations(), 2 + 12 * plain.accepted() + 11 * plain.rejected());
  EXPECT_EQ(dense.evaluations(), plain.evaluations() + 3 * sampled);
}

TEST(DormandPrince853, ProjectionAppliesAfterEachStep) { test::expect_projection_after_each_step<DormandPrince853>(); }

TEST(DormandPrince853, LastStepAfterRoundingShortfall) { test::expect_last_step_after_rounding_shortfall<DP8>(); }

TEST(DormandPrince853Death, ZeroAbsoluteToleranceDoesNotHang) { test::expect_zero_absolute_tolerance_returns<DP8>(); }

TEST(DormandPrince853, StepSizeUnderflowIsReported) { test::expect_step_size_underflow_reported<DP8>(); }

// ---- On the closed loop ----------------------------------------------------------------

using test::expect_healthy_samples;
using test::run;
using test::Sampled;
SimulationOptions dop853(double t_end, double dt_out) { return test::run_with(Method::dop853, t_end, dt_out); }

TEST(Dop853Simulation, PaperRunIsHealthy) {
  const test::Scenario sc;
  expect_healthy_samples(sc, run(sc.model, sc.y0, dop853(6.0, 0.01)), 6.0);
}

TEST(Dop853Simulation, UndampedTenSecondsAreHealthy) {
  Parameters p;
  p.c_phi = 0;
  const test::Scenario sc(p, PoseSpec{}, Vec5<double>(0, 0, 0, 0, 5.0));
  expect_healthy_samples(sc, run(sc.model, sc.y0, dop853(10.0, 0.01)), 10.0);
}

// The same motion as dopri5's: at rtol 1e-11 both are within ~1e-10 of the solution.
TEST(Dop853Simulation, AgreesWithDormandPrince5) {
  const test::Scenario sc(Parameters{}, PoseSpec{}, Vec5<double>(0.3, -0.2, 0.1, 0.002, 0.5));
  SimulationOptions opt = dop853(1.0, 0);
  opt.control.rtol = 1e-11;
  opt.control.atol = 1e-13;
  const SimulationResult a = simulate(sc.model, sc.y0, opt);
  opt.method = Method::dopri5;
  const SimulationResult b = simulate(sc.model, sc.y0, opt);
  ASSERT_EQ(a.status, Status::held);
  ASSERT_EQ(b.status, Status::held);
  EXPECT_LT(a.rhs_evaluations, b.rhs_evaluations) << "eighth order is cheaper at rtol 1e-11";
  const double scale = b.final_state.cwiseAbs().maxCoeff();
  constexpr double kAgreeTol = 1e-8;  // relative to the largest component; rtol 1e-11 over 1 s
  EXPECT_LT((a.final_state - b.final_state).cwiseAbs().maxCoeff(), kAgreeTol * scale);
}

TEST(Dop853Simulation, RerunsAreBitIdentical) {
  const test::Scenario sc(Parameters{}, PoseSpec{}, Vec5<double>(0.3, -0.2, 0.1, 0.002, 0.5));
  const SimulationOptions opt = dop853(0.5, 0.005);
  const Sampled a = run(sc.model, sc.y0, opt);
  const Sampled b = run(sc.model, sc.y0, opt);
  ASSERT_EQ(a.result.status, Status::held);
  EXPECT_EQ(a.result.final_state, b.result.final_state);
  EXPECT_EQ(a.result.steps, b.result.steps);
  EXPECT_EQ(a.t, b.t);
  for (size_t k = 0; k < a.y.size(); ++k) EXPECT_EQ(a.y[k], b.y[k]) << "sample " << k;
  // Sampling does not change the steps: the end state is that of a run with no samples.
  SimulationOptions quiet = opt;
  quiet.dt_out = 0;
  const SimulationResult c = simulate(sc.model, sc.y0, quiet);
  EXPECT_EQ(c.final_state, a.result.final_state);
  EXPECT_EQ(c.steps, a.result.steps);
  EXPECT_LT(c.rhs_evaluations, a.result.rhs_evaluations) << "the extension's stages only when sampled";
}

// Events with dop853 located to within the same 1e-9 s as dopri5's own convergence test.
void expect_event_as_dopri5(const test::Scenario& sc, Status expected) {
  constexpr double kEventTimeTol = 1e-9;
  test::expect_event_as_dopri5(sc, expected, Method::dop853, kEventTimeTol);
}

TEST(Dop853Simulation, PastRimIsLocated) {
  PoseSpec spec;
  spec.dY = -4e-3;
  expect_event_as_dopri5(test::Scenario(Parameters{}, spec), Status::past_rim);
}

TEST(Dop853Simulation, OffFaceIsLocated) {
  PoseSpec spec;
  spec.mean_Z = 0.0145;
  expect_event_as_dopri5(test::Scenario(Parameters{}, spec), Status::off_face);
}

TEST(Dop853Simulation, ContactLostIsLocated) {
  expect_event_as_dopri5(test::Scenario(Parameters{}, PoseSpec{}, Vec5<double>(30.0, 0, 0, 0, 0)),
                         Status::contact_lost);
}

}  // namespace
}  // namespace softpinch
