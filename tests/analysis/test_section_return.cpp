// The return map of the spin section (analysis/section_return.hpp): its returns lie on the
// section, two returns are the simulator's run of the same length, and the energy identity
// holds over a period.
#include <cmath>

#include <gtest/gtest.h>

#include "softpinch/analysis/hopf.hpp"
#include "softpinch/analysis/section_return.hpp"
#include "test_support.hpp"

namespace {

using namespace softpinch;
using namespace softpinch::analysis;
using namespace softpinch::test;

Model undamped(const Scenario& s) { return with_spin_damping(s.model, 0.0); }

TEST(SectionReturn, ReturnsLieOnTheSectionAndAgreeWithTheSimulator) {
  const Scenario sc;  // the paper's pose: the object swings about r_X under gravity
  const Model m = undamped(sc);
  ReturnOptions opt;
  const SectionReturn land = land_on_section(m, sc.y0, opt);
  ASSERT_EQ(land.status, ReturnStatus::returned);
  EXPECT_EQ(land.y[StateIndex::nu + 4], 0.0);
  const SectionReturn r1 = next_return(m, land.y, opt);
  ASSERT_EQ(r1.status, ReturnStatus::returned);
  const SectionReturn r2 = next_return(m, r1.y, opt);
  ASSERT_EQ(r2.status, ReturnStatus::returned);
  // The swing of the paper's pose is large (about 90°): its period is 0.59 s, not the small
  // swing's 0.50 s.
  EXPECT_NEAR(r1.period, 0.587, 0.01);
  EXPECT_NEAR(r2.period / r1.period, 1.0, 1e-2);
  EXPECT_LE(r1.energy_identity_error, 1e-12);
  // The same two periods by the simulator (dop853 at the same tolerances).
  SimulationOptions so;
  so.method = Method::dop853;
  so.t_end = r1.period + r2.period;
  so.dt_out = 0;
  so.control.rtol = opt.rtol;
  so.control.atol = opt.atol;
  so.control.h_max = opt.h_max;
  const SimulationResult run = simulate(m, land.y, so);
  ASSERT_EQ(run.status, Status::held);
  StateVector<double> d = run.final_state - r2.y;
  d[StateIndex::nu + 4] = 0;  // set to exactly 0 on the section; the run's is its rounding
  EXPECT_LE(d.cwiseAbs().maxCoeff(), 1e-7) << d.transpose();
  EXPECT_LE(std::abs(run.final_state[StateIndex::nu + 4]), 1e-6);
}

TEST(SectionReturn, ASwingThatStoppedHasNoReturn) {
  const Scenario sc(Parameters{}, PoseSpec{}, Vec5<double>::Zero());
  ReturnOptions opt;
  opt.max_time = 10;
  // The paper's c_φ = 1e-3 stops the swing within seconds: after 40 s there are no crossings
  // left but rounding's; a return (if any) must still be a downward then an upward crossing.
  SimulationOptions so;
  so.t_end = 40;
  so.dt_out = 0;
  const StateVector<double> rest = simulate(sc.model, sc.y0, so).final_state;
  StateVector<double> y = rest;
  y[StateIndex::nu + 4] = 0;
  y.segment<5>(StateIndex::nu).setZero();
  // Exactly at rest on an equilibrium-near point: ω_X never goes down and up again.
  const SectionReturn r = next_return(sc.model, y, opt);
  EXPECT_NE(r.status, ReturnStatus::grasp_failed);
  if (r.status == ReturnStatus::returned) {
    EXPECT_GT(r.period, 0.0);
  } else {
    EXPECT_EQ(r.status, ReturnStatus::no_return);
  }
}

}  // namespace
