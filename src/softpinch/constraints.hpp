// Rolling constraints (MODEL.md §6, Eq. 8–10): the rows A(X) (4×9), the free-velocity
// map v = N(X) ν, and the term Ȧ(X, v) v.
//
// Rows, in the order (Y1, Z1, Y2, Z2), with ρ_i and b_i of contact.hpp:
//   Y_i:  r_Yᵀ J0i q̇i + ρ_i r_Zᵀ ω_fi − r_Yᵀ ẋ + Z_i ω_X − b_iX ω_Z = 0
//   Z_i:  r_Zᵀ J0i q̇i − ρ_i r_Yᵀ ω_fi − r_Zᵀ ẋ − Y_i ω_X + b_iX ω_Y = 0
// These are r_Yᵀ(v_fi − v_oi) = 0 and r_Zᵀ(v_fi − v_oi) = 0 worked out (docs/model-notes.md).
// Free velocities ν = (q̇11, q̇20, q̇21, u_X = r_Xᵀ ẋ, ω_X); the rows fix u_Y = r_Yᵀẋ, u_Z,
// ω_Y and ω_Z in closed form because l1 + l2 > 0.
#pragma once

#include "softpinch/contact.hpp"

namespace softpinch {

// A(X), 4×9.
template <class S, class T>
void compute_rolling_rows(const BasicParameters<T>& p, const FingerKinematics<S>& k,
                          const ContactGeometry<S>& c, Mat49<S>& A) {
  const auto rY = c.R.col(1);
  const auto rZ = c.R.col(2);
  A.setZero();
  // Finger 1: ω_f1 = q̇11 e_z.
  A(0, 0) = rY.dot(k.J01) + c.rho1 * rZ[2];
  A(1, 0) = rZ.dot(k.J01) - c.rho1 * rY[2];
  // Finger 2: ω_f2 = q̇20 e_x + q̇21 w2_q21.
  A(2, 1) = rY.dot(k.J02.col(0)) + c.rho2 * rZ[0];
  A(2, 2) = rY.dot(k.J02.col(1)) + c.rho2 * rZ.dot(k.w2_q21);
  A(3, 1) = rZ.dot(k.J02.col(0)) - c.rho2 * rY[0];
  A(3, 2) = rZ.dot(k.J02.col(1)) - c.rho2 * rY.dot(k.w2_q21);
  for (int i = 0; i < 2; ++i) {
    A.template block<1, 3>(2 * i, 3) = -rY.transpose();
    A.template block<1, 3>(2 * i + 1, 3) = -rZ.transpose();
  }
  // Object rotation, body components: b_1X = −l1, b_2X = +l2.
  A(0, 6) = c.Z1; A(0, 8) = p.l1;
  A(1, 6) = -c.Y1; A(1, 7) = -p.l1;
  A(2, 6) = c.Z2; A(2, 8) = -p.l2;
  A(3, 6) = -c.Y2; A(3, 7) = p.l2;
}

// v = N(X) ν: the admissible velocity with free part ν (A v = 0 to rounding).
template <class S, class T>
Vec9<S> admissible_velocity(const BasicParameters<T>& p, const FingerKinematics<S>& k,
                            const ContactGeometry<S>& c, const Vec5<S>& nu) {
  const auto rY = c.R.col(1);
  const auto rZ = c.R.col(2);
  const Vec3<S> qd = nu.template head<3>();
  const S uX = nu[3], wX = nu[4];
  const Vec3<S> xd01 = k.J01 * qd[0];
  const Vec3<S> xd02 = k.J02 * qd.template tail<2>();
  const Vec3<S> wf1 = tip_angular_velocity_1(qd);
  const Vec3<S> wf2 = tip_angular_velocity_2(k, qd);
  const S cY1 = rY.dot(xd01) + c.rho1 * rZ.dot(wf1) + c.Z1 * wX;
  const S cY2 = rY.dot(xd02) + c.rho2 * rZ.dot(wf2) + c.Z2 * wX;
  const S cZ1 = rZ.dot(xd01) - c.rho1 * rY.dot(wf1) - c.Y1 * wX;
  const S cZ2 = rZ.dot(xd02) - c.rho2 * rY.dot(wf2) - c.Y2 * wX;
  const T inv_l = 1.0 / (p.l1 + p.l2);
  const S wZ = (cY2 - cY1) * inv_l;
  const S wY = (cZ1 - cZ2) * inv_l;
  const S uY = cY1 + p.l1 * wZ;
  const S uZ = cZ1 - p.l1 * wY;
  Vec9<S> v;
  v.template head<3>() = qd;
  v.template segment<3>(3) = c.R * Vec3<S>(uX, uY, uZ);
  v.template tail<3>() = Vec3<S>(wX, wY, wZ);
  return v;
}

// N(X), 9×5, column j = admissible_velocity(e_j).
template <class S, class T>
Mat95<S> null_space_basis(const BasicParameters<T>& p, const FingerKinematics<S>& k, const ContactGeometry<S>& c) {
  Mat95<S> N;
  for (int j = 0; j < kNfree; ++j) N.col(j) = admissible_velocity(p, k, c, Vec5<S>(Vec5<S>::Unit(j)));
  return N;
}

// Free part ν of a velocity v: (q̇, r_Xᵀ ẋ, ω_X).
template <class S>
Vec5<S> free_velocity(const ContactGeometry<S>& c, const Vec9<S>& v) {
  Vec5<S> nu;
  nu.template head<3>() = v.template head<3>();
  nu[3] = c.R.col(0).dot(v.template segment<3>(3));
  nu[4] = v[6];
  return nu;
}

// Velocity-level quantities of the contacts.
template <class S>
struct ContactRates {
  Vec3<S> omega_s;      // object angular velocity, frame components
  Vec3<S> pd1, pd2;     // d/dt of p_i (body components of x0i − x)
  S ddx1, ddx2;         // Δẋ_i
  Vec4<S> Adot_v;       // Ȧ(X, v) v, rows (Y1, Z1, Y2, Z2)
};

// Ȧv differentiates the rows of compute_rolling_rows along v. The frame vectors turn with
// the object, ṙ_a = ω_s × r_a = R(ω × e_a), so ṙ_aᵀ w = (ω × e_a)ᵀ(Rᵀ w) for any frame vector
// w: (ω × e_Y)ᵀu = ω_X u_Z − ω_Z u_X and (ω × e_Z)ᵀu = ω_Y u_X − ω_X u_Y, with u the body
// components of the tip-to-object relative velocity or of a tip's angular velocity.
template <class S, class T>
void compute_contact_rates(const BasicParameters<T>& p, const FingerKinematics<S>& k, const ContactGeometry<S>& c,
                           const Vec9<S>& v, ContactRates<S>& r) {
  const auto rY = c.R.col(1);
  const auto rZ = c.R.col(2);
  const Vec3<S> qd = v.template head<3>();
  const Vec3<S> xd = v.template segment<3>(3);
  const Vec3<S> w = v.template tail<3>();
  r.omega_s = c.R * w;
  // Body components: u_i = Rᵀ(ẋ0i − ẋ), g_i = Rᵀ ω_fi (ω_f1 = q̇11 e_z).
  const Vec3<S> u1 = c.R.transpose() * Vec3<S>(k.J01 * qd[0] - xd);
  const Vec3<S> u2 = c.R.transpose() * Vec3<S>(k.J02 * qd.template tail<2>() - xd);
  const Vec3<S> g1 = qd[0] * c.R.row(2).transpose();
  const Vec3<S> g2 = c.R.transpose() * tip_angular_velocity_2(k, qd);
  // ṗ = Rᵀ(ẋ0i − ẋ) − ω × p.
  r.pd1 = u1 - w.cross(c.p1);
  r.pd2 = u2 - w.cross(c.p2);
  r.ddx1 = r.pd1[0];
  r.ddx2 = -r.pd2[0];
  auto turn_Y = [&w](const Vec3<S>& u) { return w[0] * u[2] - w[2] * u[0]; };  // ṙ_Yᵀ(R u)
  auto turn_Z = [&w](const Vec3<S>& u) { return w[1] * u[0] - w[0] * u[1]; };  // ṙ_Zᵀ(R u)
  const Vec3<S> acc01 = tip_bias_acceleration_1(p, k, qd);
  const Vec3<S> acc02 = tip_bias_acceleration_2(p, k, qd);
  const Vec3<S> wb2 = tip_angular_bias_2(k, qd);  // d/dt(W2) q̇2; W1 is constant
  const S rho1d = -r.ddx1, rho2d = r.ddx2;
  r.Adot_v[0] = turn_Y(u1) + rY.dot(acc01) + rho1d * g1[2] + c.rho1 * turn_Z(g1) + r.pd1[2] * w[0];
  r.Adot_v[1] = turn_Z(u1) + rZ.dot(acc01) - rho1d * g1[1] - c.rho1 * turn_Y(g1) - r.pd1[1] * w[0];
  r.Adot_v[2] = turn_Y(u2) + rY.dot(acc02) + rho2d * g2[2] + c.rho2 * turn_Z(g2) + c.rho2 * rZ.dot(wb2) +
                r.pd2[2] * w[0];
  r.Adot_v[3] = turn_Z(u2) + rZ.dot(acc02) - rho2d * g2[1] - c.rho2 * turn_Y(g2) - c.rho2 * rY.dot(wb2) -
                r.pd2[1] * w[0];
}

}  // namespace softpinch
