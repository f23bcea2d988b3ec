// The closed loop's return map as an orbit problem (analysis/closed_loop_orbit.hpp): the
// monodromy from the variational equations against differences of the return map, and an
// undamped small swing at the paper's X_d, which has no periodic orbit (LaSalle: it loses
// energy every period) — the solve says "drifts", and its drift per period is the energy
// identity's loss and the members' drift that a simulation of the following periods shows.
#include <cmath>

#include <gtest/gtest.h>

#include "softpinch/analysis/closed_loop_orbit.hpp"
#include "softpinch/analysis/family_member.hpp"
#include "softpinch/analysis/hopf.hpp"
#include "softpinch/analysis/section_return.hpp"
#include "softpinch/analysis/stability.hpp"
#include "paper_equilibrium.hpp"
#include "test_support.hpp"

namespace softpinch::analysis {
namespace {

struct SmallSwing {
  Model model;
  StateVector<double> start;
};

// A 0.05 rad swing along the spin mode of the paper's X_d, undamped, landed on Σ.
const SmallSwing& small_swing() {
  static const SmallSwing s = [] {
    const test::PaperEquilibrium& e = test::paper();
    SmallSwing out{with_spin_damping(e.model, 0.0), {}};
    const std::optional<StateVector<double>> y = spin_mode_start(out.model, e.X, 0.05);
    EXPECT_TRUE(y.has_value());
    const SectionReturn land = land_on_section(out.model, *y, ReturnOptions{});
    EXPECT_EQ(land.status, ReturnStatus::returned);
    out.start = land.y;
    return out;
  }();
  return s;
}

TEST(ClosedLoopOrbit, TheSpinModeStartIsATurningPointOfTheRequestedSwing) {
  const test::PaperEquilibrium& e = test::paper();
  const Model m = with_spin_damping(e.model, 0.0);
  const std::optional<StateVector<double>> y = spin_mode_start(m, e.X, 0.05);
  ASSERT_TRUE(y.has_value());
  EXPECT_EQ((*y)[StateIndex::nu + 4], 0.0);
  EXPECT_NEAR(std::abs(spin_angle_of(configuration_of(*y)) - spin_angle_of(e.X)), 0.05, 1e-3);
  Workspace<double> ws;
  StateVector<double> f;
  closed_loop_rhs(m, *y, ws, f);
  EXPECT_GT(f[StateIndex::nu + 4], 0.0);  // Σ's side: ω̇_X > 0
}

// ∂P on Σ, (I − f_T e_sᵀ/f_T,s) M, against central differences of the plain return map
// (section_return.hpp at tight tolerances) in every direction along Σ.
TEST(ClosedLoopOrbit, TheMonodromyIsTheReturnMapsDerivative) {
  const SmallSwing& s = small_swing();
  const ClosedLoopOrbitProblem problem(s.model, VariationalControl{});
  const ReturnStep st = problem.step(s.start);
  ASSERT_TRUE(st.ok) << st.failure;
  Eigen::MatrixXd salt = Eigen::MatrixXd::Identity(14, 14);
  salt.col(13) -= st.field_return / st.field_return[13];
  const Eigen::MatrixXd DP = salt * st.monodromy;
  // An autonomous flow carries its own field: M f(y0) = f(y_T).
  EXPECT_LE((st.monodromy * st.field_start - st.field_return).cwiseAbs().maxCoeff(),
            1e-7 * st.field_return.cwiseAbs().maxCoeff());
  ReturnOptions tight;
  tight.rtol = 1e-12;
  tight.atol = 1e-14;
  const StateVector<double> P0 = next_return(s.model, s.start, tight).y;
  const Eigen::VectorXd scale = problem.scale();
  double worst = 0;
  for (int j = 0; j < 13; ++j) {
    const double h = 1e-5 * scale[j];
    Eigen::VectorXd d = Eigen::VectorXd::Zero(14);
    d[j] = h;
    const SectionReturn plus = next_return(s.model, problem.retract(s.start, d), tight);
    d[j] = -h;
    const SectionReturn minus = next_return(s.model, problem.retract(s.start, d), tight);
    ASSERT_EQ(plus.status, ReturnStatus::returned);
    ASSERT_EQ(minus.status, ReturnStatus::returned);
    const Eigen::VectorXd fd = (state_difference(P0, plus.y) - state_difference(P0, minus.y)) / (2 * h);
    worst = std::max(worst, (fd - DP.col(j)).cwiseQuotient(scale).cwiseAbs().maxCoeff() * scale[j]);
  }
  EXPECT_LT(worst, 1e-4 * DP.cwiseAbs().maxCoeff()) << worst;
}

TEST(ClosedLoopOrbit, AnUndampedSmallSwingHasNoOrbitItDriftsAndLosesEnergy) {
  const SmallSwing& s = small_swing();
  const ClosedLoopOrbitProblem problem(s.model, VariationalControl{});
  const OrbitSolve<StateVector<double>> o = solve_orbit(problem, s.start, OrbitOptions{});
  ASSERT_EQ(o.status, OrbitStatus::drifts) << o.message;
  EXPECT_NEAR(o.period, 2 * M_PI / 12.6, 0.01);  // the spin mode's ~2 Hz
  // The pins held.
  EXPECT_LE((problem.pins(o.point) - problem.pins(s.start)).cwiseAbs().maxCoeff(), 1e-12);
  // One period from the unfolded point by the plain return map: the energy it loses is the
  // solve's, and the energy identity's dissipation.
  ReturnOptions ro;
  const SectionReturn back = next_return(s.model, o.point, ro);
  ASSERT_EQ(back.status, ReturnStatus::returned);
  const double lost = state_energy(s.model, back.y) - state_energy(s.model, o.point);
  const double dissipated = back.y[StateIndex::dissipated] - o.point[StateIndex::dissipated];
  EXPECT_LT(lost, 0.0);
  EXPECT_NEAR(lost, -dissipated, 1e-12);
  EXPECT_NEAR(o.pin_change[4], lost, 1e-3 * std::abs(lost));
  // The multipliers: the time's and four of the family near 1 (a small swing, not closed:
  // 1 + O(drift)); the swing's own is e^(σT) with σ the spin mode's growth rate at X_d at
  // c_φ = 0; the fingers' and tips' modes far inside the unit circle.
  const double sigma = analyse_stability(s.model, test::paper().X).spin.eigenvalue.real();
  int family = 0, time = 0, slow = 0;
  for (const FloquetMultiplier& m : o.multipliers) {
    if (m.kind == MultiplierKind::time) ++time;
    if (m.kind != MultiplierKind::nontrivial) {
      family += m.kind == MultiplierKind::family;
      EXPECT_NEAR(std::abs(m.value - 1.0), 0.0, 1e-3) << m.value;
      EXPECT_GT(m.alignment, 0.99);
    } else if (std::abs(m.value) > 0.5) {
      ++slow;
      EXPECT_NEAR(m.value.real(), std::exp(sigma * o.period), 1e-5) << m.value;
      EXPECT_EQ(m.value.imag(), 0.0);
    } else {
      EXPECT_LT(std::abs(m.value), 0.02);
    }
  }
  EXPECT_EQ(time, 1);
  EXPECT_EQ(family, 4);
  EXPECT_EQ(slow, 1);
}

// The unfolded point has its fast modes balanced: the following returns of a plain simulation
// move the pins at the solve's rate per period, with no transient.
TEST(ClosedLoopOrbit, TheDriftPerPeriodIsWhatTheFollowingPeriodsShow) {
  const SmallSwing& s = small_swing();
  const ClosedLoopOrbitProblem problem(s.model, VariationalControl{});
  const OrbitSolve<StateVector<double>> o = solve_orbit(problem, s.start, OrbitOptions{});
  ASSERT_EQ(o.status, OrbitStatus::drifts) << o.message;
  constexpr int kPeriods = 6;
  StateVector<double> y = o.point;
  for (int k = 0; k < kPeriods; ++k) {
    const SectionReturn r = next_return(s.model, y, ReturnOptions{});
    ASSERT_EQ(r.status, ReturnStatus::returned);
    y = r.y;
  }
  const Eigen::VectorXd per_period = (problem.pins(y) - problem.pins(o.point)) / kPeriods;
  for (int i = 0; i < kOrbitPins; ++i)
    EXPECT_NEAR(per_period[i], o.pin_change[i], 0.05 * std::abs(o.pin_change[i])) << "pin " << i;
}

}  // namespace
}  // namespace softpinch::analysis
