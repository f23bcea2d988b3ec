// Checks of a method on the closed loop, shared by the integrators' tests: the run's own
// checks at every accepted step and the samples' energy identity and rolling constraint,
// and grasp-failure events located as precisely as with dopri5 at a tight tolerance.
#pragma once

#include <cmath>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "softpinch/observables.hpp"
#include "softpinch/simulator.hpp"
#include "test_support.hpp"

namespace softpinch::test {

inline SimulationOptions run_with(Method method, double t_end, double dt_out) {
  SimulationOptions opt;
  opt.method = method;
  opt.t_end = t_end;
  opt.dt_out = dt_out;
  return opt;
}

// METHOD and dopri5 from sc's start over T_END at rtol 1e-10, atol 1e-12, with no samples
// (the stiff methods' comparisons): the two results, METHOD's first.
inline std::pair<SimulationResult, SimulationResult> beside_dopri5(const Scenario& sc, Method method, double t_end) {
  SimulationOptions opt = run_with(method, t_end, 0);
  opt.control.rtol = 1e-10;
  opt.control.atol = 1e-12;
  SimulationResult a = simulate(sc.model, sc.y0, opt);
  opt.method = Method::dopri5;
  return {std::move(a), simulate(sc.model, sc.y0, opt)};
}

// The run's checks at every accepted step (energy identity, rise of E, |A v|) pass far
// inside their tolerances, as for dopri5 (test_simulator_checks); and the samples, from
// the continuous extension, satisfy the identity and A v = 0 themselves.
inline void expect_healthy_samples(const Scenario& sc, const Sampled& s, double t_end) {
  const SimulationResult& r = s.result;
  EXPECT_EQ(status_name(r.status), "held") << r.failure_message;
  EXPECT_EQ(check_name(r.failed_check), "none");
  EXPECT_EQ(r.t_end, t_end);
  constexpr double kInside = 1e-2;  // as expect_healthy of test_simulator_checks
  EXPECT_LT(r.max_energy_identity_error, kInside * r.energy_tolerance);
  EXPECT_LT(r.max_energy_increase, kInside * r.energy_tolerance);
  ASSERT_GT(s.t.size(), 100u);
  Workspace<double> ws;
  for (size_t k = 0; k < s.t.size(); ++k) {
    const Observables o = observe(sc.model, s.y[k], ws);
    const double identity = std::abs(o.energy - r.energy_initial + s.y[k][StateIndex::dissipated] -
                                     sc.y0[StateIndex::dissipated]);
    ASSERT_LT(identity, kInside * r.energy_tolerance) << "t = " << s.t[k];
    // v = N ν makes A v vanish to rounding at any state, interpolated ones included
    // (|A v| ≤ 3e-14 of its terms, of size ≲ 1 m/s here).
    constexpr double kResidualTol = 1e-12;  // [m/s]
    ASSERT_LT(o.constraint_residual, kResidualTol) << "t = " << s.t[k];
  }
}

// A spin viscosity of 10 N m s from a moving start, 0.5 s at rtol 1e-10 (beside_dopri5):
// dopri5 takes its stability-limited steps (some 250,000 per second), METHOD, a stiff one,
// fewer than 1/FEWER of them, with the energy identity far inside its tolerance, and both
// reach the same state to 1e-8 of its largest component. Returns METHOD's run.
inline SimulationResult expect_stiff_viscosity_as_dopri5(Method method, int fewer) {
  Parameters p;
  p.c_phi = 10;
  const Scenario sc(p, PoseSpec{}, Vec5<double>(0.3, -0.2, 0.1, 0.002, 0.5));
  auto [a, b] = beside_dopri5(sc, method, 0.5);
  EXPECT_EQ(a.status, Status::held) << a.failure_message;
  EXPECT_EQ(b.status, Status::held) << b.failure_message;
  EXPECT_LT(fewer * a.steps, b.steps);
  EXPECT_LT(a.max_energy_identity_error, 1e-2 * a.energy_tolerance);
  const double scale = b.final_state.cwiseAbs().maxCoeff();
  constexpr double kAgreeTol = 1e-8;  // relative to the largest component; rtol 1e-10 over 0.5 s
  EXPECT_LT((a.final_state - b.final_state).cwiseAbs().maxCoeff(), kAgreeTol * scale);
  return a;
}

// c_φ = 1e5, the paper's 10 s (an explicit method would need some 1e10 steps): METHOD runs it
// in fewer than MAX_STEPS, the energy identity far inside its tolerance.
inline void expect_huge_viscosity_runs(Method method, long max_steps) {
  Parameters p;
  p.c_phi = 1e5;
  const Scenario sc(p);
  const SimulationResult r = simulate(sc.model, sc.y0, run_with(method, 10.0, 0));
  EXPECT_EQ(status_name(r.status), "held") << r.failure_message;
  EXPECT_LT(r.steps, max_steps);
  EXPECT_LT(r.max_energy_identity_error, 1e-2 * r.energy_tolerance);
}

// Two runs of METHOD from a moving start give the same samples and final state, bit for bit.
inline void expect_bit_identical_reruns(Method method) {
  const Scenario sc(Parameters{}, PoseSpec{}, Vec5<double>(0.3, -0.2, 0.1, 0.002, 0.5));
  const SimulationOptions opt = run_with(method, 0.5, 0.005);
  const Sampled a = run(sc.model, sc.y0, opt);
  const Sampled b = run(sc.model, sc.y0, opt);
  ASSERT_EQ(a.result.status, Status::held);
  EXPECT_EQ(a.result.final_state, b.result.final_state);
  EXPECT_EQ(a.t, b.t);
  for (size_t k = 0; k < a.y.size(); ++k) EXPECT_EQ(a.y[k], b.y[k]) << "sample " << k;
}

// Events with METHOD: the same status as dopri5, the event state on the boundary to what
// the event tolerance allows (as test_simulator's expect_event), and the event time that
// of dopri5 at a tight tolerance to within EVENT_TIME_TOL.
inline void expect_event_as_dopri5(const Scenario& sc, Status expected, Method method, double event_time_tol) {
  SimulationOptions opt = run_with(method, 2.0, 1e-3);
  const Sampled s = run(sc.model, sc.y0, opt);
  const SimulationResult& r = s.result;
  ASSERT_EQ(status_name(r.status), status_name(expected)) << r.failure_message;
  EXPECT_EQ(check_name(r.failed_check), "none");
  const Margins mg = margins_at(sc.model, r.final_state);
  int j = 0;
  for (int i = 0; i < kNumMargins; ++i)
    if (mg.value[i] < mg.value[j]) j = i;
  EXPECT_EQ(status_name(Margins::status_of(j)), status_name(expected));
  const double rate = margin_rate(sc.model, r.final_state, j);
  EXPECT_LT(rate, 0);
  EXPECT_LE(mg.value[j], 0.0);
  constexpr double kRoundingTol = 1e-16;
  EXPECT_GE(mg.value[j], -(2 * opt.event_time_tol * std::abs(rate) + kRoundingTol));
  for (size_t k = 0; k + 1 < s.t.size(); ++k)
    for (int i = 0; i < kNumMargins; ++i) ASSERT_GT(margins_at(sc.model, s.y[k]).value[i], 0) << "t = " << s.t[k];
  EXPECT_EQ(s.t.back(), r.t_end);
  SimulationOptions ref = opt;
  ref.method = Method::dopri5;
  ref.dt_out = 0;
  ref.control.rtol = 1e-10;
  ref.control.atol = 1e-12;
  const SimulationResult b = simulate(sc.model, sc.y0, ref);
  ASSERT_EQ(b.status, expected);
  EXPECT_NEAR(r.t_end, b.t_end, event_time_tol);
}

// The two grasp failures the stiff methods' tests locate with METHOD: past_rim from
// dY(0) = −4 mm, contact_lost from a 30 rad/s start.
inline void expect_past_rim_as_dopri5(Method method, double event_time_tol) {
  PoseSpec spec;
  spec.dY = -4e-3;
  expect_event_as_dopri5(Scenario(Parameters{}, spec), Status::past_rim, method, event_time_tol);
}
inline void expect_contact_lost_as_dopri5(Method method, double event_time_tol) {
  expect_event_as_dopri5(Scenario(Parameters{}, PoseSpec{}, Vec5<double>(30.0, 0, 0, 0, 0)), Status::contact_lost,
                         method, event_time_tol);
}

}  // namespace softpinch::test
