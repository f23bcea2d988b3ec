// The member of the equilibrium family a configuration belongs to (analysis/family_member.hpp):
// found where it must be, to second order in the distance from the family, identified by four
// coordinates, and its spin mode that of the linearisation.
#include <cmath>
#include <numbers>

#include <Eigen/SVD>
#include <gtest/gtest.h>

#include "softpinch/analysis/balance.hpp"
#include "softpinch/analysis/family_member.hpp"
#include "softpinch/analysis/hopf.hpp"
#include "paper_equilibrium.hpp"

namespace {

using namespace softpinch;
using namespace softpinch::analysis;
using namespace softpinch::test;

double distance(const Configuration<double>& A, const Configuration<double>& B) {
  return local_difference(A, B).cwiseAbs().maxCoeff();
}

TEST(FamilyMember, AnEquilibriumIsItsOwnMember) {
  const PaperEquilibrium& e = paper();
  const FamilyMember f = member_of(e.model, e.X);
  ASSERT_TRUE(f.found) << f.message;
  EXPECT_LE(f.xi.norm(), 1e-11);
  EXPECT_LE(distance(f.X, e.X), 1e-11);
  EXPECT_LE(f.balance_residual, 1e-12);
}

// From X̄ = X ⊞ N(X) ξ0 the member X̄ ⊞ N(X̄) ξ* lies on the family, within O(|ξ0|²) of X (the
// planes N(X) and N(X̄) differ by O(|ξ0|)): halving ξ0 quarters the distance.
TEST(FamilyMember, FoundAlongTheAdmissiblePlaneToSecondOrder) {
  const PaperEquilibrium& e = paper();
  const Mat95<double> N = null_space_at(e.model, e.X);
  Vec5<double> dir;
  dir << 0.3, -0.2, 0.5, 0.01, 1.0;  // mostly the spin angle, some of every coordinate
  double previous = 0;
  for (double h : {4e-2, 2e-2, 1e-2}) {
    const Configuration<double> Xbar = retract(e.X, Vec9<double>(N * (h * dir)));
    const FamilyMember f = member_of(e.model, Xbar);
    ASSERT_TRUE(f.found) << f.message;
    EXPECT_LE(f.balance_residual, 1e-12);
    EXPECT_LE(balance_residual(e.model, f.X), 1e-12);
    const double d = distance(f.X, e.X);
    EXPECT_LE(d, 10 * h * h);
    if (previous > 0) {
      EXPECT_GT(previous / d, 3.0) << "h = " << h;
      EXPECT_LT(previous / d, 5.0) << "h = " << h;
    }
    previous = d;
  }
}

// Four of the coordinates parametrise the family: their gradients, restricted to its tangent
// (the null space of the balance Jacobian), have rank four.
TEST(FamilyMember, FourCoordinatesIdentifyAMember) {
  const PaperEquilibrium& e = paper();
  const BalanceLinearisation lin = balance_linearisation(e.model, e.X);
  Eigen::JacobiSVD<Eigen::Matrix<double, 5, 9>> svd(lin.J, Eigen::ComputeFullV);
  const Eigen::Matrix<double, 9, 4> T = svd.matrixV().rightCols<4>();
  Eigen::Matrix<double, 4, 9> C;
  const double h = 1e-6;
  for (int j = 0; j < 9; ++j) {
    Vec9<double> d = Vec9<double>::Zero();
    d[j] = h;
    const MemberCoordinates p = member_coordinates(e.model, retract(e.X, d));
    const MemberCoordinates m = member_coordinates(e.model, retract(e.X, Vec9<double>(-d)));
    // Lengths in cm, beside radians.
    C(0, j) = 100 * (p.dY - m.dY) / (2 * h);
    C(1, j) = 100 * (p.dZ - m.dZ) / (2 * h);
    C(2, j) = 100 * (p.Zc - m.Zc) / (2 * h);
    C(3, j) = (p.spin_angle - m.spin_angle) / (2 * h);
  }
  const Eigen::Matrix4d CT = C * T;
  Eigen::JacobiSVD<Eigen::Matrix4d> s(CT);
  EXPECT_GT(s.singularValues()[3], 1e-4 * s.singularValues()[0]) << s.singularValues().transpose();
}

TEST(FamilyMember, SpinModeIsTheLinearisationsAtBothViscosities) {
  const PaperEquilibrium& e = paper();
  const MemberSpin s = member_spin(e.model, e.X);  // the paper's c_φ = 1e-3
  ASSERT_TRUE(s.found);
  const StabilityReport r0 = analyse_stability(with_spin_damping(e.model, 0.0), e.X);
  EXPECT_EQ(s.eigenvalue_undamped, r0.spin.eigenvalue);
  EXPECT_GT(s.eigenvalue_undamped.real(), 1e-3);  // the undamped spin grows here (docs/stability.md)
  EXPECT_LT(s.eigenvalue.real(), 0.0);
  EXPECT_EQ(s.verdict, Verdict::stable_on_family);
  EXPECT_NEAR(s.eigenvalue_undamped.imag() / (2 * std::numbers::pi), 2.008, 2e-3);
  EXPECT_EQ(s.frequency_hz, analyse_stability(e.model, e.X).spin.frequency_hz);  // 0: overdamped at 1e-3
}

TEST(FamilyMember, ANonPhysicalConfigurationHasNone) {
  const PaperEquilibrium& e = paper();
  Configuration<double> X = e.X;
  X.x[0] += 0.05;  // the object 5 cm from the fingers
  const FamilyMember f = member_of(e.model, X);
  EXPECT_FALSE(f.found);
  EXPECT_NE(f.message.find("not physical"), std::string::npos);
}

}  // namespace
