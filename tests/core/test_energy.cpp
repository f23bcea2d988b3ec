// The energy identity of MODEL.md §10: dE/dt = −D exactly at random physical states (dE/dt
// taken with dual numbers along the computed motion), the potential against its formula,
// and along simulated runs: E + ∫D constant, E non-increasing, and E conserved without
// damping, converging as the tolerance is tightened.
#include <algorithm>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "softpinch/energy.hpp"
#include "softpinch/observables.hpp"
#include "test_support.hpp"

namespace softpinch {
namespace {

using test::D;

// MODEL.md §10: the identity holds to rounding (≈1e-14 relative) when dE/dt is exact; the
// project asks for |dE/dt + D| ≤ 1e-10 × the largest single power term.
constexpr double kIdentityRelTol = 1e-10;
// The potential's terms are ≤ ~0.1 J: a formula against the same formula, rounding only.
constexpr double kEnergyRoundTol = 1e-15;
constexpr int kStates = 120;

// E = K + V at y as duals with tangent ẏ: its derivative part is dE/dt along the motion.
D energy_along(const Model& m, const StateVector<double>& y, const StateVector<double>& ydot) {
  const StateVector<D> yd = test::dual_state(y, ydot);
  const Configuration<D> X = configuration_of(yd);
  Workspace<D> ws;
  compute_positions(m, X, ws);
  const Vec9<D> v = admissible_velocity(m.p, ws.kin, ws.geo, Vec5<D>(yd.segment<5>(StateIndex::nu)));
  Vec9<D> mass, bias;
  compute_mass_and_bias(m, ws, v, mass, bias);
  return kinetic_energy(mass, v) + potential_energy(m, X, ws);
}

// The same on the full configuration and velocity: X with tangent (q̇, ẋ, quat rate), v
// with tangent v̇ (the constrained acceleration).
D energy_along_full(const Model& m, const Configuration<double>& X, const Vec9<double>& v, const Vec9<double>& vdot) {
  const Configuration<D> Xd = test::dual_config(X, v);
  Workspace<D> ws;
  compute_positions(m, Xd, ws);
  Vec9<D> vd;
  for (int i = 0; i < kNv; ++i) vd[i] = D(v[i], vdot[i]);
  Vec9<D> mass, bias;
  compute_mass_and_bias(m, ws, vd, mass, bias);
  return kinetic_energy(mass, vd) + potential_energy(m, Xd, ws);
}

// The largest single power term: the addends of D and of the applied forces' power vᵀτ.
double largest_power_term(const Model& m, const Workspace<double>& ws) {
  const Parameters& p = m.p;
  const Vec9<double>& v = ws.v;
  std::vector<double> t = {
      p.c_phi * ws.rates.omega_s[0] * ws.rates.omega_s[0], p.c1 * v[0] * v[0], p.c20 * v[1] * v[1],
      p.c2 * v[2] * v[2], p.c_delta1 * ws.geo.dx1 * ws.rates.ddx1 * ws.rates.ddx1,
      p.c_delta2 * ws.geo.dx2 * ws.rates.ddx2 * ws.rates.ddx2,
      ws.f1 * ws.rates.ddx1, ws.f2 * ws.rates.ddx2, p.M * p.g * v[4]};
  for (int j = 0; j < kNv; ++j) t.push_back(v[j] * ws.force[j]);
  for (int j = 0; j < 3; ++j) t.push_back(v[j] * ws.ctrl.u[j]);
  const Vec3<double> gq = finger_gravity_gradient(p, ws.kin);
  for (int j = 0; j < 3; ++j) t.push_back(v[j] * gq[j]);
  double mx = 0;
  for (double x : t) mx = std::max(mx, std::abs(x));
  return mx;
}

TEST(Energy, IdentityHoldsExactlyAtRandomStates) {
  test::for_random_states(51, kStates, [](const test::RandomState& s, std::mt19937_64&) {
    Workspace<double> ws;
    StateVector<double> ydot;
    closed_loop_rhs(s.model, s.y, ws, ydot);
    const double Dis = dissipation(s.model, ws);
    EXPECT_EQ(ydot[StateIndex::dissipated], Dis);
    EXPECT_GE(Dis, 0.0);
    const double scale = largest_power_term(s.model, ws);
    ASSERT_GT(scale, 0);
    const D E = energy_along(s.model, s.y, ydot);
    EXPECT_LT(std::abs(E.der + Dis), kIdentityRelTol * scale)
        << "dE/dt = " << E.der << ", D = " << Dis << ", largest power term " << scale;
    const D E2 = energy_along_full(s.model, configuration_of(s.y), ws.v, ws.vdot);
    EXPECT_LT(std::abs(E2.der + Dis), kIdentityRelTol * scale) << "full form";
    // E is the energy of observables.hpp too.
    Workspace<double> probe;
    EXPECT_NEAR(observe(s.model, s.y, probe).energy, E.val, kEnergyRoundTol);
  });
}

// V of MODEL.md §10, written out from the independently computed geometry.
TEST(Energy, PotentialMatchesTheModelFormula) {
  test::for_random_states(52, 40, [](const test::RandomState& s, std::mt19937_64&) {
    const Parameters& p = s.p;
    const Model& m = s.model;
    const Configuration<double> X = configuration_of(s.y);
    const test::IndependentContact c = test::independent_contact(p, X);
    const double M_hat = p.M_hat0 + p.g / (2 * p.gamma_M) * (c.x01[1] + c.x02[1] - m.y0_sum0);
    const double N1 = p.N_hat1_0 + p.r1 / p.gamma_N1 * (X.q[0] - m.q0[0]);
    const double N2 = p.N_hat2_0 + p.r2 / p.gamma_N2 * (X.q[2] - m.q0[2]);
    const double N02 = p.N_hat02_0 + p.r2 / p.gamma_N02 * (X.q[1] - m.q0[1]);
    double V = p.k1 * std::pow(c.dx1, 3) / 3 + p.k2 * std::pow(c.dx2, 3) / 3 +
               p.f_d / (2 * (p.r1 + p.r2)) * (c.x01 - c.x02).squaredNorm() +
               p.M * p.g * (0.5 * (c.x01[1] + c.x02[1]) - X.x[1]) + 0.5 * p.gamma_M * (M_hat - p.M) * (M_hat - p.M) +
               0.5 * p.gamma_N1 * N1 * N1 + 0.5 * p.gamma_N2 * N2 * N2 + 0.5 * p.gamma_N02 * N02 * N02;
    if (!p.gravity_compensation)  // compensated finger gravity leaves P1 + P2 out of E
      V += -p.m11 * p.g * 0.5 * p.l11 * std::cos(X.q[0]) - p.m21 * p.g * 0.5 * p.l21 * std::cos(X.q[2]) * std::cos(X.q[1]);
    Workspace<double> ws;
    compute_positions(m, X, ws);
    EXPECT_NEAR(potential_energy(m, X, ws), V, kEnergyRoundTol);
  });
}

struct SampledRun {
  SimulationResult result;
  std::vector<double> t, E, dissipated;
};

SampledRun run_sampled(const Model& m, const StateVector<double>& y0, SimulationOptions opt) {
  SampledRun r;
  Workspace<double> probe;
  r.result = simulate(m, y0, opt, [&](double t, const StateVector<double>& y) {
    r.t.push_back(t);
    r.E.push_back(observe(m, y, probe).energy);
    r.dissipated.push_back(y[StateIndex::dissipated]);
  });
  return r;
}

// The default scenario over 5 s at the default tolerances (rtol 1e-8, atol 1e-10).
TEST(Energy, DefaultRunDissipatesAndKeepsTheIdentity) {
  const test::Scenario sc;
  SimulationOptions opt = test::sim_options(5.0, 0.01);
  const SampledRun r = run_sampled(sc.model, sc.y0, opt);
  ASSERT_EQ(r.result.status, Status::held);
  ASSERT_EQ(r.result.t_end, 5.0);
  // E may rise only by integration error: at rtol 1e-8 that is ≲ rtol · E(0) ≈ 3e-10 J
  // per step, and the rises do not accumulate since D ≥ 0 pulls E down (observed: 0).
  const double kRiseTol = opt.control.rtol * r.result.energy_initial;
  EXPECT_LE(r.result.max_energy_increase, kRiseTol);
  for (size_t i = 1; i < r.E.size(); ++i) EXPECT_LE(r.E[i] - r.E[i - 1], kRiseTol) << "t = " << r.t[i];
  // The project's bound on |E(t_end) − E(0) + ∫D| (observed ≈ 5e-14 J).
  constexpr double kIdentityRunTol = 1e-8;
  EXPECT_LT(r.result.energy_identity_error, kIdentityRunTol);
  for (size_t i = 0; i < r.E.size(); ++i)
    EXPECT_LT(std::abs(r.E[i] + r.dissipated[i] - r.result.energy_initial), kIdentityRunTol) << "t = " << r.t[i];
  // The run does dissipate: the spin dies out and the contacts settle.
  EXPECT_GT(r.result.dissipated, 1e-3);
  EXPECT_NEAR(r.result.energy_final, r.result.energy_initial - r.result.dissipated, kIdentityRunTol);
}

Parameters undamped() {
  Parameters p;
  p.c_phi = p.c1 = p.c2 = p.c20 = p.c_delta1 = p.c_delta2 = 0;
  return p;
}

// Largest |E(t) − E(0)| over a 5 s undamped run at tolerance rtol (atol = rtol/100: the
// positions are ~0.04 m, so the mixed error norm stays relative).
double undamped_energy_error(double rtol) {
  const Parameters p = undamped();
  const test::Scenario sc(p);
  SimulationOptions opt = test::sim_options(5.0, 0.01);
  opt.control.rtol = rtol;
  opt.control.atol = 1e-2 * rtol;
  const SampledRun r = run_sampled(sc.model, sc.y0, opt);
  EXPECT_EQ(r.result.status, Status::held);
  EXPECT_EQ(r.result.dissipated, 0.0);
  double err = 0;
  for (double E : r.E) err = std::max(err, std::abs(E - r.result.energy_initial));
  return err;
}

TEST(Energy, UndampedRunConservesEnergyAndConvergesWithTheTolerance) {
  const double e6 = undamped_energy_error(1e-6);
  const double e8 = undamped_energy_error(1e-8);
  const double e10 = undamped_energy_error(1e-10);
  // E(0) ≈ 0.034 J. At rtol 1e-8 the global error in E is ~1e-9 relative: 1e-9 J bounds it.
  constexpr double kConservedTol = 1e-9;
  EXPECT_LT(e8, kConservedTol);
  // Each 100× tightening of the tolerance cuts the error: the step-size control makes the
  // global error ∝ tolerance, so ~100× is expected (observed ≈ 88× twice); require 30×.
  constexpr double kMinGain = 30;
  EXPECT_GT(e6, kMinGain * e8) << e6 << " " << e8;
  EXPECT_GT(e8, kMinGain * e10) << e8 << " " << e10;
  EXPECT_GT(e6, 0.0);
}

}  // namespace
}  // namespace softpinch
