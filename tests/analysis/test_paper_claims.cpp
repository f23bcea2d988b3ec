// The paper's claims (paper_claims.hpp): each one's value and tolerance as defined, and what
// they say of the paper's own scenario (equilibrium.json reports the same): at the rest
// point the damped run reaches, the contacts do not face each other and M̂ is not M (the
// grasp ends on another member of the family of equilibria); along the run E decreases
// (dE/dt = −D), while the paper's ΔP + W of Eq. 54–55 rises a little; a rise made by hand is
// found with its time.
#include <cmath>
#include <utility>

#include <gtest/gtest.h>

#include "paper_equilibrium.hpp"
#include "softpinch/analysis/paper_claims.hpp"
#include "softpinch/observables.hpp"
#include "softpinch/simulator.hpp"

namespace softpinch::analysis {
namespace {

TEST(PaperClaims, AreComputedAsDefinedAndSomeFailAtThePapersRestPoint) {
  const test::PaperEquilibrium sc;
  const DesiredCompression dxd = desired_compression(sc.model.p);
  Workspace<double> ws;
  const Observables o = observe(sc.model, make_state(sc.X, Vec5<double>(Vec5<double>::Zero())), ws);
  const RestPointClaims c = rest_point_claims(o, dxd, sc.p.M);
  EXPECT_EQ(c.dx1_to_dxd1.value, o.dx1 - dxd.dx1);
  EXPECT_EQ(c.dx2_to_dxd2.tolerance, kCompressionTolerance * dxd.dx2);
  EXPECT_EQ(c.Y1_minus_Y2_to_0.value, o.Y1 - o.Y2);
  EXPECT_EQ(c.Z1_minus_Z2_to_0.tolerance, kFaceOffsetTolerance);
  EXPECT_EQ(c.M_hat_to_M.value, o.M_hat - sc.p.M);
  EXPECT_EQ(c.M_hat_to_M.unit, "kg");
  for (const Claim* k : {&c.dx1_to_dxd1, &c.dx2_to_dxd2, &c.Y1_minus_Y2_to_0, &c.Z1_minus_Z2_to_0, &c.M_hat_to_M})
    EXPECT_EQ(k->holds(), std::abs(k->value) <= k->tolerance);
  // The toolkit's finding on the paper's scenario: millimetres apart, not micrometres.
  EXPECT_GT(std::abs(c.Y1_minus_Y2_to_0.value), 100 * kFaceOffsetTolerance);
  EXPECT_FALSE(c.M_hat_to_M.holds());
  EXPECT_FALSE((Claim{-2e-3, 1e-3, "m"}).holds());  // |value| against the tolerance
  EXPECT_TRUE((Claim{-1e-3, 1e-3, "m"}).holds());
}

TEST(PaperClaims, EnergyDecreasesAlongTheDampedRunAndThePapersPotentialRises) {
  const test::Scenario sc;
  SimulationOptions opt;
  opt.t_end = 3;
  opt.dt_out = 0.01;
  DecreaseAlongRun along;
  Workspace<double> ws;
  simulate(sc.model, sc.y0, opt,
           [&](double t, const StateVector<double>& y) { along.add(t, observe(sc.model, y, ws)); });
  EXPECT_EQ(along.samples(), 301);
  EXPECT_TRUE(along.energy_decreases()) << along.energy_max_rise();
  EXPECT_LT(along.energy_max_rise(), 1e-15);  // rounding only
  EXPECT_FALSE(along.paper_decreases());
  EXPECT_GT(along.paper_max_rise(), 1e3 * kMonotoneTolerance) << along.paper_max_rise_at();
  EXPECT_LT(along.paper_last(), along.paper_first());  // it falls overall
  // A rise made by hand is found, with its time.
  Observables o;
  DecreaseAlongRun made;
  for (const auto& [t, v] : {std::pair{0.0, 1.0}, {1.0, 0.5}, {2.0, 0.75}, {3.0, 0.1}}) {
    o.paper_potential = o.energy = v;
    made.add(t, o);
  }
  EXPECT_FALSE(made.paper_decreases());
  EXPECT_DOUBLE_EQ(made.paper_max_rise(), 0.25);
  EXPECT_EQ(made.paper_max_rise_at(), 2.0);
  EXPECT_DOUBLE_EQ(made.energy_max_rise(), 0.25);
}

}  // namespace
}  // namespace softpinch::analysis
