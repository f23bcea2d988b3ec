// Pseudo-arclength continuation (analysis/softpinch/analysis/continuation.hpp), how branches
// end and what they detect, on problems known in closed form (support/continuation_problems.hpp,
// with the tolerances): the zero check, the Hopf point of the Brusselator, stops at a value or a
// condition, step limits and interrupts, failures with a reason, exact derivatives, names.
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "continuation_problems.hpp"

namespace softpinch::analysis {
namespace {

using namespace test_problems;

TEST(Continuation, ZeroCheckFailsWhenTheFamilyHasNoZero) {
  // The same family with a spectrum shifted by −0.5: no eigenvalue is zero, and the check says so.
  struct Shifted : CircleFamily {
    Eigen::VectorXcd spectrum(const Point& X, double p) const {
      return (CircleFamily::spectrum_at(X, p).array() - 0.5).matrix();
    }
  };
  const Shifted problem;
  const Branch<Eigen::VectorXd> b = continue_branch(problem, vec({1.0, 0.0, 0.0}), 0.0, 0.2);
  ASSERT_EQ(b.end, BranchEnd::reached_end) << b.end_detail;
  for (const auto& pt : b.points) {
    EXPECT_FALSE(pt.zeros_ok);
    ASSERT_EQ(pt.zero_eigenvalues.size(), 1);
    EXPECT_NEAR(pt.zero_eigenvalues[0].real(), -0.5, 1e-12);
  }
}

TEST(Continuation, HopfOfTheBrusselator) {
  const Brusselator<2> problem;
  const Branch<Eigen::VectorXd> b = continue_branch(problem, vec({2.0, 1.5}), 3.0, 7.0);
  ASSERT_EQ(b.end, BranchEnd::reached_end) << b.end_detail;
  expect_arclength_order(b);
  ASSERT_EQ(b.special.size(), 1u);
  const auto& h = b.special[0];
  EXPECT_EQ(h.type, SpecialPointType::hopf);
  EXPECT_TRUE(h.refined);
  EXPECT_NEAR(h.p, 5.0, kRefine * 5.0);
  EXPECT_NEAR(h.eigenvalue.imag(), 2.0, kRefine * 2.0);
  EXPECT_LT(std::abs(h.eigenvalue.real()), kRefine);
  EXPECT_LE(h.precision, kRefine);
  EXPECT_NEAR(h.X[0], 2.0, kOnBranch);
  EXPECT_NEAR(h.X[1], 2.5, kRefine * 2.5);
  for (const auto& pt : b.points) {
    EXPECT_LT(problem.residual_norm(pt.X, pt.p), kOnBranch);
    EXPECT_EQ(pt.stable, pt.p < 5.0) << "p = " << pt.p;
    EXPECT_NEAR(pt.spectral_abscissa, (pt.p - 5.0) / 2, 1e-12);
  }
  EXPECT_EQ(b.points.back().p, 7.0);
  EXPECT_NEAR(b.points.back().X[1], 3.5, kOnBranch);
}

TEST(Continuation, DownwardsOverAFamilyEndsExactlyAtStop) {
  // START above STOP: p falls from 7 to 3. The third coordinate z is the family (one zero
  // eigenvalue); the phase condition keeps it.
  const Brusselator<3> problem;
  const Branch<Eigen::VectorXd> b = continue_branch(problem, vec({2.0, 3.5, 0.3}), 7.0, 3.0);
  ASSERT_EQ(b.end, BranchEnd::reached_end) << b.end_detail;
  ASSERT_EQ(b.special.size(), 1u);
  EXPECT_EQ(b.special[0].type, SpecialPointType::hopf);
  EXPECT_NEAR(b.special[0].p, 5.0, kRefine * 7.0);
  EXPECT_NEAR(b.special[0].eigenvalue.imag(), 2.0, kRefine * 2.0);
  for (std::size_t k = 1; k < b.points.size(); ++k) EXPECT_LT(b.points[k].p, b.points[k - 1].p);
  for (const auto& pt : b.points) {
    EXPECT_LT(pt.tangent[3], 0);
    ASSERT_EQ(pt.zero_eigenvalues.size(), 1);
    EXPECT_TRUE(pt.zeros_ok);
    EXPECT_EQ(pt.eigenvalues.size(), 2);
    EXPECT_EQ(pt.stable, pt.p < 5.0);
    EXPECT_NEAR(pt.X[2], 0.3, kOnBranch);
  }
  const auto& last = b.points.back();
  EXPECT_EQ(last.p, 3.0);
  EXPECT_NEAR(last.X[0], 2.0, kOnBranch);
  EXPECT_NEAR(last.X[1], 1.5, kOnBranch);
}

TEST(Continuation, StopsAtAConditionByName) {
  // y = p/2 along the branch; "y_limit" fails beyond y = 3.1, i.e. past p = 6.2.
  Brusselator<2> problem;
  problem.stop = [](const Eigen::VectorXd& X, double) { return X[1] > 3.1 ? std::string("y_limit") : std::string(); };
  const Branch<Eigen::VectorXd> b = continue_branch(problem, vec({2.0, 1.5}), 3.0, 7.0);
  ASSERT_EQ(b.end, BranchEnd::stopped_at_condition) << b.end_detail;
  EXPECT_EQ(b.end_detail, "y_limit");
  const auto& last = b.points.back();
  EXPECT_LE(last.X[1], 3.1);
  EXPECT_NEAR(last.p, 6.2, kRefine * std::max(6.2, b.parameter_scale));
  ASSERT_EQ(b.special.size(), 1u);  // the Hopf at 5 lies before the boundary
  EXPECT_NEAR(b.special[0].p, 5.0, kRefine * 5.0);
}

TEST(Continuation, MaxStepsAndInterrupt) {
  const Brusselator<2> problem;
  ContinuationOptions opt;
  opt.max_steps = 3;
  const Branch<Eigen::VectorXd> b = continue_branch(problem, vec({2.0, 1.5}), 3.0, 7.0, opt);
  EXPECT_EQ(b.end, BranchEnd::max_steps);
  EXPECT_EQ(b.steps, 3);
  EXPECT_EQ(b.points.size(), 4u);
  EXPECT_LT(b.points.back().p, 7.0);

  int calls = 0;
  const Branch<Eigen::VectorXd> c =
      continue_branch(problem, vec({2.0, 1.5}), 3.0, 7.0, {}, [&](const BranchPoint<Eigen::VectorXd>&) {
        return ++calls < 2;
      });
  EXPECT_EQ(c.end, BranchEnd::interrupted);
  EXPECT_EQ(calls, 2);
  EXPECT_EQ(c.points.size(), 2u);
}

TEST(Continuation, FailuresEndTheBranchWithAReason) {
  ContinuationOptions opt;
  opt.ds = 0.1;
  {  // The residual throws past p = 0.5 and no condition names it: the steps shrink to ds_min.
    Parabola problem;
    problem.throw_above = 0.5;
    const Branch<Eigen::VectorXd> b = continue_branch(problem, vec({1.0}), 0.0, 2.0, opt);
    EXPECT_EQ(b.end, BranchEnd::corrector_failed);
    EXPECT_NE(b.end_detail.find("outside the model"), std::string::npos) << b.end_detail;
    EXPECT_GT(b.points.back().p, 0.4);
    for (const auto& pt : b.points) EXPECT_LE(pt.p, 0.5);
  }
  {  // An exception outside a corrector solve.
    Parabola problem;
    problem.spectrum_throws = true;
    const Branch<Eigen::VectorXd> b = continue_branch(problem, vec({1.0}), 0.0, 2.0, opt);
    EXPECT_EQ(b.end, BranchEnd::error);
    EXPECT_EQ(b.end_detail, "no spectrum here");
  }
  {  // x² + p + 1 = 0 has no solution: the start is not an equilibrium.
    Parabola problem;
    problem.c = -1;
    const Branch<Eigen::VectorXd> b = continue_branch(problem, vec({1.0}), 0.0, 2.0, opt);
    EXPECT_EQ(b.end, BranchEnd::invalid_input);
    EXPECT_TRUE(b.points.empty());
  }
  {  // Scales of the wrong size.
    CircleFamily problem;
    problem.W = vec({1.0, 1.0});
    const Branch<Eigen::VectorXd> b = continue_branch(problem, vec({1.0, 0.0, 0.0}), 0.0, 1.0);
    EXPECT_EQ(b.end, BranchEnd::invalid_input);
  }
  {  // A start outside the admissible set.
    Brusselator<2> problem;
    problem.stop = [](const Eigen::VectorXd&, double) { return std::string("tip_crushed"); };
    const Branch<Eigen::VectorXd> b = continue_branch(problem, vec({2.0, 1.5}), 3.0, 7.0);
    EXPECT_EQ(b.end, BranchEnd::stopped_at_condition);
    EXPECT_EQ(b.end_detail, "tip_crushed");
  }
}

TEST(Continuation, ExactDerivativesMatchCentralDifferences) {
  const Mixed problem;
  const Eigen::VectorXd base = vec({0.3, -0.7, 0.5});
  const Eigen::VectorXd w = vec({0.01, 0.02, -0.03});
  const double p = 0.8, h = 1e-6;
  const ChartDerivatives d = chart_derivatives(problem, base, w, p);
  ASSERT_TRUE(d.valid) << d.detail;
  EXPECT_LT((d.F - problem.residual(base, w, p)).norm(), 1e-15);
  const Eigen::VectorXd Fp_fd = (problem.residual(base, w, p + h) - problem.residual(base, w, p - h)) / (2 * h);
  EXPECT_LT((d.F_p - Fp_fd).lpNorm<Eigen::Infinity>(), kFd * std::max(1.0, d.F_p.lpNorm<Eigen::Infinity>()));
  EXPECT_GT(d.F_p.lpNorm<Eigen::Infinity>(), 0.1);  // not trivially zero
  for (int j = 0; j < 3; ++j) {
    Eigen::VectorXd e = Eigen::VectorXd::Zero(3);
    e[j] = h;
    const Eigen::VectorXd col = (problem.residual(base, Eigen::VectorXd(w + e), p) -
                                 problem.residual(base, Eigen::VectorXd(w - e), p)) / (2 * h);
    EXPECT_LT((d.F_w.col(j) - col).lpNorm<Eigen::Infinity>(), kFd * std::max(1.0, d.F_w.lpNorm<Eigen::Infinity>()));
  }
  // Through a nonlinear retraction too.
  const CircleFold circle;
  const Eigen::Vector2d X(std::cos(2.0), std::sin(2.0));
  const ChartDerivatives c = chart_derivatives(circle, X, vec({0.1}), 0.4);
  ASSERT_TRUE(c.valid);
  EXPECT_NEAR(c.F_w(0, 0), -std::sin(2.1), 1e-15);
  EXPECT_NEAR(c.F_p[0], 1.0, 1e-15);
}

TEST(Continuation, NamesOfEndsAndTypes) {
  EXPECT_EQ(phase_condition_name(PhaseCondition::previous), "previous");
  EXPECT_EQ(phase_condition_name(PhaseCondition::midpoint), "midpoint");
  EXPECT_EQ(parse_phase_condition("midpoint"), PhaseCondition::midpoint);
  EXPECT_EQ(parse_phase_condition("previous"), PhaseCondition::previous);
  EXPECT_FALSE(parse_phase_condition("trapezoid").has_value());
  EXPECT_EQ(ContinuationOptions{}.phase, PhaseCondition::midpoint);
  EXPECT_EQ(branch_end_name(BranchEnd::stopped_at_condition), "stopped_at_condition");
  EXPECT_EQ(branch_end_name(BranchEnd::returned_to_start), "returned_to_start");
  EXPECT_EQ(special_point_type_name(SpecialPointType::hopf), "hopf");
  EXPECT_EQ(special_point_type_name(SpecialPointType::fold), "fold");
}

}  // namespace
}  // namespace softpinch::analysis
