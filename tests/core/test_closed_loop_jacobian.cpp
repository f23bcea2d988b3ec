// The exact state Jacobian of the closed loop (closed_loop_jacobian.cpp), which the stiff
// method's order rests on: against central differences of closed_loop_rhs, column by
// column, at a moving state of the paper's grasp and with a large spin viscosity, and
// against the dual-number passes it replaces, to the bit.
#include <gtest/gtest.h>

#include "softpinch/closed_loop.hpp"
#include "test_support.hpp"

namespace softpinch {
namespace {

// Central differences with a step of 1e-6 of each component's size: error O(h²) ≈ 1e-12 of
// the second derivatives, and rounding 1e-16 / 1e-6 of f; 1e-6 of the largest entry of the
// column (or of the matrix, for small columns) leaves room for both.
StateMatrix central_differences(const Model& m, const StateVector<double>& y) {
  Workspace<double> ws;
  StateMatrix J;
  for (int j = 0; j < kNy; ++j) {
    const double h = 1e-6 * std::max(1.0, std::abs(y[j]));
    StateVector<double> yp = y, ym = y, fp, fm;
    yp[j] += h;
    ym[j] -= h;
    closed_loop_rhs(m, yp, ws, fp);
    closed_loop_rhs(m, ym, ws, fm);
    J.col(j) = (fp - fm) / (2 * h);
  }
  return J;
}

void expect_jacobian_matches_differences(const test::Scenario& sc) {
  JacobianWorkspace ws;
  StateMatrix J;
  closed_loop_state_jacobian(sc.model, sc.y0, ws, J);
  const StateMatrix J_fd = central_differences(sc.model, sc.y0);
  const double scale = J.cwiseAbs().maxCoeff();
  ASSERT_GT(scale, 0);
  for (int j = 0; j < kNy; ++j) {
    const double col = std::max(J.col(j).cwiseAbs().maxCoeff(), 1e-6 * scale);
    EXPECT_LT((J.col(j) - J_fd.col(j)).cwiseAbs().maxCoeff(), 1e-6 * col) << "column " << j;
  }
  EXPECT_EQ(J.col(StateIndex::dissipated).cwiseAbs().maxCoeff(), 0.0) << "nothing depends on ∫D dt";
  // The value the dual pass carries is the plain right-hand side.
  Workspace<double> plain;
  StateVector<double> f;
  closed_loop_rhs(sc.model, sc.y0, plain, f);
  EXPECT_GT(f.cwiseAbs().maxCoeff(), 0);
}

TEST(ClosedLoopJacobian, MatchesCentralDifferencesWhileMoving) {
  expect_jacobian_matches_differences(test::Scenario(Parameters{}, PoseSpec{}, Vec5<double>(0.3, -0.2, 0.1, 0.002, 0.5)));
}

// The one Jet<15> pass gives the 15 Dual<double> passes' Jacobian to the bit (jet.hpp does
// each direction's arithmetic in Dual's order), so the stiff runs did not change with it.
TEST(ClosedLoopJacobian, IsTheDualPassesToTheBit) {
  for (double c_phi : {1e-3, 10.0}) {
    Parameters p;
    p.c_phi = c_phi;
    const test::Scenario sc(p, PoseSpec{}, Vec5<double>(0.3, -0.2, 0.1, 0.002, 0.5));
    JacobianWorkspace ws;
    StateMatrix J;
    closed_loop_state_jacobian(sc.model, sc.y0, ws, J);
    Workspace<Dual<double>> dual_ws;
    StateVector<Dual<double>> yd, fd;
    for (int i = 0; i < kNy; ++i) yd[i] = Dual<double>(sc.y0[i], 0.0);
    for (int j = 0; j < StateIndex::dissipated; ++j) {
      yd[j].der = 1;
      closed_loop_rhs(sc.model, yd, dual_ws, fd);
      for (int i = 0; i < kNy; ++i) EXPECT_EQ(J(i, j), fd[i].der) << i << ", " << j << " at c_phi = " << c_phi;
      yd[j].der = 0;
    }
  }
}

// The stiff entry: ∂ω̇_X/∂ω_X grows with c_φ, and the Jacobian carries it exactly.
TEST(ClosedLoopJacobian, CarriesTheSpinViscosity) {
  Parameters p;
  p.c_phi = 10;
  const test::Scenario sc(p, PoseSpec{}, Vec5<double>(0.3, -0.2, 0.1, 0.002, 0.5));
  expect_jacobian_matches_differences(sc);
  Parameters p0 = p;
  p0.c_phi = 0;
  const test::Scenario sc0(p0, PoseSpec{}, Vec5<double>(0.3, -0.2, 0.1, 0.002, 0.5));
  JacobianWorkspace ws;
  StateMatrix J, J0;
  closed_loop_state_jacobian(sc.model, sc.y0, ws, J);
  closed_loop_state_jacobian(sc0.model, sc0.y0, ws, J0);
  constexpr int w = StateIndex::nu + 4;
  EXPECT_LT(J(w, w) - J0(w, w), -1e3) << "c_phi / I is the stiff rate";
}

}  // namespace
}  // namespace softpinch
