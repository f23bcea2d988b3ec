// The Hopf point of the spin mode in c_φ (analysis/hopf.hpp): the affine Jacobian, the located
// point against direct linearisations and against simulations on both sides of it, and the
// two-parameter curve c_φ*(k) along a stiffness branch and where it reaches 0. (Its files:
// app/test_hopf_curve_files.cpp; `softpinch stability --hopf`: cli/test_hopf_cli.cpp.)
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "hopf_fixture.hpp"
#include "spin_envelope.hpp"
#include "test_support.hpp"

namespace {

using namespace softpinch;
using namespace softpinch::analysis;
using namespace softpinch::test;

// ---- The affine form -----------------------------------------------------------------------

TEST(HopfPencil, JacobianIsAffineInSpinDamping) {
  const PaperEquilibrium& e = paper();
  const DampingPencil P = damping_pencil(e.model, e.X, 1e-3);
  // J1 = ∂J/∂c_φ: the spin torque −c_φ (e_xᵀω_s) e_x vanishes at rest and enters only the
  // accelerations, so J1 is zero outside the block (ν̇ rows, ν columns).
  EXPECT_EQ(P.J1.topRows<9>().cwiseAbs().maxCoeff(), 0.0);
  const double config_block = P.J1.bottomLeftCorner<5, 9>().cwiseAbs().maxCoeff();
  const double velocity_block = P.J1.bottomRightCorner<5, 5>().cwiseAbs().maxCoeff();
  EXPECT_LE(config_block, 1e-9 * velocity_block);
  EXPECT_GT(velocity_block, 1e3);  // ~ 1/I_XX [1/(kg m²)]
  // J(c) against J0 + c J1, row by row relative to the row's largest term: rounding only
  // (a few ulps of J's entries; 1e-13 leaves room for the difference quotient's J1).
  for (double c : {0.0, 4.5e-8, 1e-6, 3e-4, 1e-2, 0.3}) {
    const Matrix14 J = closed_loop_jacobian(with_spin_damping(e.model, c), e.X);
    const Matrix14 A = P.J0 + c * P.J1;
    for (int i = 0; i < kNz; ++i) {
      const double scale = (P.J0.row(i).cwiseAbs() + c * P.J1.row(i).cwiseAbs()).maxCoeff();
      EXPECT_LE((J.row(i) - A.row(i)).cwiseAbs().maxCoeff(), 1e-13 * scale) << "c = " << c << ", row " << i;
    }
  }
}

TEST(HopfPencil, EigenvalueDerivativeMatchesDifferences) {
  const PaperEquilibrium& e = paper();
  const DampingPencil P = damping_pencil(e.model, e.X);
  const double c = 1e-6, h = 1e-8;
  const SpinOfPencil s = spin_of_pencil(e.model, e.X, P.J0, P.J1, c);
  ASSERT_TRUE(s.found);
  // λ(c) of directly linearised models: central difference, O(h²) with λ nearly affine here.
  const std::complex<double> lp = direct(e.model, e.X, c + h).spin.eigenvalue;
  const std::complex<double> lm = direct(e.model, e.X, c - h).spin.eigenvalue;
  const std::complex<double> fd = (lp - lm) / (2 * h);
  EXPECT_NEAR(s.derivative.real(), fd.real(), 1e-5 * std::abs(s.derivative.real()));
  EXPECT_NEAR(s.eigenvalue.real(), direct(e.model, e.X, c).spin.eigenvalue.real(), 1e-9);
}

// ---- The Hopf point at the paper equilibrium -------------------------------------------------

TEST(Hopf, LocatedWhereTheSpinModeCrossesTheImaginaryAxis) {
  const PaperEquilibrium& e = paper();
  const DampingHopf& h = paper_hopf();
  ASSERT_EQ(h.status, HopfStatus::located) << h.message;
  RecordProperty("c_phi_star", shortest(h.c_star));
  RecordProperty("frequency_hz", shortest(h.frequency_hz));
  EXPECT_LE(h.relative_precision, 1e-10);
  EXPECT_LE(h.rounding_floor, 1e-10);
  EXPECT_GT(h.re_at_zero, 0);          // growing without damping
  EXPECT_LT(h.re_derivative, 0);       // transversal: damping pulls it left
  // The values at this equilibrium (measured: c_phi* = 4.5517493e-8 N m s, f = 2.0084108 Hz; the
  // stored equilibrium of the command's tests, another point of the same family, gives
  // 4.5645209e-8 and 2.0084346 Hz, the paper's 2.008 Hz). Deterministic code from a fixed
  // start: located to 1e-10 relative, after a 30 s run at rtol 1e-11 whose rounding moves
  // the end point far less than 1e-6 relative of c*; 1e-6 relative leaves room for another
  // libm or FMA.
  EXPECT_NEAR(h.c_star, 4.5517493e-8, 1e-6 * 4.5517493e-8);
  EXPECT_NEAR(h.frequency_hz, 2.0084108, 1e-6 * 2.0084108);
  EXPECT_GT(h.spin_share, 0.8);
  // Linearised directly at c*: Re λ_spin = 0 to rounding, ~1e-10 of |λ|.
  const StabilityReport at = direct(e.model, e.X, h.c_star);
  EXPECT_LE(std::abs(at.spin.eigenvalue.real()), 1e-10 * std::abs(at.spin.eigenvalue)) << at.spin.eigenvalue;
  EXPECT_NEAR(at.spin.eigenvalue.imag(), h.eigenvalue.imag(), 1e-9 * std::abs(h.eigenvalue));
  // 3 % either side: opposite signs, at the rates the transversality predicts (Re λ is
  // affine in c to 1e-4 over this range), and opposite verdicts.
  const StabilityReport below = direct(e.model, e.X, 0.97 * h.c_star), above = direct(e.model, e.X, 1.03 * h.c_star);
  EXPECT_GT(below.spin.eigenvalue.real(), 0);
  EXPECT_LT(above.spin.eigenvalue.real(), 0);
  const double predicted = 0.03 * h.c_star * std::abs(h.re_derivative);
  EXPECT_NEAR(below.spin.eigenvalue.real(), predicted, 1e-4 * predicted);
  EXPECT_NEAR(above.spin.eigenvalue.real(), -predicted, 1e-4 * predicted);
  EXPECT_EQ(below.verdict, Verdict::unstable);
  EXPECT_EQ(above.verdict, Verdict::stable_on_family);
  // The result does not depend on the reference value of the difference quotient J1.
  HopfOptions other;
  other.reference_c = 0.1;
  const DampingHopf h2 = locate_damping_hopf(e.model, e.X, other);
  EXPECT_NEAR(h2.c_star, h.c_star, 1e-10 * h.c_star);
}

TEST(Hopf, StatusesWithoutACrossing) {
  const PaperEquilibrium& e = paper();
  const DampingHopf& h = paper_hopf();
  // Searched only below c*: the spin grows throughout.
  HopfOptions low;
  low.c_max = 0.5 * h.c_star;
  const DampingHopf none = locate_damping_hopf(e.model, e.X, low);
  EXPECT_EQ(none.status, HopfStatus::no_crossing_found) << none.message;
  EXPECT_FALSE(std::isfinite(none.c_star));
  // The soft end of the stiffness branch: stable without damping, and Re λ(0) says how much.
  const CurveInput& soft = stiffness_branch().back();
  const DampingHopf s = locate_damping_hopf(soft.model, soft.X);
  EXPECT_EQ(s.status, HopfStatus::spin_stable_without_damping) << s.message;
  const StabilityReport r0 = direct(soft.model, soft.X, 0);
  EXPECT_LT(s.re_at_zero, 0);
  EXPECT_NEAR(s.re_at_zero, r0.spin.eigenvalue.real(), 1e-9);
  // A configuration that is no state at all: failed, with a message, nothing thrown.
  Configuration<double> bad = e.X;
  bad.x[0] = std::nan("");
  const DampingHopf f = locate_damping_hopf(e.model, bad);
  EXPECT_EQ(f.status, HopfStatus::failed);
  EXPECT_FALSE(f.message.empty());
}

// ---- Simulations on both sides -----------------------------------------------------------------

// At c*(1 ∓ ε), ε = 0.5, the spin mode's rate is ±ε c*|dRe λ/dc| ≈ ±9e-4 /s: over 100 s
// (200 periods) its amplitude changes by ±9 %. Started along the mode, nothing else is
// excited, so the envelope is exponential from t = 0. Error budget of the fitted rate,
// relative to |Re λ|: the dopri5 run at rtol 1e-11 and the parabolic peaks (sampled at 1e-3 s,
// 1/500 of a period) ~1e-7; the nonlinearity, an O(a²) shift of the rate, ~2e-7 at a = 1e-3
// rad/s (measured: 2e-5 at a = 1e-2, and the two amplitudes below agree). Tolerance 1e-5.
TEST(HopfSimulation, SpinGrowsBelowAndDecaysAboveAtThePredictedRates) {
  const PaperEquilibrium& e = paper();
  const DampingHopf& h = paper_hopf();
  ASSERT_EQ(h.status, HopfStatus::located);
  const double eps = 0.5, a = 1e-3, t_end = 100;
  double rates[3];
  const double factors[3] = {1 - eps, 1.0, 1 + eps};
  for (int side = 0; side < 3; ++side) {
    const double c = factors[side] * h.c_star;
    const double predicted = direct(e.model, e.X, c).spin.eigenvalue.real();
    const SpinEnvelope env = spin_envelope(e.model, e.X, c, a, t_end);
    ASSERT_EQ(env.status, Status::held);
    ASSERT_GT(env.t.size(), 150u);  // ~2 Hz for 100 s
    rates[side] = slope(env.t, env.log_amplitude);
    RecordProperty("fitted_rate_" + std::to_string(side), shortest(rates[side]));
    const double scale = std::abs(direct(e.model, e.X, (1 + eps) * h.c_star).spin.eigenvalue.real());
    EXPECT_NEAR(rates[side], predicted, 1e-5 * scale) << "c = " << c << " (" << factors[side] << " c*)";
    const double growth = env.log_amplitude.back() - env.log_amplitude.front();
    if (side == 0) {
      EXPECT_GT(growth, 0.05);  // grows by more than 5 %
    } else if (side == 2) {
      EXPECT_LT(growth, -0.05);  // decays by more than 5 %
    }
  }
  EXPECT_GT(rates[0], 0);
  EXPECT_LT(rates[2], 0);
  // At c* itself the amplitude stays put: the rate is zero to the same budget.
  EXPECT_LT(std::abs(rates[1]), 1e-5 * std::abs(rates[2]));
  // Three times the amplitude gives the same rate: the nonlinearity is negligible here.
  const SpinEnvelope big = spin_envelope(e.model, e.X, (1 + eps) * h.c_star, 3 * a, t_end);
  EXPECT_NEAR(slope(big.t, big.log_amplitude), rates[2], 1e-5 * std::abs(rates[2]));
}

// ---- The two-parameter curve c_φ*(k) ----------------------------------------------------------

TEST(HopfCurve, AgreesWithStabilityAtItsPoints) {
  const std::vector<CurveInput>& branch = stiffness_branch();
  ASSERT_EQ(branch.size(), 21u);
  const std::vector<HopfCurvePoint> curve = damping_hopf_curve(branch);
  ASSERT_EQ(curve.size(), branch.size());
  int located = 0, stable = 0;
  double previous = INFINITY;
  for (size_t i = 0; i < curve.size(); ++i) {
    const DampingHopf& h = curve[i].hopf;
    const CurveInput& b = branch[i];
    EXPECT_EQ(curve[i].parameter, b.parameter);
    if (h.status == HopfStatus::spin_stable_without_damping) {
      ++stable;
      EXPECT_LT(direct(b.model, b.X, 0).spin.eigenvalue.real(), 0) << "k = " << b.parameter;
      continue;
    }
    ASSERT_EQ(h.status, HopfStatus::located) << "k = " << b.parameter << ": " << h.message;
    ++located;
    EXPECT_EQ(stable, 0) << "located below a stable point: k = " << b.parameter;
    EXPECT_LE(h.relative_precision, 1e-10) << b.parameter;
    // At (k, c*(k)) the spin mode of the directly linearised closed loop is on the axis.
    const StabilityReport at = direct(b.model, b.X, h.c_star);
    EXPECT_LE(std::abs(at.spin.eigenvalue.real()), 1e-10 * std::abs(at.spin.eigenvalue)) << "k = " << b.parameter;
    EXPECT_GT(direct(b.model, b.X, 0.9 * h.c_star).spin.eigenvalue.real(), 0) << b.parameter;
    EXPECT_LT(direct(b.model, b.X, 1.1 * h.c_star).spin.eigenvalue.real(), 0) << b.parameter;
    // Softer tips need less damping along this branch (the study's finding, as a curve).
    EXPECT_LT(h.c_star, previous) << "k = " << b.parameter;
    previous = h.c_star;
    if (i % 5 == 0)
      RecordProperty("c_phi_star_at_k_" + shortest(b.parameter), shortest(h.c_star));
  }
  EXPECT_GT(located, 10);
  EXPECT_GT(stable, 0);
}

TEST(HopfCurve, ZeroOfTheCurveIsTheHopfPointAtZeroDamping) {
  const std::vector<HopfCurvePoint> curve = damping_hopf_curve(stiffness_branch());
  // From the branch points alone: the bracket and a secant estimate.
  const std::vector<HopfCurveZero> rough = hopf_curve_zeros(curve);
  ASSERT_EQ(rough.size(), 1u);
  EXPECT_FALSE(rough[0].refined);
  EXPECT_GT(rough[0].re_high, 0);  // stiffer: growing
  EXPECT_LT(rough[0].re_low, 0);   // softer: stable without damping
  EXPECT_GT(rough[0].parameter, rough[0].low);
  EXPECT_LT(rough[0].parameter, rough[0].high);
  // With branch points on demand: refined to |Δk| ≤ 1e-10 k.
  const std::vector<HopfCurveZero> fine = hopf_curve_zeros(curve, branch_point_at);
  ASSERT_EQ(fine.size(), 1u);
  const HopfCurveZero& z = fine[0];
  ASSERT_TRUE(z.located) << z.message;
  EXPECT_FALSE(z.refined);  // these branch points carry no path-error estimate
  EXPECT_TRUE(std::isnan(z.error));
  RecordProperty("k_at_zero", shortest(z.parameter));
  EXPECT_GE(z.parameter, rough[0].low);
  EXPECT_LE(z.parameter, rough[0].high);
  EXPECT_LT(z.iterations, 30);
  // The secant estimate of a 12 % bracket lies within a tenth of it of the root.
  EXPECT_NEAR(rough[0].parameter, z.parameter, 0.1 * (rough[0].high - rough[0].low));
  // At the root the undamped spin mode is on the imaginary axis (the branch point there,
  // linearised directly), and on either side of it it has the signs of the bracket.
  const std::optional<CurveInput> p = branch_point_at(z.parameter);
  ASSERT_TRUE(p);
  const StabilityReport at = direct(p->model, p->X, 0);
  EXPECT_LE(std::abs(at.spin.eigenvalue.real()), 1e-10 * std::abs(at.spin.eigenvalue)) << at.spin.eigenvalue;
  const std::optional<CurveInput> below = branch_point_at(z.parameter * (1 - 1e-3));
  const std::optional<CurveInput> above = branch_point_at(z.parameter * (1 + 1e-3));
  ASSERT_TRUE(below && above);
  EXPECT_LT(direct(below->model, below->X, 0).spin.eigenvalue.real(), 0);
  EXPECT_GT(direct(above->model, above->X, 0).spin.eigenvalue.real(), 0);
  // Just above the root c*(k) is tiny and located; just below there is none.
  EXPECT_EQ(locate_damping_hopf(above->model, above->X).status, HopfStatus::located);
  EXPECT_EQ(locate_damping_hopf(below->model, below->X).status, HopfStatus::spin_stable_without_damping);
}

}  // namespace
