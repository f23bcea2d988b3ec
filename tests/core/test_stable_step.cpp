// The stable step of the explicit methods (stable_step.hpp): the spin viscosity's mode sets
// it once c_φ is large, and it predicts the steps dopri5 really takes on a stiff run.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "softpinch/stable_step.hpp"
#include "test_support.hpp"

namespace softpinch {
namespace {

test::Scenario with_spin_viscosity(double c_phi) {
  Parameters p;
  p.c_phi = c_phi;
  return test::Scenario(p);
}

TEST(StableStep, ImplicitMethodsAreNotHeldByStability) {
  const test::Scenario sc;
  EXPECT_EQ(stable_step(sc.model, Method::rodas4, sc.y0), std::numeric_limits<double>::infinity());
  EXPECT_EQ(stable_step(sc.model, Method::automatic, sc.y0), std::numeric_limits<double>::infinity());
  // The same ρ(J) for each explicit method: the steps scale as the boundaries.
  const double h5 = stable_step(sc.model, Method::dopri5, sc.y0);
  EXPECT_NEAR(stable_step(sc.model, Method::dop853, sc.y0) / h5, 6.1 / 3.25, 1e-12);
  EXPECT_NEAR(stable_step(sc.model, Method::rk4, sc.y0) / h5, 2.785 / 3.25, 1e-12);
}

// Above c_φ ≈ 10 the spin mode's rate c_φ/I_spin is the fastest: ρ grows as c_φ, with
// I_spin at least the object's own inertia about its x-axis and not much more (the contact
// line runs about 5 mm from the centre of mass: M (5 mm)² is 9 % of I_XX).
TEST(StableStep, TheSpinViscositysModeSetsItAtLargeViscosity) {
  const double h4 = stable_step(with_spin_viscosity(1e4).model, Method::dopri5, with_spin_viscosity(1e4).y0);
  const double h5 = stable_step(with_spin_viscosity(1e5).model, Method::dopri5, with_spin_viscosity(1e5).y0);
  EXPECT_NEAR(h4 / h5, 10.0, 1e-3);
  const Parameters p;
  const double rho = 3.25 / h5;
  const double inertia = 1e5 / rho;
  EXPECT_GT(inertia, p.I_XX);
  EXPECT_LT(inertia, 1.15 * p.I_XX);
}

// The estimate against dopri5's own steps on a stiff second (c_φ = 1: ρ ≈ 8e4 /s).
TEST(StableStep, PredictsTheStepsDopri5TakesOnAStiffRun) {
  const test::Scenario sc = with_spin_viscosity(1.0);
  SimulationOptions sim;
  sim.t_end = 1.0;
  sim.dt_out = 0;
  sim.method = Method::dopri5;
  const double predicted = minimum_steps(sc.model, sim, sc.y0);
  const SimulationResult r = simulate(sc.model, sc.y0, sim, {});
  ASSERT_EQ(r.status, Status::held);
  EXPECT_GT(static_cast<double>(r.steps), 0.95 * predicted) << predicted;
  EXPECT_LT(static_cast<double>(r.steps), 1.05 * predicted) << predicted;
  // Where stability does not hold the steps, h_max bounds the estimate.
  sim.method = Method::rodas4;
  EXPECT_EQ(minimum_steps(sc.model, sim, sc.y0), std::ceil(sim.t_end / sim.control.h_max));
}

}  // namespace
}  // namespace softpinch
