// The run's own checks (docs/model-notes.md, "A run's own checks"): a run whose numerics
// fail ends as integration_failed with the check named, where it was caught, instead of
// as held or as a grasp failure; healthy runs are never flagged; the summary's maxima
// cover every state of the run, the event state and the failing state included.
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "softpinch/observables.hpp"
#include "softpinch/simulator.hpp"
#include "test_support.hpp"

namespace softpinch {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

using test::run;
using test::Sampled;

// E, |E − E(0) + ∫D| and |A v|_∞ of a state, from observe() (independent of the checks' code).
struct Measured {
  double energy, identity, residual;
};
Measured measure(const Model& m, const StateVector<double>& y, const SimulationResult& r,
                 const StateVector<double>& y0) {
  Workspace<double> ws;
  const Observables o = observe(m, y, ws);
  const double dissipated = y[StateIndex::dissipated] - y0[StateIndex::dissipated];
  return {o.energy, std::abs(o.energy - r.energy_initial + dissipated), o.constraint_residual};
}

void expect_healthy(const SimulationResult& r, double t_end) {
  EXPECT_EQ(status_name(r.status), "held") << r.failure_message;
  EXPECT_EQ(check_name(r.failed_check), "none");
  EXPECT_TRUE(r.failure_message.empty());
  EXPECT_EQ(r.t_end, t_end);
  // Healthy runs lie far inside the tolerances (measured: ≤ 2e-4 of the energy tolerance,
  // ≤ 3e-14 of the terms' size for A v; see model-notes.md).
  constexpr double kInside = 1e-2;
  EXPECT_LT(r.max_energy_identity_error, kInside * r.energy_tolerance);
  EXPECT_LT(r.max_energy_increase, kInside * r.energy_tolerance);
  EXPECT_GT(r.energy_tolerance, 0);
  EXPECT_GT(r.constraint_tolerance, 0);
}

// ---- Blow-ups are integration failures, caught where they happen --------------------------

// The paper's run by RK4 with step DT, sampled every DT_OUT.
SimulationOptions rk4_options(double dt, double dt_out) {
  SimulationOptions opt;
  opt.method = Method::rk4;
  opt.dt_fixed = dt;
  opt.dt_out = dt_out;
  return opt;
}

// RK4 with a 0.5 s step from the paper's pose: E reaches ~1e45 J in the first step, whose
// end is also past the physical boundary. That is an integration failure at t = 0.5, not
// contact_lost, and the summary's maxima show it.
TEST(SimulatorChecks, Rk4BlowUpIsAnIntegrationFailure) {
  const test::Scenario sc;
  const Sampled s = run(sc.model, sc.y0, rk4_options(0.5, 0.002));
  const SimulationResult& r = s.result;
  ASSERT_EQ(status_name(r.status), "integration_failed");
  EXPECT_EQ(check_name(r.failed_check), "energy_identity");
  EXPECT_NE(r.failure_message.find("tolerance"), std::string::npos) << r.failure_message;
  EXPECT_EQ(r.t_end, 0.5) << "caught at the end of the first step";
  EXPECT_EQ(r.steps, 1);
  EXPECT_GT(r.energy_identity_error, 1e6 * r.energy_tolerance);
  // The maxima include the failing state: it is the final state.
  const Measured f = measure(sc.model, r.final_state, r, sc.y0);
  EXPECT_GE(r.max_energy_identity_error, 0.999 * f.identity);
  EXPECT_GE(r.max_energy_increase, 0.999 * (f.energy - r.energy_initial));
  EXPECT_GE(r.max_constraint_residual, f.residual);
  EXPECT_GT(r.max_constraint_residual, 1.0) << "|A v| grows with the velocities' size";
  // The samples stop at the last checked state (t = 0); the failed step is not sampled.
  ASSERT_EQ(s.t.size(), 1u);
  EXPECT_EQ(s.t[0], 0.0);
}

// Past RK4's stability limit (|λ| h ≈ 3.4 with the tips' |λ| ≈ 336/s; the limit is ≈ 2.8)
// the step no longer holds the energy: the run used to end as contact_lost at t = 0.035 s after E had risen by
// 40 % of E(0). The identity check stops it first, while the grasp is still physical.
TEST(SimulatorChecks, Rk4InstabilityIsCaughtBeforeASpuriousEvent) {
  const test::Scenario sc;
  SimulationOptions opt = rk4_options(0.01, 0.01);
  const Sampled s = run(sc.model, sc.y0, opt);
  const SimulationResult& r = s.result;
  ASSERT_EQ(status_name(r.status), "integration_failed");
  EXPECT_EQ(check_name(r.failed_check), "energy_identity");
  EXPECT_LT(r.t_end, 0.035);
  EXPECT_GT(r.energy_identity_error, r.energy_tolerance);
  // The same run with the checks off ends in a grasp failure: the check did the stopping.
  opt.energy_tolerance = kInf;
  const SimulationResult unchecked = simulate(sc.model, sc.y0, opt);
  EXPECT_EQ(status_name(unchecked.status), "contact_lost");
  EXPECT_GT(unchecked.t_end, r.t_end);
  // Every sample passed the checks and lies before the failure.
  ASSERT_FALSE(s.t.empty());
  for (size_t k = 0; k < s.t.size(); ++k) {
    EXPECT_LT(s.t[k], r.t_end);
    EXPECT_LE(measure(sc.model, s.y[k], r, sc.y0).identity, r.energy_tolerance) << "t = " << s.t[k];
  }
}

// A loose Dormand–Prince tolerance on the undamped loop: energy drifts up by integration
// error until the contact rolls past the rim, a grasp failure that is not in the model.
TEST(SimulatorChecks, DriftAtALooseToleranceIsCaught) {
  Parameters p;
  p.c_phi = p.c1 = p.c2 = p.c20 = p.c_delta1 = p.c_delta2 = 0;
  const test::Scenario sc(p);
  SimulationOptions opt = test::sim_options(10, 0);
  opt.control.rtol = 1e-2;
  const SimulationResult r = simulate(sc.model, sc.y0, opt);
  ASSERT_EQ(status_name(r.status), "integration_failed");
  EXPECT_EQ(check_name(r.failed_check), "energy_identity");
  opt.energy_tolerance = kInf;
  EXPECT_EQ(status_name(simulate(sc.model, sc.y0, opt).status), "past_rim") << "without the check";
}

// ---- Non-finite states ---------------------------------------------------------------------

TEST(SimulatorChecks, NonFiniteInitialStateIsAStatus) {
  const test::Scenario sc;
  StateVector<double> y = sc.y0;
  y[StateIndex::x + 1] = std::numeric_limits<double>::quiet_NaN();
  const Sampled s = run(sc.model, y, SimulationOptions{});
  EXPECT_EQ(status_name(s.result.status), "integration_failed");
  EXPECT_EQ(check_name(s.result.failed_check), "non_finite_state");
  EXPECT_NE(s.result.failure_message.find("component 4"), std::string::npos) << s.result.failure_message;
  EXPECT_EQ(s.result.t_end, 0.0);
  EXPECT_EQ(s.result.steps, 0);
  EXPECT_TRUE(s.t.empty()) << "a non-finite state is never sampled";
  EXPECT_TRUE(std::isnan(s.result.max_energy_identity_error));
}

// A zero quaternion has no rotation: R = quat/|quat| is 0/0.
TEST(SimulatorChecks, ZeroQuaternionIsANonFiniteState) {
  const test::Scenario sc;
  StateVector<double> y = sc.y0;
  y.segment<4>(StateIndex::quat).setZero();
  const SimulationResult r = simulate(sc.model, y, SimulationOptions{});
  EXPECT_EQ(status_name(r.status), "integration_failed");
  EXPECT_EQ(check_name(r.failed_check), "non_finite_state");
  EXPECT_EQ(r.t_end, 0.0);
}

// A spin of 1e100 rad/s: E ≈ 1e195 J is finite at t = 0, the first step overflows.
TEST(SimulatorChecks, OverflowInAStepIsANonFiniteState) {
  const test::Scenario sc(Parameters{}, PoseSpec{}, Vec5<double>(0, 0, 0, 0, 1e100));
  SimulationOptions opt;
  opt.method = Method::rk4;
  opt.t_end = 0.01;
  const SimulationResult r = simulate(sc.model, sc.y0, opt);
  ASSERT_EQ(status_name(r.status), "integration_failed");
  EXPECT_EQ(check_name(r.failed_check), "non_finite_state");
  EXPECT_EQ(r.t_end, opt.dt_fixed);
  EXPECT_EQ(r.steps, 1);
  EXPECT_FALSE(r.final_state.allFinite());
}

// ---- Every check can fire ------------------------------------------------------------------

TEST(SimulatorChecks, FirstFailedCheckNamesEachCheck) {
  StateCheck s;
  s.energy = 1.0;
  s.dissipated = 0.25;
  s.constraint_ratio = 1e-16;
  // E(0) = 1.25: the identity holds exactly; E(0) = 1.3 breaks it by 0.05.
  EXPECT_EQ(first_failed_check(s, 1.25, 1.0, 1e-3, 1e-10, true), Check::none);
  EXPECT_EQ(first_failed_check(s, 1.3, 1.0, 1e-3, 1e-10, true), Check::energy_identity);
  EXPECT_EQ(first_failed_check(s, 1.3, 1.0, 0.1, 1e-10, true), Check::none);
  // A rise of 0.01 above the running minimum 0.99.
  EXPECT_EQ(first_failed_check(s, 1.25, 0.99, 1e-3, 1e-10, true), Check::energy_increase);
  EXPECT_EQ(first_failed_check(s, 1.25, 0.99, 1e-3, 1e-10, false), Check::none) << "rise not checked";
  EXPECT_EQ(first_failed_check(s, 1.25, 1.0, 1e-3, 1e-17, true), Check::constraint_residual);
  StateCheck nan = s;
  nan.energy = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(first_failed_check(nan, 1.25, 1.0, kInf, kInf, true), Check::energy_identity) << "NaN fails a check";
  nan.finite = false;
  EXPECT_EQ(first_failed_check(nan, 1.25, 1.0, kInf, kInf, true), Check::non_finite_state);
}

// Tolerances below rounding make the checks fire on the first step of a healthy run: the
// checks are wired into the simulator.
TEST(SimulatorChecks, ChecksAreAppliedAtEveryStep) {
  const test::Scenario sc;
  SimulationOptions opt;
  opt.t_end = 0.1;
  opt.energy_tolerance = 1e-30;
  SimulationResult r = simulate(sc.model, sc.y0, opt);
  EXPECT_EQ(check_name(r.failed_check), "energy_identity");
  EXPECT_EQ(r.steps, 1);
  EXPECT_GT(r.t_end, 0.0);
  opt.energy_tolerance = 0;
  opt.constraint_tolerance = 1e-30;  // the state starts at rest, A v = 0 exactly at t = 0
  r = simulate(sc.model, sc.y0, opt);
  EXPECT_EQ(check_name(r.failed_check), "constraint_residual");
  EXPECT_EQ(r.steps, 1);
}

TEST(SimulatorChecks, TolerancesFollowTheIntegratorsAccuracy) {
  const test::Scenario sc;
  SimulationOptions opt;
  const CheckTolerances a = check_tolerances(sc.model, sc.y0, opt);
  opt.control.rtol = 1e-6;
  opt.control.atol = 1e-8;
  const CheckTolerances b = check_tolerances(sc.model, sc.y0, opt);
  EXPECT_NEAR(b.energy / a.energy, 100.0, 1e-9) << "∝ rtol + atol/(l1 + l2)";
  EXPECT_NEAR(a.energy_at(10.0), 11 * a.energy, 1e-12 * a.energy) << "grows linearly with t";
  EXPECT_NEAR(a.energy_at(1e9), a.energy_cap, 1e-12 * a.energy_cap) << "up to the cap";
  opt.method = Method::rk4;
  opt.dt_fixed = 1e-4;
  const CheckTolerances c = check_tolerances(sc.model, sc.y0, opt);
  opt.dt_fixed = 2e-4;
  const CheckTolerances d = check_tolerances(sc.model, sc.y0, opt);
  EXPECT_NEAR(d.energy / c.energy, 16.0, 1e-9) << "∝ h⁴";
  opt.energy_tolerance = 1e-3;
  const CheckTolerances e = check_tolerances(sc.model, sc.y0, opt);
  EXPECT_EQ(e.energy_at(0.0), 1e-3);
  EXPECT_EQ(e.energy_at(100.0), 1e-3) << "a given tolerance is the same at every t";
  EXPECT_EQ(a.constraint, 1e-10);
}

// ---- The maxima cover the event state and the final step -----------------------------------

// Finger 1 opened fast: at the located event the state is the final state, and the summary's
// maxima are at least its values.
TEST(SimulatorChecks, MaximaIncludeTheEventState) {
  const test::Scenario sc(Parameters{}, PoseSpec{}, Vec5<double>(30.0, 0, 0, 0, 0));
  SimulationOptions opt = test::sim_options(2.0, 0);
  const SimulationResult r = simulate(sc.model, sc.y0, opt);
  ASSERT_EQ(status_name(r.status), "contact_lost");
  EXPECT_EQ(check_name(r.failed_check), "none");
  const Measured f = measure(sc.model, r.final_state, r, sc.y0);
  EXPECT_GE(r.max_energy_identity_error, f.identity);
  EXPECT_GE(r.max_constraint_residual, f.residual);
  Workspace<double> ws;
  const Observables o = observe(sc.model, r.final_state, ws);
  EXPECT_GE(r.max_rim_angle_deg, std::max(o.rim_angle1_deg, o.rim_angle2_deg));
}

// The same, with RK4's long steps: the event step is the step that ends the run.
TEST(SimulatorChecks, MaximaIncludeTheEventStepOfRk4) {
  PoseSpec spec;
  spec.dY = -4e-3;  // rolls past the rim (test_simulator.cpp, PastRim)
  const test::Scenario sc(Parameters{}, spec);
  SimulationOptions opt;
  opt.method = Method::rk4;
  opt.dt_fixed = 1e-3;
  opt.t_end = 2.0;
  opt.dt_out = 0;
  const SimulationResult r = simulate(sc.model, sc.y0, opt);
  ASSERT_EQ(status_name(r.status), "past_rim");
  const Measured f = measure(sc.model, r.final_state, r, sc.y0);
  EXPECT_GE(r.max_energy_identity_error, f.identity);
  EXPECT_GE(r.max_constraint_residual, f.residual);
  constexpr double kRimAngleTolDeg = 1e-6;  // the event's cos θ ≈ 0 to the location tolerance
  EXPECT_NEAR(r.max_rim_angle_deg, 90.0, kRimAngleTolDeg);
}

TEST(SimulatorChecks, MaximaIncludeTheFinalStep) {
  const test::Scenario sc;
  SimulationOptions opt = test::sim_options(1.0, 0);
  const SimulationResult r = simulate(sc.model, sc.y0, opt);
  ASSERT_EQ(status_name(r.status), "held");
  EXPECT_GE(r.max_energy_identity_error, r.energy_identity_error);
  EXPECT_GE(r.max_constraint_residual, measure(sc.model, r.final_state, r, sc.y0).residual);
}

// ---- Healthy runs are never flagged --------------------------------------------------------

TEST(SimulatorChecks, PaperAndCentredAreHealthy) {
  const test::Scenario paper;
  SimulationOptions opt;
  opt.dt_out = 0;
  expect_healthy(simulate(paper.model, paper.y0, opt), 6.0);
  PoseSpec centred;
  centred.mean_Z = 0;
  const test::Scenario sc(Parameters{}, centred);
  expect_healthy(simulate(sc.model, sc.y0, opt), 6.0);
}

TEST(SimulatorChecks, UndampedSpinOverTenSecondsIsHealthy) {
  Parameters p;
  p.c_phi = 0;
  const test::Scenario sc(p);
  SimulationOptions opt = test::sim_options(10, 0);
  expect_healthy(simulate(sc.model, sc.y0, opt), 10.0);
}

TEST(SimulatorChecks, LooseAndTightTolerancesAreHealthy) {
  const test::Scenario sc(Parameters{}, PoseSpec{}, Vec5<double>(0.3, -0.2, 0.1, 0.002, 0.5));
  for (double rtol : {1e-4, 1e-12}) {
    SimulationOptions opt;
    opt.dt_out = 0;
    opt.control.rtol = rtol;
    expect_healthy(simulate(sc.model, sc.y0, opt), 6.0);
    opt.control.atol = 1e-2 * rtol;
    expect_healthy(simulate(sc.model, sc.y0, opt), 6.0);
  }
}

TEST(SimulatorChecks, Rk4AtTheDefaultStepIsHealthy) {
  const test::Scenario sc;
  SimulationOptions opt;
  opt.method = Method::rk4;
  opt.dt_fixed = 1e-4;
  opt.t_end = 6.0;
  opt.dt_out = 0;
  expect_healthy(simulate(sc.model, sc.y0, opt), 6.0);
}

}  // namespace
}  // namespace softpinch
