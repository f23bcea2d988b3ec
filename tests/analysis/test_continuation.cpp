// Pseudo-arclength continuation (analysis/softpinch/analysis/continuation.hpp) on problems
// whose branches and folds are known in closed form (support/continuation_problems.hpp, with
// the tolerances): folds, families, the phase condition and its order of convergence.
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "continuation_problems.hpp"

namespace softpinch::analysis {
namespace {

using namespace test_problems;

TEST(Continuation, FoldOfParabolaIsRefinedAndTheBranchTurns) {
  const Parabola problem;
  ContinuationOptions opt;
  opt.ds = 0.05;
  const Branch<Eigen::VectorXd> b = continue_branch(problem, vec({1.0}), 0.0, 2.0, opt);
  ASSERT_EQ(b.end, BranchEnd::returned_to_start) << b.end_detail;
  expect_arclength_order(b);

  ASSERT_EQ(b.special.size(), 1u);
  const SpecialPoint<Eigen::VectorXd>& f = b.special[0];
  EXPECT_EQ(f.type, SpecialPointType::fold);
  EXPECT_TRUE(f.refined);
  EXPECT_NEAR(f.p, 1.0, kRefine);
  EXPECT_NEAR(f.X[0], 0.0, kRefine);
  EXPECT_LE(f.precision, kRefine);
  EXPECT_GT(f.iterations, 0);
  // The non-zero spectrum's real eigenvalue −2x crosses zero there.
  EXPECT_EQ(f.eigenvalue.imag(), 0.0);
  EXPECT_LT(std::abs(f.eigenvalue), 2 * kRefine);

  // Before the fold: x > 0, p rising, stable. After: x < 0, p falling, unstable.
  for (const auto& pt : b.points) {
    EXPECT_LT(std::abs(pt.X[0] * pt.X[0] + pt.p - 1), kOnBranch);
    EXPECT_NEAR(pt.tangent.norm(), 1.0, 1e-14);
    const bool after = pt.arclength > f.arclength;
    EXPECT_EQ(pt.X[0] < 0, after) << "p = " << pt.p;
    EXPECT_EQ(pt.tangent[1] < 0, after) << "p = " << pt.p;
    EXPECT_EQ(pt.stable, !after) << "p = " << pt.p;
  }
  // Ends exactly at p_start on the other half of the branch.
  EXPECT_EQ(b.points.back().p, 0.0);
  EXPECT_NEAR(b.points.back().X[0], -1.0, kOnBranch);
  EXPECT_GE(b.points.size(), 10u);
}

TEST(Continuation, FoldOfATwoEquationSystem) {
  TwoEquationFold problem;
  problem.W = vec({0.5, 2.0});
  ContinuationOptions opt;
  opt.ds = 0.05;
  const Branch<Eigen::VectorXd> b = continue_branch(problem, vec({1.0, 1.0}), 0.0, 2.0, opt);
  ASSERT_EQ(b.end, BranchEnd::returned_to_start) << b.end_detail;
  ASSERT_EQ(b.special.size(), 1u);
  const auto& f = b.special[0];
  EXPECT_EQ(f.type, SpecialPointType::fold);
  EXPECT_TRUE(f.refined);
  EXPECT_NEAR(f.p, 1.0, kRefine);
  EXPECT_NEAR(f.X[0], 0.0, kRefine);
  EXPECT_NEAR(f.X[1], 0.0, kRefine);
  EXPECT_LT(std::abs(f.eigenvalue), 2 * kRefine);  // 2x, not the −1
  for (const auto& pt : b.points) {
    EXPECT_LT(problem.residual_norm(pt.X, pt.p), kOnBranch);
    EXPECT_EQ(pt.tangent[2] < 0, pt.arclength > f.arclength);
  }
  EXPECT_EQ(b.points.back().p, 0.0);
  EXPECT_NEAR(b.points.back().X[0], -1.0, kOnBranch);
  EXPECT_NEAR(b.points.back().X[1], 1.0, kOnBranch);
}

TEST(Continuation, FoldOnTheCircleThroughANonlinearRetraction) {
  const CircleFold problem;
  ContinuationOptions opt;
  opt.ds = 0.1;
  const Eigen::Vector2d X0(0, 1);  // φ = π/2 at p = 1
  const Branch<Eigen::Vector2d> b = continue_branch(problem, X0, 1.0, 3.0, opt);
  ASSERT_EQ(b.end, BranchEnd::returned_to_start) << b.end_detail;
  expect_arclength_order(b);
  ASSERT_EQ(b.special.size(), 1u);
  const auto& f = b.special[0];
  EXPECT_EQ(f.type, SpecialPointType::fold);
  EXPECT_NEAR(f.p, 2.0, kRefine * 2.0);
  EXPECT_NEAR(f.X[0], -1.0, kRefine);
  EXPECT_NEAR(f.X[1], 0.0, kRefine);
  EXPECT_LT(std::abs(f.eigenvalue), kRefine);
  for (const auto& pt : b.points) {
    EXPECT_LT(problem.residual_norm(pt.X, pt.p), kOnBranch);
    // λ = sin φ: unstable on (0, π), stable past the fold on (π, 2π).
    EXPECT_EQ(pt.stable, pt.arclength > f.arclength) << "p = " << pt.p;
  }
  // Back at p = 1 with φ = 3π/2.
  EXPECT_EQ(b.points.back().p, 1.0);
  EXPECT_NEAR(b.points.back().X[0], 0.0, kOnBranch);
  EXPECT_NEAR(b.points.back().X[1], -1.0, kOnBranch);

  // Without the stop at p_start the branch goes round and round: folds alternate at p = 2
  // (φ = π) and p = 0 (φ = 2π), each continued past, in order of arclength.
  opt.stop_at_start = false;
  opt.max_steps = 150;
  const Branch<Eigen::Vector2d> round = continue_branch(problem, X0, 1.0, 3.0, opt);
  EXPECT_EQ(round.end, BranchEnd::max_steps) << round.end_detail;
  expect_arclength_order(round);
  ASSERT_GE(round.special.size(), 4u);
  for (std::size_t i = 0; i < round.special.size(); ++i) {
    const auto& s = round.special[i];
    const double p_fold = i % 2 == 0 ? 2.0 : 0.0;
    EXPECT_EQ(s.type, SpecialPointType::fold);
    EXPECT_NEAR(s.p, p_fold, kRefine * 2.0) << "fold " << i;
    EXPECT_NEAR(s.X[0], 1.0 - p_fold, kRefine) << "fold " << i;
    EXPECT_NEAR(s.X[1], 0.0, kRefine) << "fold " << i;
  }
}

TEST(Continuation, FoldOfAFamilyThroughItsCriticalPoint) {
  // From a point of the circle at p = 0 the phase condition keeps the step radial: the branch
  // follows the diameter through the origin, where p has its maximum 1, and turns.
  const Paraboloid problem;
  const double theta = 0.6;
  ContinuationOptions opt;
  opt.ds = 0.05;
  const Branch<Eigen::VectorXd> b =
      continue_branch(problem, vec({std::cos(theta), std::sin(theta)}), 0.0, 2.0, opt);
  ASSERT_EQ(b.end, BranchEnd::returned_to_start) << b.end_detail;
  ASSERT_EQ(b.special.size(), 1u);
  const auto& f = b.special[0];
  EXPECT_EQ(f.type, SpecialPointType::fold);
  EXPECT_NEAR(f.p, 1.0, kRefine);
  EXPECT_LT(f.X.norm(), kRefine);
  for (const auto& pt : b.points) {
    EXPECT_LT(problem.residual_norm(pt.X, pt.p), kOnBranch);
    EXPECT_LT(std::abs(pt.X[0] * std::sin(theta) - pt.X[1] * std::cos(theta)), kOnBranch);  // on the diameter
    EXPECT_EQ(pt.zero_eigenvalues.size(), 1);
    EXPECT_EQ(pt.eigenvalues.size(), 1);
  }
  EXPECT_EQ(b.points.back().p, 0.0);
  EXPECT_NEAR(b.points.back().X[0], -std::cos(theta), kOnBranch);
  EXPECT_NEAR(b.points.back().X[1], -std::sin(theta), kOnBranch);
}

TEST(Continuation, FamilyDoesNotDriftWithIsotropicScales) {
  // The family at fixed p is a circle; the step is orthogonal to its tangent e_θ, so the
  // angle θ of the start is kept exactly and the end is known.
  const CircleFamily problem;
  const double theta = 0.7;
  const Branch<Eigen::VectorXd> b =
      continue_branch(problem, vec({std::cos(theta), std::sin(theta), 0.0}), 0.0, 1.0);
  ASSERT_EQ(b.end, BranchEnd::reached_end) << b.end_detail;
  EXPECT_TRUE(b.special.empty());
  ASSERT_GE(b.points.size(), 5u);
  for (const auto& pt : b.points) {
    EXPECT_LT(problem.residual_norm(pt.X, pt.p), kOnBranch);
    EXPECT_NEAR(std::atan2(pt.X[1], pt.X[0]), theta, kOnBranch);
    ASSERT_EQ(pt.zero_eigenvalues.size(), 1);
    EXPECT_TRUE(pt.zeros_ok);
    EXPECT_LE(pt.zero_ratio, 1e-9);
    ASSERT_EQ(pt.eigenvalues.size(), 2);
    EXPECT_GE(pt.eigenvalues[0].real(), pt.eigenvalues[1].real());
    EXPECT_TRUE(pt.stable);
    EXPECT_NEAR(pt.spectral_abscissa, std::max(-1.0, -4 * (1 + pt.p) * (1 + pt.p)), 1e-12);
  }
  const auto& last = b.points.back();
  EXPECT_EQ(last.p, 1.0);
  EXPECT_NEAR(last.X[0], 2 * std::cos(theta), kOnBranch);
  EXPECT_NEAR(last.X[1], 2 * std::sin(theta), kOnBranch);
  EXPECT_NEAR(last.X[2], 1.0, kOnBranch);
}

TEST(Continuation, PhaseConditionAndTangentInScaledUnits) {
  // With anisotropic scales W the family's tangent in scaled units is W⁻¹e_θ(Z), so each step
  // ΔX satisfies e_θ(Z)ᵀ W⁻² ΔX = 0 with Z the step's start X_k (previous) or its predicted
  // midpoint X_k + W (s/2) t_u (midpoint); the tangent is a unit null vector of
  // [F_w W  σF_p; (W⁻¹e_θ(X_k))ᵀ 0] under both, and the step is the pseudo-arclength:
  // t_kᵀ (W⁻¹ΔX, Δp/σ) = s.
  for (const PhaseCondition phase : {PhaseCondition::previous, PhaseCondition::midpoint}) {
    SCOPED_TRACE(std::string(phase_condition_name(phase)));
    CircleFamily problem;
    problem.W = vec({1.0, 0.25, 2.0});
    ContinuationOptions opt;
    opt.phase = phase;
    opt.parameter_scale = 0.5;
    // The step's own conditions at the steps of the corrector, not of the path-error control
    // (at the previous point, first order, it would take ~1e-5 steps on this anisotropic family).
    opt.path_tolerance = 0;
    const double sigma = 0.5;
    const Branch<Eigen::VectorXd> b = continue_branch(problem, vec({std::cos(0.7), std::sin(0.7), 0.0}), 0.0, 1.5, opt);
    ASSERT_EQ(b.end, BranchEnd::reached_end) << b.end_detail;
    EXPECT_EQ(b.parameter_scale, sigma);
    ASSERT_GE(b.points.size(), 5u);
    const Eigen::VectorXd Winv = problem.W.cwiseInverse();
    double drift = 0, other_phase = 0;
    for (std::size_t k = 0; k + 1 < b.points.size(); ++k) {
      const auto& a = b.points[k];
      const auto& c = b.points[k + 1];
      EXPECT_LT(problem.residual_norm(c.X, c.p), kOnBranch);
      const Eigen::VectorXd dX = c.X - a.X;
      const Eigen::VectorXd u = Winv.cwiseProduct(dX);
      const Eigen::VectorXd Z_mid = a.X + problem.W.cwiseProduct(0.5 * c.step * a.tangent.head(3));
      const Eigen::VectorXd Z = phase == PhaseCondition::previous ? a.X : Z_mid;
      const Eigen::VectorXd Z_other = phase == PhaseCondition::previous ? Z_mid : a.X;
      const Eigen::VectorXd T = Winv.cwiseProduct(Eigen::Vector3d(-Z[1], Z[0], 0));
      const Eigen::VectorXd T_other = Winv.cwiseProduct(Eigen::Vector3d(-Z_other[1], Z_other[0], 0));
      // The last step lands at p = 1.5: its midpoint is that of the arclength it settled at
      // (to newton_tolerance), the others' that of their target arclength, exactly.
      const bool landing = k + 2 == b.points.size();
      const double phase_tol = landing && phase == PhaseCondition::midpoint ? opt.newton_tolerance : 1e-13;
      EXPECT_LT(std::abs(T.dot(u)), phase_tol * T.norm() * u.norm()) << "step " << k;
      other_phase = std::max(other_phase, std::abs(T_other.dot(u)) / (T_other.norm() * u.norm()));
      Eigen::VectorXd y(4);
      y << u, (c.p - a.p) / sigma;
      EXPECT_NEAR(a.tangent.dot(y), c.step, 1e-13) << "step " << k;
      EXPECT_GT(c.step, 0);
      // The tangent at a: unit, in the kernel of the scaled Jacobian, orthogonal to the family at a.
      const Eigen::VectorXd T_a = Winv.cwiseProduct(Eigen::Vector3d(-a.X[1], a.X[0], 0));
      Eigen::Matrix<double, 2, 4> J;
      J.leftCols(3) = CircleFamily::F_w(a.X) * problem.W.asDiagonal();
      J.col(3) = sigma * Eigen::Vector2d(-2 * (1 + a.p), -2 * a.p);
      EXPECT_NEAR(a.tangent.norm(), 1.0, 1e-14);
      EXPECT_LT((J * a.tangent).norm(), 1e-13 * J.norm());
      EXPECT_LT(std::abs(T_a.dot(a.tangent.head(3))), 1e-13 * T_a.norm());
      EXPECT_GT(a.tangent[3], 0);  // p rises along this branch
      drift = std::max(drift, std::abs(std::atan2(c.X[1], c.X[0]) - 0.7));
    }
    // The scaled metric lets θ move (W is not isotropic in the plane), and the two phase
    // conditions differ: the checks above are not empty.
    EXPECT_GT(drift, 1e-3);
    EXPECT_GT(other_phase, 1e-4);
    EXPECT_EQ(b.points.back().p, 1.5);
  }
}

// Errors of the end point (angle at p = 1) and of the Hopf point (p) against the curve,
// for constant steps h, h/2, h/4, h/8.
struct PathErrors {
  std::vector<double> end, hopf;
};

PathErrors moving_circle_errors(PhaseCondition phase, double h) {
  MovingCircle problem;
  problem.W = vec({0.5, 0.5, 2.0});  // isotropic in the plane of the circle: the same curve
  const double theta0 = 0.5, p0 = 0, p1 = 1;
  PathErrors e;
  for (int i = 0; i < 4; ++i, h /= 2) {
    ContinuationOptions opt;
    opt.phase = phase;
    opt.ds = opt.ds_max = h;
    opt.step_growth = 1;
    opt.max_steps = 1000;
    opt.path_tolerance = 0;  // the raw discretisation at constant steps
    opt.parameter_scale = 0.7;
    const Branch<Eigen::VectorXd> b =
        continue_branch(problem, vec({p0 + std::cos(theta0), std::sin(theta0), p0}), p0, p1, opt);
    EXPECT_EQ(b.end, BranchEnd::reached_end) << b.end_detail;
    EXPECT_EQ(b.rejected_steps, 0);
    if (b.points.empty() || b.special.size() != 1) {
      ADD_FAILURE() << "h = " << h << ": " << b.special.size() << " special points";
      return e;
    }
    const auto& last = b.points.back();
    EXPECT_EQ(last.p, p1);
    e.end.push_back(std::abs(MovingCircle::angle(last.X, last.p) - MovingCircle::angle_on_curve(theta0, p0, p1)));
    const auto& hopf = b.special[0];
    EXPECT_EQ(hopf.type, SpecialPointType::hopf);
    EXPECT_TRUE(hopf.located);
    EXPECT_FALSE(hopf.refined);  // no path-error estimate: not refined against the curve
    // Located on the discrete path: the crossing there is exact to the refinement.
    EXPECT_LT(std::abs(MovingCircle::angle(hopf.X, hopf.p) - MovingCircle::theta_hopf), 1e-9);
    e.hopf.push_back(std::abs(hopf.p - MovingCircle::hopf_on_curve(theta0, p0)));
  }
  return e;
}

// Each halving of h divides the error by 2^order: the ratios of successive errors.
void expect_order(const std::vector<double>& errors, double order, const char* what) {
  ASSERT_EQ(errors.size(), 4u) << what;
  for (std::size_t i = 0; i + 1 < errors.size(); ++i) {
    const double observed = std::log2(errors[i] / errors[i + 1]);
    EXPECT_NEAR(observed, order, 0.25) << what << ": errors " << errors[i] << " → " << errors[i + 1];
  }
}

TEST(Continuation, PreviousPointPhaseConvergesAtFirstOrder) {
  const PathErrors e = moving_circle_errors(PhaseCondition::previous, 0.08);
  expect_order(e.end, 1, "end point");
  expect_order(e.hopf, 1, "Hopf point");
}

TEST(Continuation, MidpointPhaseConvergesAtSecondOrder) {
  const PathErrors e = moving_circle_errors(PhaseCondition::midpoint, 0.08);
  expect_order(e.end, 2, "end point");
  expect_order(e.hopf, 2, "Hopf point");
  // And it is the better one at the same step.
  const PathErrors first = moving_circle_errors(PhaseCondition::previous, 0.08);
  ASSERT_EQ(first.end.size(), 4u);
  ASSERT_EQ(e.end.size(), 4u);
  EXPECT_LT(e.end.back(), 0.1 * first.end.back());
}

}  // namespace
}  // namespace softpinch::analysis
