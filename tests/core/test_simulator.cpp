// simulate(): every stop status of MODEL.md §4 from a state that really fails that way,
// with the event located in time (its margin ~0 at the final state, all margins > 0 at
// every sample before it); bit-identical reruns; the sample grid; RK4 against
// Dormand–Prince on the default scenario.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "softpinch/observables.hpp"
#include "softpinch/simulator.hpp"
#include "test_support.hpp"

namespace softpinch {
namespace {

using test::run;
using test::Sampled;

using test::margin_rate;
using test::margins_at;

// The run stopped with `expected`, at a state on the boundary of the physical set: the
// failed margin is ≤ 0 but within what the event tolerance allows (|rate| · event_time_tol,
// doubled for the dense output's own derivative, plus rounding), and every sample before
// the event is physical.
void expect_event(const Sampled& s, const Model& m, const SimulationOptions& opt, Status expected) {
  const SimulationResult& r = s.result;
  ASSERT_EQ(status_name(r.status), status_name(expected)) << r.failure_message;
  EXPECT_EQ(check_name(r.failed_check), "none") << "a grasp failure is not a failed check";
  EXPECT_GT(r.t_end, 0);
  EXPECT_LT(r.t_end, opt.t_end);
  const Margins mg = margins_at(m, r.final_state);
  int j = 0;
  for (int i = 0; i < kNumMargins; ++i)
    if (mg.value[i] < mg.value[j]) j = i;
  EXPECT_EQ(status_name(Margins::status_of(j)), status_name(expected)) << "margin " << j;
  const double rate = margin_rate(m, r.final_state, j);
  EXPECT_LT(rate, 0) << "the margin is closing at the event";
  EXPECT_LE(mg.value[j], 0.0);
  constexpr double kRoundingTol = 1e-16;  // rounding of margins built from lengths ~0.05 m
  EXPECT_GE(mg.value[j], -(2 * opt.event_time_tol * std::abs(rate) + kRoundingTol)) << "margin " << j;
  // Samples: on the grid k dt_out before the event, all physical, the last the final state.
  ASSERT_GE(s.t.size(), 2u);
  EXPECT_EQ(s.t.back(), r.t_end);
  EXPECT_EQ(s.y.back(), r.final_state);
  for (size_t k = 0; k + 1 < s.t.size(); ++k) {
    EXPECT_EQ(s.t[k], static_cast<double>(k) * opt.dt_out);
    for (int i = 0; i < kNumMargins; ++i) EXPECT_GT(margins_at(m, s.y[k]).value[i], 0) << "t = " << s.t[k];
  }
  EXPECT_GT(s.t[s.t.size() - 2], r.t_end - opt.dt_out) << "the last sample before the event is the latest on the grid";
}

SimulationOptions event_options() {
  SimulationOptions opt;
  opt.t_end = 2.0;
  opt.dt_out = 1e-4;  // dense samples: physical right up to the event
  return opt;
}

TEST(Simulator, HeldRun) {
  const test::Scenario sc;
  SimulationOptions opt = test::sim_options(1.0, 0.01);
  const Sampled s = run(sc.model, sc.y0, opt);
  ASSERT_EQ(s.result.status, Status::held);
  EXPECT_EQ(s.result.t_end, 1.0);
  ASSERT_EQ(s.t.size(), 101u);
  for (size_t k = 0; k < s.t.size(); ++k) EXPECT_EQ(s.t[k], static_cast<double>(k) * opt.dt_out);
  EXPECT_EQ(s.y.front(), sc.y0);
  EXPECT_EQ(s.y.back(), s.result.final_state);
  // v = N ν keeps A v at rounding; the contact angles stay below the rim, above the start.
  constexpr double kResidualTol = 1e-15;  // m/s: rounding of sums of ~0.05 m/s terms
  EXPECT_LT(s.result.max_constraint_residual, kResidualTol);
  EXPECT_GT(s.result.max_rim_angle_deg, 83.0);
  EXPECT_LT(s.result.max_rim_angle_deg, 90.0);
  EXPECT_GT(s.result.steps, 100);
  EXPECT_GE(s.result.rhs_evaluations, 6 * s.result.steps);
}

// Finger 1 opened fast (q̇11 = 30 rad/s, its tip leaves the face at ~1.1 m/s): the tip's
// viscosity cannot hold it, and it lets go of the object within milliseconds.
TEST(Simulator, ContactLost) {
  const test::Scenario sc(Parameters{}, PoseSpec{}, Vec5<double>(30.0, 0, 0, 0, 0));
  const SimulationOptions opt = event_options();
  const Sampled s = run(sc.model, sc.y0, opt);
  expect_event(s, sc.model, opt, Status::contact_lost);
  EXPECT_LE(margins_at(sc.model, s.result.final_state).value[0], 0.0) << "finger 1's Δx_1 went to 0";
}

// Twenty times the internal force squeezes the tips past their radius: the pose starts at
// the default compressions, the controller drives towards Δx_d ≈ 2.8 cm > r_i = 1 cm.
TEST(Simulator, TipCrushed) {
  const Parameters p0;
  PoseSpec spec;
  spec.dx1 = desired_compression(p0).dx1;
  spec.dx2 = desired_compression(p0).dx2;
  Parameters p = p0;
  p.f_d = 20.0;
  const Pose pose = build_initial_pose(p, spec);
  const Model m(p, pose.X.q);
  const SimulationOptions opt = event_options();
  const Sampled s = run(m, make_state(pose.X, Vec5<double>(Vec5<double>::Zero())), opt);
  expect_event(s, m, opt, Status::tip_crushed);
}

// Contacts 0.3 mm from the face's Z edge (d/2 = 15 mm): the gravity-driven spin of the
// default scenario rolls finger 2's contact off the face.
TEST(Simulator, OffFace) {
  PoseSpec spec;
  spec.mean_Z = 0.0145;
  const test::Scenario sc(Parameters{}, spec);
  const SimulationOptions opt = event_options();
  const Sampled s = run(sc.model, sc.y0, opt);
  expect_event(s, sc.model, opt, Status::off_face);
}

// Y1 − Y2 = −4 mm tilts the object so that finger 2's contact, 83° off its axis by
// default, rolls past the rim of the hemisphere.
TEST(Simulator, PastRim) {
  PoseSpec spec;
  spec.dY = -4e-3;
  const test::Scenario sc(Parameters{}, spec);
  const SimulationOptions opt = event_options();
  const Sampled s = run(sc.model, sc.y0, opt);
  expect_event(s, sc.model, opt, Status::past_rim);
  // At the event cos θ ≈ 0 to ~1e-14, i.e. θ = 90° to ~1e-12°.
  constexpr double kRimAngleTolDeg = 1e-9;
  EXPECT_NEAR(s.result.max_rim_angle_deg, 90.0, kRimAngleTolDeg);
}

// An unattainable tolerance: the step size underflows on the first step.
TEST(Simulator, IntegrationFailed) {
  const test::Scenario sc;
  SimulationOptions opt;
  opt.t_end = 1.0;
  opt.control.rtol = 0;
  opt.control.atol = 1e-150;  // far below rounding, yet (y/atol)² stays finite
  const SimulationResult r = simulate(sc.model, sc.y0, opt);
  EXPECT_EQ(r.status, Status::integration_failed);
  EXPECT_EQ(check_name(r.failed_check), "step_size_underflow");
  EXPECT_FALSE(r.failure_message.empty());
  EXPECT_EQ(r.t_end, 0.0);
  EXPECT_EQ(r.final_state, sc.y0);
}

// A non-physical initial state stops the run at t = 0 with its status.
TEST(Simulator, NonPhysicalStartStopsAtOnce) {
  const test::Scenario sc;
  StateVector<double> y = sc.y0;
  y[StateIndex::x] += 0.01;  // move the object 1 cm towards finger 2: finger 1 loses contact
  const SimulationResult r = simulate(sc.model, y, SimulationOptions{});
  EXPECT_EQ(r.status, Status::contact_lost);
  EXPECT_EQ(r.failed_check, Check::none);
  EXPECT_EQ(r.t_end, 0.0);
  EXPECT_EQ(r.steps, 0);
}

// The event time is a property of the motion, not of the step sequence: at 100× tighter
// tolerance it moves by no more than the looser run's error allows.
TEST(Simulator, EventTimeConvergesWithTheTolerance) {
  PoseSpec spec;
  spec.dY = -4e-3;
  const test::Scenario sc(Parameters{}, spec);
  SimulationOptions opt = event_options();
  opt.dt_out = 0;
  const SimulationResult a = simulate(sc.model, sc.y0, opt);
  opt.control.rtol = 1e-10;
  opt.control.atol = 1e-12;
  const SimulationResult b = simulate(sc.model, sc.y0, opt);
  ASSERT_EQ(a.status, Status::past_rim);
  ASSERT_EQ(b.status, Status::past_rim);
  // Observed 1.4e-11 s between rtol 1e-8 and 1e-10; 1e-9 s leaves ~70×.
  constexpr double kEventTimeTol = 1e-9;
  EXPECT_NEAR(a.t_end, b.t_end, kEventTimeTol);
}

TEST(Simulator, RerunsAreBitIdentical) {
  for (Method method : {Method::dopri5, Method::dop853, Method::rk4}) {
    const test::Scenario sc(Parameters{}, PoseSpec{}, Vec5<double>(0.3, -0.2, 0.1, 0.002, 0.5));
    SimulationOptions opt = test::sim_options(0.5, 0.005);
    opt.method = method;
    const Sampled a = run(sc.model, sc.y0, opt);
    const Sampled b = run(sc.model, sc.y0, opt);
    ASSERT_EQ(a.result.status, Status::held);
    EXPECT_EQ(a.result.final_state, b.result.final_state);
    EXPECT_EQ(a.result.steps, b.result.steps);
    EXPECT_EQ(a.result.energy_final, b.result.energy_final);
    EXPECT_EQ(a.result.max_energy_increase, b.result.max_energy_increase);
    ASSERT_EQ(a.t.size(), b.t.size());
    EXPECT_EQ(a.t, b.t);
    for (size_t k = 0; k < a.y.size(); ++k) EXPECT_EQ(a.y[k], b.y[k]) << "sample " << k;
  }
}

// The two steppers agree on the same motion: RK4 at 1.2e-4 s (error ~ (ω h)⁴ with the
// contact's ω ≈ 200 rad/s) against Dormand–Prince at rtol 1e-11.
TEST(Simulator, Rk4AgreesWithDormandPrince) {
  const test::Scenario sc(Parameters{}, PoseSpec{}, Vec5<double>(0.3, -0.2, 0.1, 0.002, 0.5));
  SimulationOptions opt = test::sim_options(0.5, 0);
  opt.control.rtol = 1e-11;
  opt.control.atol = 1e-13;
  const SimulationResult a = simulate(sc.model, sc.y0, opt);
  opt.method = Method::rk4;
  opt.dt_fixed = std::ldexp(1.0, -13);  // 1.2e-4 s; a power of two, so 4096 steps sum to 0.5 exactly
  const SimulationResult b = simulate(sc.model, sc.y0, opt);
  ASSERT_EQ(a.status, Status::held);
  ASSERT_EQ(b.status, Status::held);
  EXPECT_EQ(b.steps, 4096);
  constexpr double kAgreeTol = 1e-11;  // rad, m and quaternion units; observed 4e-14
  EXPECT_LT((a.final_state.head<10>() - b.final_state.head<10>()).cwiseAbs().maxCoeff(), kAgreeTol);
  constexpr double kRk4IdentityTol = 1e-10;  // J, with E ≈ 0.034 J; observed ~1e-13
  EXPECT_LT(b.energy_identity_error, kRk4IdentityTol);
}

}  // namespace
}  // namespace softpinch
