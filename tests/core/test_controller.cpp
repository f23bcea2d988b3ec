// The blind controller (src/softpinch/controller.hpp, MODEL.md §9, Eq. 29–33) against its
// formula written out here from MODEL.md §2 and §9, independently of the library's
// kinematics:
//
//   u_i = −C_i q̇_i + (−1)^i (f_d/(r1+r2)) J_0iᵀ (x_01 − x_02) − (M̂ g/2) ∂y_0i/∂q_i
//         − r_i N̂_i e_i − r_i N̂_0i e_0i,   C_1 = c1, C_2 = diag(c20, c2),
//   M̂ = M̂(0) + (g/(2γ_M)) (y_01 + y_02 − y_01(0) − y_02(0)),
//   N̂_1 = N̂_1(0) + (r1/γ_N1)(q11 − q11(0)), N̂_2 = N̂_2(0) + (r2/γ_N2)(q21 − q21(0)),
//   N̂_02 = N̂_02(0) + (r2/γ_N02)(q20 − q20(0)),  e1 = 1, e2 = (0, 1)ᵀ, e02 = (1, 0)ᵀ
//
// (MODEL.md writes N̂(0) = 0, the paper's initial estimates; the parameters N_hat*_0 are those
// initial values.) Also: the damping term's sign and size, that the controller reads no
// object parameter, the optional finger-gravity compensation against ∂(P1 + P2)/∂q by
// differences, and the controller's derivative in dual numbers against central differences.
//
// Tolerances: the closed form and the library sum the same few terms in another order, so
// they agree to a few ulps of the largest term (1e-12 relative); central differences with
// h = 1e-6 carry O(h²) truncation and O(ε/h) rounding, ~1e-9 of the largest entry.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "softpinch/controller.hpp"
#include "softpinch/dual.hpp"
#include "softpinch/kinematics.hpp"
#include "softpinch/model.hpp"

namespace {

using namespace softpinch;
using D = Dual<double>;

constexpr double kSameFormula = 1e-12;  // relative to the largest term
constexpr double kFd = 1e-9;            // relative to the largest entry
constexpr double kFdStep = 1e-6;

// MODEL.md §2: the tip centres as functions of q = (q11, q20, q21).
Vec3<double> tip1(const Parameters& p, const Vec3<double>& q) {
  return p.l11 * Vec3<double>(-std::sin(q[0]), std::cos(q[0]), 0);
}
Vec3<double> tip2(const Parameters& p, const Vec3<double>& q) {
  const double s20 = std::sin(q[1]), c20 = std::cos(q[1]), s21 = std::sin(q[2]), c21 = std::cos(q[2]);
  return Vec3<double>(p.L, 0, 0) + p.l21 * Vec3<double>(-s21, c21 * c20, c21 * s20);
}
// Their Jacobians, differentiated by hand: J01 = l11 (−cos q11, −sin q11, 0); the columns of
// J02 are l21 ∂a2/∂q20 and l21 ∂a2/∂q21.
Vec3<double> jac1(const Parameters& p, const Vec3<double>& q) {
  return p.l11 * Vec3<double>(-std::cos(q[0]), -std::sin(q[0]), 0);
}
Mat32<double> jac2(const Parameters& p, const Vec3<double>& q) {
  const double s20 = std::sin(q[1]), c20 = std::cos(q[1]), s21 = std::sin(q[2]), c21 = std::cos(q[2]);
  Mat32<double> J;
  J.col(0) = p.l21 * Vec3<double>(0, -c21 * s20, c21 * c20);
  J.col(1) = p.l21 * Vec3<double>(-c21, -s21 * c20, -s21 * s20);
  return J;
}

struct Expected {
  double M_hat, N_hat1, N_hat02, N_hat2;
  Vec3<double> u;  // (u1, u2 about q20, u2 about q21)
  double scale;    // the largest term
};

// The formula of the header comment, term by term.
Expected closed_form(const Parameters& p, const Vec3<double>& q0, const Vec3<double>& q, const Vec3<double>& qd) {
  Expected e{};
  const Vec3<double> x01 = tip1(p, q), x02 = tip2(p, q);
  const double y0_sum0 = tip1(p, q0)[1] + tip2(p, q0)[1];
  e.M_hat = p.M_hat0 + p.g / (2 * p.gamma_M) * (x01[1] + x02[1] - y0_sum0);
  e.N_hat1 = p.N_hat1_0 + p.r1 / p.gamma_N1 * (q[0] - q0[0]);
  e.N_hat02 = p.N_hat02_0 + p.r2 / p.gamma_N02 * (q[1] - q0[1]);
  e.N_hat2 = p.N_hat2_0 + p.r2 / p.gamma_N2 * (q[2] - q0[2]);
  const double k = p.f_d / (p.r1 + p.r2);
  const Vec3<double> d = x01 - x02;
  const Vec3<double> J1 = jac1(p, q);
  const Mat32<double> J2 = jac2(p, q);
  // ∂y_0i/∂q_i: the y rows of the Jacobians.
  const double dy1 = J1[1];
  const Eigen::Vector2d dy2(J2(1, 0), J2(1, 1));
  const double g_half = e.M_hat * p.g / 2;
  const Eigen::Vector2d J2td = J2.transpose() * d;
  const double terms1[] = {-p.c1 * qd[0], -k * J1.dot(d), -g_half * dy1, -p.r1 * e.N_hat1};
  const double terms20[] = {-p.c20 * qd[1], k * J2td[0], -g_half * dy2[0], -p.r2 * e.N_hat02};
  const double terms21[] = {-p.c2 * qd[2], k * J2td[1], -g_half * dy2[1], -p.r2 * e.N_hat2};
  e.scale = 0;
  for (int i = 0; i < 4; ++i) {
    e.u[0] += terms1[i];
    e.u[1] += terms20[i];
    e.u[2] += terms21[i];
    e.scale = std::max({e.scale, std::abs(terms1[i]), std::abs(terms20[i]), std::abs(terms21[i])});
  }
  return e;
}

ControllerOutput<double> control(const Model& m, const Vec3<double>& q, const Vec3<double>& qd) {
  FingerKinematics<double> k;
  compute_finger_kinematics(m.p, q, k);
  ControllerOutput<double> out;
  compute_control(m, k, q, qd, out);
  return out;
}

// The paper's parameters with nonzero initial estimates, at a state away from q(0) (every
// term of u is then nonzero).
struct ControllerCase {
  Parameters p;
  Vec3<double> q0{0.25, -0.05, 0.1};
  Vec3<double> q{0.3, -0.1, 0.2};
  Vec3<double> qd{0.7, -1.3, 2.1};
  ControllerCase() {
    p.N_hat1_0 = 0.01;
    p.N_hat2_0 = -0.02;
    p.N_hat02_0 = 0.03;
  }
};

void expect_matches(const ControllerOutput<double>& out, const Expected& e) {
  EXPECT_NEAR(out.M_hat, e.M_hat, kSameFormula * std::abs(e.M_hat));
  EXPECT_NEAR(out.N_hat1, e.N_hat1, kSameFormula * std::abs(e.N_hat1) + 1e-300);
  EXPECT_NEAR(out.N_hat02, e.N_hat02, kSameFormula * std::abs(e.N_hat02) + 1e-300);
  EXPECT_NEAR(out.N_hat2, e.N_hat2, kSameFormula * std::abs(e.N_hat2) + 1e-300);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(out.u[i], e.u[i], kSameFormula * e.scale) << "u[" << i << "]";
}

TEST(Controller, TorquesAreTheClosedFormOfEq29to33) {
  const ControllerCase s;
  const Model m(s.p, s.q0);
  const Expected e = closed_form(s.p, s.q0, s.q, s.qd);
  expect_matches(control(m, s.q, s.qd), e);
  // The estimates moved away from their initial values by the amounts of the formula.
  EXPECT_NE(e.M_hat, s.p.M_hat0);
  EXPECT_NE(e.N_hat1, s.p.N_hat1_0);
}

// At q = q(0) at rest the estimators have not moved (M̂ = M̂(0), N̂ = N̂(0) = 0 in the paper),
// the damping is zero, and u is the internal-force term plus M̂(0) g/2 against the tips'
// weight: written out here with the paper's values.
TEST(Controller, AtTheStartAtRestOnlyTheInternalForceAndTheMassEstimateAct) {
  const Parameters p;  // N̂(0) = 0
  const Vec3<double> q0(0.2, -0.03, 0.15);
  const Model m(p, q0);
  const ControllerOutput<double> out = control(m, q0, Vec3<double>::Zero());
  EXPECT_EQ(out.M_hat, p.M_hat0);
  EXPECT_EQ(out.N_hat1, 0.0);
  EXPECT_EQ(out.N_hat02, 0.0);
  EXPECT_EQ(out.N_hat2, 0.0);
  const Vec3<double> d = tip1(p, q0) - tip2(p, q0);
  const double k = p.f_d / (p.r1 + p.r2), g_half = p.M_hat0 * p.g / 2;
  const Vec3<double> J1 = jac1(p, q0);
  const Mat32<double> J2 = jac2(p, q0);
  const Vec3<double> u(-k * J1.dot(d) - g_half * J1[1], k * J2.col(0).dot(d) - g_half * J2(1, 0),
                       k * J2.col(1).dot(d) - g_half * J2(1, 1));
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(out.u[i], u[i], kSameFormula * u.cwiseAbs().maxCoeff()) << i;
  // The internal-force term squeezes: with both tips pulled apart along x (x01 − x02 ≈ −L e_x),
  // finger 1's torque turns its tip towards finger 2 (+x), that is −q̇11 (a1 = (−sin q11, ...)).
  EXPECT_LT(-k * J1.dot(d), 0);
}

// The damping term is −C q̇ exactly: the difference of the torques with and without the
// velocity, whose power −q̇ᵀC q̇ is negative.
TEST(Controller, DampingOpposesTheJointVelocities) {
  const ControllerCase s;
  const Model m(s.p, s.q0);
  const Vec3<double> du = control(m, s.q, s.qd).u - control(m, s.q, Vec3<double>::Zero()).u;
  const Vec3<double> expected(-s.p.c1 * s.qd[0], -s.p.c20 * s.qd[1], -s.p.c2 * s.qd[2]);
  const double scale = control(m, s.q, s.qd).u.cwiseAbs().maxCoeff();
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(du[i], expected[i], kSameFormula * scale) << i;
  EXPECT_LT(du.dot(s.qd), 0);
}

// Blind: no object parameter (mass, inertia, faces, spin viscosity, its initial pose) reaches
// the torques or the estimates.
TEST(Controller, UsesNoObjectInformation) {
  const ControllerCase s;
  Parameters other = s.p;
  other.M *= 3;
  other.I_XX *= 2;
  other.I_YY *= 0.5;
  other.I_ZZ *= 4;
  other.l1 *= 1.5;
  other.l2 *= 0.7;
  other.h *= 1.2;
  other.d *= 0.8;
  other.c_phi = 0;
  const ControllerOutput<double> a = control(Model(s.p, s.q0), s.q, s.qd);
  const ControllerOutput<double> b = control(Model(other, s.q0), s.q, s.qd);
  EXPECT_EQ(a.u, b.u);
  EXPECT_EQ(a.M_hat, b.M_hat);
  EXPECT_EQ(a.N_hat1, b.N_hat1);
  EXPECT_EQ(a.N_hat02, b.N_hat02);
  EXPECT_EQ(a.N_hat2, b.N_hat2);
}

// P1 + P2 = −m11 g (l11/2) cos q11 − m21 g (l21/2) cos q21 cos q20 (MODEL.md §2).
double finger_potential(const Parameters& p, const Vec3<double>& q) {
  return -p.m11 * p.g * 0.5 * p.l11 * std::cos(q[0]) - p.m21 * p.g * 0.5 * p.l21 * std::cos(q[2]) * std::cos(q[1]);
}

// With gravity_compensation the torques gain ∂(P1 + P2)/∂q, here by central differences.
TEST(Controller, GravityCompensationAddsTheFingersPotentialGradient) {
  const ControllerCase s;
  Parameters on = s.p;
  on.gravity_compensation = true;
  const Vec3<double> added = control(Model(on, s.q0), s.q, s.qd).u - control(Model(s.p, s.q0), s.q, s.qd).u;
  Vec3<double> grad;
  for (int i = 0; i < 3; ++i) {
    Vec3<double> hi = s.q, lo = s.q;
    hi[i] += kFdStep;
    lo[i] -= kFdStep;
    grad[i] = (finger_potential(s.p, hi) - finger_potential(s.p, lo)) / (2 * kFdStep);
  }
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(added[i], grad[i], kFd * grad.cwiseAbs().maxCoeff()) << i;
  EXPECT_GT(grad.cwiseAbs().minCoeff(), 0);  // every component is exercised
}

// The controller is generic in the scalar: in dual numbers it gives the directional
// derivative of u (and the estimates) along (δq, δq̇), as the exact Jacobians use it.
TEST(Controller, DualDerivativeMatchesCentralDifferences) {
  const ControllerCase s;
  const Model m(s.p, s.q0);
  const Vec3<double> dq(0.4, -0.9, 0.3), dqd(1.1, 0.2, -0.6);
  Vec3<D> q, qd;
  for (int i = 0; i < 3; ++i) {
    q[i] = D(s.q[i], dq[i]);
    qd[i] = D(s.qd[i], dqd[i]);
  }
  FingerKinematics<D> k;
  compute_finger_kinematics(m.p, q, k);
  ControllerOutput<D> out;
  compute_control(m, k, q, qd, out);
  const ControllerOutput<double> hi = control(m, s.q + kFdStep * dq, s.qd + kFdStep * dqd);
  const ControllerOutput<double> lo = control(m, s.q - kFdStep * dq, s.qd - kFdStep * dqd);
  const Vec3<double> fd = (hi.u - lo.u) / (2 * kFdStep);
  const double scale = fd.cwiseAbs().maxCoeff();
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(out.u[i].val, control(m, s.q, s.qd).u[i], kSameFormula * scale) << i;  // the same sum in duals
    EXPECT_NEAR(out.u[i].der, fd[i], kFd * scale) << i;
  }
  EXPECT_NEAR(out.M_hat.der, (hi.M_hat - lo.M_hat) / (2 * kFdStep), kFd * std::abs(out.M_hat.der));
  // The estimators' derivatives in closed form: N̂_1 moves with (r1/γ_N1) δq11.
  EXPECT_NEAR(out.N_hat1.der, s.p.r1 / s.p.gamma_N1 * dq[0], kSameFormula * std::abs(out.N_hat1.der));
}

}  // namespace
