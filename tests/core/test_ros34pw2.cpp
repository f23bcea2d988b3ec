// ROS34PW2 (Ros34pw2 of ros34pw2.hpp, method ros34pw2 of simulate): the tables' transform,
// the orders of the steps and of the dense output on a nonlinear problem with an exact
// solution, the order kept with a wrong Jacobian (what makes it a W-method, and what its
// reuse of the Jacobian rests on), L-stability on a problem of stiffness 1e8, the Jacobian
// and the factorisation reused; on the closed loop: the run's energy identity and rolling
// constraint at every step, agreement with dopri5 at a large spin viscosity, events located
// as with dopri5, bit-identical reruns.
#include <cmath>

#include <gtest/gtest.h>

#include "softpinch/integrator.hpp"
#include "softpinch/simulator.hpp"
#include "method_checks.hpp"
#include "oscillator.hpp"
#include "riccati.hpp"
#include "stiff_relaxation.hpp"
#include "test_support.hpp"

namespace softpinch {
namespace {

using test::fixed_step;
using test::NoProjection;
using test::Riccati;
using test::RiccatiJacobian;
using test::Vec1;

// A fixed matrix for the Jacobian, whatever y is: W ≡ 0 makes the method explicit.
template <int W>
struct FixedJacobian {
  void operator()(double, const Vec1&, Eigen::Matrix<double, 1, 1>& J) const { J(0, 0) = W; }
};

template <class Jacobian>
using RosRiccati = Ros34pw2<1, Riccati, Jacobian, NoProjection<Vec1>>;
template <class Jacobian = RiccatiJacobian>
RosRiccati<Jacobian> riccati_with_step(double h) {
  return RosRiccati<Jacobian>(Riccati{}, Jacobian{}, {}, fixed_step(h));
}

// The transformed coefficients reproduce the published method: with Γ⁻¹ Γ = I, the
// weights m Γ = b, and the order conditions of order 3 on b, α and Γ (HNW II, Table 7.1,
// with β = α + Γ): Σb = 1, Σ b β = 1/2 − γ, Σ b α² = 1/3, Σ b β β = 1/6 − γ + γ².
TEST(Ros34pw2, TheTablesMeetTheOrderConditions) {
  using namespace ros34pw2;
  constexpr double kTol = 1e-15;  // the published digits: 17 significant
  Row b_again{};
  for (int j = 0; j < kStages; ++j)
    for (int k = 0; k < kStages; ++k) b_again[j] += kM[k] * kGammaTable[k][j];
  double sum_b = 0, b_beta = 0, b_alpha2 = 0, b_beta_beta = 0;
  double alpha_sum[kStages] = {}, beta_sum[kStages] = {};
  for (int i = 0; i < kStages; ++i)
    for (int j = 0; j < i; ++j) {
      alpha_sum[i] += kAlpha[i][j];
      beta_sum[i] += kAlpha[i][j] + kGammaTable[i][j];
    }
  for (int i = 0; i < kStages; ++i) {
    EXPECT_NEAR(b_again[i], kB[i], kTol) << "stage " << i;
    sum_b += kB[i];
    b_beta += kB[i] * beta_sum[i];
    b_alpha2 += kB[i] * alpha_sum[i] * alpha_sum[i];
    double inner = 0;
    for (int j = 0; j < i; ++j) inner += (kAlpha[i][j] + kGammaTable[i][j]) * beta_sum[j];
    b_beta_beta += kB[i] * inner;
  }
  EXPECT_NEAR(sum_b, 1.0, kTol);
  EXPECT_NEAR(b_beta, 0.5 - kGamma, kTol);
  EXPECT_NEAR(b_alpha2, 1.0 / 3.0, kTol);
  EXPECT_NEAR(b_beta_beta, 1.0 / 6.0 - kGamma + kGamma * kGamma, kTol);
}

// Global error at t = 1 of n fixed steps on tan t: third order, ×2³ per halving. A Jacobian
// serves kJacobianAge steps, so J differs from ∂f/∂y by O(50 h) and the errors of the
// pieces cancel at first: the rate reaches 3 from below (measured 2.21, 2.68, 2.82, 2.92
// over n = 320 … 2560, errors 2.6e-8 … 7.7e-11); within 0.2 of 3 from n = 1280.
TEST(Ros34pw2, StepsAreThirdOrder) {
  using Stepper = RosRiccati<RiccatiJacobian>;
  test::expect_global_order(riccati_with_step<>, 1.0, {640, 1280, 2560}, 3.0, 0.2, [](const Stepper& s, int n) {
    EXPECT_EQ(s.jacobians(), (n + Stepper::kJacobianAge - 1) / Stepper::kJacobianAge);
    EXPECT_LE(s.decompositions(), s.jacobians() + 1) << "h changes only for the last step's rounding";
  });
}

// The W-method's property: any fixed matrix for the Jacobian keeps the third order (W ≡ 0,
// an explicit method, measured 3.00, 3.00, 3.00; W ≡ 5: 3.19, 3.09, 3.05; W ≡ −5: 2.87,
// 2.93, 2.97), only the error constant moves. RODAS4, which needs the exact Jacobian, drops
// to the first order with W ≡ −5 (measured 1.20, 1.15, 1.09).
TEST(Ros34pw2, AnyMatrixForTheJacobianKeepsTheOrder) {
  auto none = [](const auto&, int) {};
  test::expect_global_order(riccati_with_step<FixedJacobian<0>>, 1.0, {40, 80, 160, 320}, 3.0, 0.2, none);
  test::expect_global_order(riccati_with_step<FixedJacobian<5>>, 1.0, {40, 80, 160, 320}, 3.0, 0.2, none);
  test::expect_global_order(riccati_with_step<FixedJacobian<-5>>, 1.0, {40, 80, 160, 320}, 3.0, 0.2, none);
  auto rodas = [](double h) {
    return Rodas4<1, Riccati, FixedJacobian<-5>, NoProjection<Vec1>>(Riccati{}, {}, {}, fixed_step(h));
  };
  test::expect_global_order(rodas, 1.0, {80, 160, 320}, 1.0, 0.25, none);
}

// One step of h = 0.2/n from the exact y(t0), t0 = 1.0: the Hermite interpolant's local
// error inside the step is O(h⁴) (order 3), ×2⁴ per halving; the step's end O(h⁴) too.
TEST(Ros34pw2, DenseOutputIsThirdOrder) {
  constexpr double t0 = 1.0;
  test::expect_one_step_rates(riccati_with_step<>, t0, 0.2, {8, 16, 32, 64}, 4.0, 0.2, 16, 3.8, 32);
  test::expect_dense_output_ends_at_the_step(riccati_with_step<>, t0);
}

// Prothero–Robinson with λ = 1e8 (stiff_relaxation.hpp, as test_rodas4): an explicit method
// would need some 3e8 steps on [0, 10]; the L-stable, stiffly accurate method follows the
// smooth solution.
using ProtheroRobinson = test::Relaxation<test::ConstantStiffness>;
using ProtheroRobinsonJacobian = test::RelaxationJacobian<test::ConstantStiffness>;

// Measured: 73 steps, the steps' ends within 3.3e-7 of cos τ and the Hermite interpolant
// within 5.6e-5 (the interpolant is not error-controlled; h_max bounds it).
TEST(Ros34pw2, LStableOnAStiffProblem) {
  StepControl ctl;
  ctl.rtol = 1e-6;
  ctl.atol = 1e-8;
  ctl.h_max = 0.5;
  Ros34pw2<2, ProtheroRobinson, ProtheroRobinsonJacobian, NoProjection<test::Vec2>> s({}, {}, {}, ctl);
  s.reset(0.0, test::Vec2(0.0, 1.0));
  double at_steps = 0, dense = 0;
  while (s.t() < 10.0) {
    ASSERT_TRUE(s.step(10.0));
    at_steps = std::max(at_steps, std::abs(s.y()[1] - std::cos(s.y()[0])));
    const test::Vec2 y = s.interpolate(0.5 * (s.t_prev() + s.t()));
    dense = std::max(dense, std::abs(y[1] - std::cos(y[0])));
  }
  EXPECT_LT(s.accepted(), 200);
  constexpr double kTol = 1e-6;  // rtol on |v| ≤ 1
  EXPECT_LT(at_steps, kTol);
  EXPECT_LT(dense, 1e-3);
  EXPECT_LT(s.jacobians(), s.accepted() / 2) << "reused";
}

// A stiffness that grows, λ(τ) = 10^(1+τ) on Prothero–Robinson's problem (stiff_relaxation.hpp): a reused
// Jacobian soon underestimates it, the step fails, and the retry takes a new Jacobian at
// its start (the old one may be why it failed). Measured: 351 Jacobians for 1,772 steps
// (their age alone would ask for 36), the solution within 1.4e-6 of cos τ.
struct GrowingStiffness {
  static double lambda(double tau) { return std::pow(10.0, 1 + tau); }
  static double dlambda(double tau) { return lambda(tau) * std::log(10.0); }
};

TEST(Ros34pw2, ARejectionTakesAFreshJacobian) {
  StepControl ctl;
  ctl.rtol = 1e-6;
  ctl.atol = 1e-8;
  ctl.h_max = 1.0;
  Ros34pw2<2, test::Relaxation<GrowingStiffness>, test::RelaxationJacobian<GrowingStiffness>, NoProjection<test::Vec2>> s(
      {}, {}, {}, ctl);
  s.reset(0.0, test::Vec2(0.0, 1.0));
  double error = 0;
  while (s.t() < 6.0) {
    const long j0 = s.jacobians(), r0 = s.rejected();
    ASSERT_TRUE(s.step(6.0));
    error = std::max(error, std::abs(s.y()[1] - std::cos(s.y()[0])));
    if (s.rejected() > r0) {
      EXPECT_GT(s.jacobians(), j0) << "t = " << s.t();
    }
  }
  constexpr long kAge = decltype(s)::kJacobianAge;
  EXPECT_GT(s.jacobians(), 5 * ((s.accepted() + kAge - 1) / kAge)) << "more than their age alone asks for";
  EXPECT_LT(error, 1e-5);  // 10 × rtol
}

// ---- On the closed loop ----------------------------------------------------------------

TEST(Ros34pw2Simulation, PaperRunIsHealthy) {
  const test::Scenario sc;
  test::expect_healthy_samples(sc, test::run(sc.model, sc.y0, test::run_with(Method::ros34pw2, 6.0, 0.01)), 6.0);
}

// c_φ = 10: dopri5 takes its stability-limited steps, ros34pw2 the steps the motion needs
// at rtol 1e-10, and both reach the same state.
TEST(Ros34pw2Simulation, AStiffSpinViscosityInFewStepsAndTheSameMotion) {
  const SimulationResult a = test::expect_stiff_viscosity_as_dopri5(Method::ros34pw2, 5);
  EXPECT_EQ(a.ros34pw2_steps, a.steps);
}

// c_φ = 1e5: after the start's transient the steps are held at h_max.
TEST(Ros34pw2Simulation, AnyLargeSpinViscosityRuns) { test::expect_huge_viscosity_runs(Method::ros34pw2, 20000); }

TEST(Ros34pw2Simulation, RerunsAreBitIdentical) { test::expect_bit_identical_reruns(Method::ros34pw2); }

// Events located on the Hermite interpolant, third order as the steps: the event times
// agree with dopri5's to 1e-8 s, as RODAS4's.
constexpr double kEventTimeTol = 1e-8;

TEST(Ros34pw2Simulation, PastRimIsLocated) { test::expect_past_rim_as_dopri5(Method::ros34pw2, kEventTimeTol); }

TEST(Ros34pw2Simulation, ContactLostIsLocated) { test::expect_contact_lost_as_dopri5(Method::ros34pw2, kEventTimeTol); }

}  // namespace
}  // namespace softpinch
