// Equations of motion with the four rolling multipliers (MODEL.md §5, §7, §8).
//
//   Mass(X) v̇ + b(X, v) = τ(X, v, u) + A(X)ᵀ λ,      A(X) v̇ + Ȧ(X, v) v = 0
//
// Mass(X) = blockdiag(H1, H2(q2), M I3, H) is diagonal here (H2 is diagonal, MODEL.md §2),
// so the constrained solve is a 4×4 Schur complement (schur_complement, solve_ldlt4):
//   (A M⁻¹ Aᵀ) λ = −Ȧv − A M⁻¹(τ − b),   v̇ = M⁻¹(τ − b + Aᵀλ).
// τ collects gravity, the normal forces −f_i G_iᵀ (G_i = ∂Δx_i/∂v), the spin damping
// −c_φ (e_xᵀ ω_s) Rᵀ e_x on ω, and the controller u on q̇.
#pragma once

#include <cmath>

#include "softpinch/workspace.hpp"

namespace softpinch {

// Position-level stage: kinematics, contact geometry, rolling rows.
template <class S, class T>
void compute_positions(const BasicModel<T>& m, const Configuration<S>& X, Workspace<S>& ws) {
  compute_finger_kinematics(m.p, X.q, ws.kin);
  compute_contact_geometry(m.p, ws.kin, X, ws.geo);
  compute_rolling_rows(m.p, ws.kin, ws.geo, ws.A);
}

// Diagonal of the mass matrix and the bias b(X, v).
template <class S, class T>
void compute_mass_and_bias(const BasicModel<T>& m, const Workspace<S>& ws, const Vec9<S>& v, Vec9<S>& mass, Vec9<S>& bias) {
  const auto& p = m.p;
  const S s21 = ws.kin.s21, c21 = ws.kin.c21;
  const S H2a = m.Ip * c21 * c21 + p.I_XX21 * s21 * s21;
  const S dH2a = 2.0 * (p.I_XX21 - m.Ip) * s21 * c21;  // ∂H2a/∂q21
  mass << S(m.H1), H2a, S(m.Ip), S(p.M), S(p.M), S(p.M), S(p.I_XX), S(p.I_YY), S(p.I_ZZ);
  const Vec3<S> w = v.template tail<3>();
  const Vec3<S> Hw(p.I_XX * w[0], p.I_YY * w[1], p.I_ZZ * w[2]);
  bias.setZero();
  bias[1] = dH2a * v[1] * v[2];
  bias[2] = -0.5 * dH2a * v[1] * v[1];
  bias.template tail<3>() = w.cross(Hw);
}

// The constrained solve in the rows' structure (constraints.hpp): A has the translational
// blocks −r_Yᵀ (rows Y1, Y2) and −r_Zᵀ (rows Z1, Z2), whose products in A M⁻¹ Aᵀ are
// r_aᵀr_b / M = 1/M or 0 (R is orthonormal), finger 1 only in column q̇11, finger 2 only in
// (q̇20, q̇21), and the object's rotation columns (Z_i, 0, ±l_i) or (−Y_i, ∓l_i, 0). So the ten
// entries of the symmetric 4×4 Schur complement are the closed forms below (docs/model-notes.md,
// "The constrained solve"), and A a, Aᵀ λ skip the structural zeros.
template <class S, class T>
void schur_complement(const BasicModel<T>& m, const Mat49<S>& A, const ContactGeometry<S>& c, const S& inv_H2,
                      Mat4<S>& K) {
  const S a00 = A(0, 0), a10 = A(1, 0), a21 = A(2, 1), a22 = A(2, 2), a31 = A(3, 1), a32 = A(3, 2);
  const S iX_Y1 = m.inv_I[0] * c.Y1, iX_Y2 = m.inv_I[0] * c.Y2;
  const S iX_Z1 = m.inv_I[0] * c.Z1, iX_Z2 = m.inv_I[0] * c.Z2;
  K(0, 0) = m.inv_H1 * a00 * a00 + iX_Z1 * c.Z1 + m.schur_const[0];
  K(1, 0) = m.inv_H1 * a10 * a00 - iX_Y1 * c.Z1;
  K(1, 1) = m.inv_H1 * a10 * a10 + iX_Y1 * c.Y1 + m.schur_const[1];
  K(2, 0) = iX_Z2 * c.Z1 + m.schur_const[2];
  K(2, 1) = -iX_Y1 * c.Z2;
  K(2, 2) = inv_H2 * a21 * a21 + m.inv_Ip * a22 * a22 + iX_Z2 * c.Z2 + m.schur_const[3];
  K(3, 0) = -iX_Y2 * c.Z1;
  K(3, 1) = iX_Y2 * c.Y1 + m.schur_const[4];
  K(3, 2) = inv_H2 * a31 * a21 + m.inv_Ip * a32 * a22 - iX_Y2 * c.Z2;
  K(3, 3) = inv_H2 * a31 * a31 + m.inv_Ip * a32 * a32 + iX_Y2 * c.Y2 + m.schur_const[5];
}

// A a for a 9-vector a (the nonzeros of compute_rolling_rows only).
template <class S>
Vec4<S> rows_times(const Mat49<S>& A, const Vec9<S>& a) {
  const S aY = A(0, 3) * a[3] + A(0, 4) * a[4] + A(0, 5) * a[5];  // −r_Yᵀ a_x
  const S aZ = A(1, 3) * a[3] + A(1, 4) * a[4] + A(1, 5) * a[5];  // −r_Zᵀ a_x
  return Vec4<S>(A(0, 0) * a[0] + aY + A(0, 6) * a[6] + A(0, 8) * a[8],
                 A(1, 0) * a[0] + aZ + A(1, 6) * a[6] + A(1, 7) * a[7],
                 A(2, 1) * a[1] + A(2, 2) * a[2] + aY + A(2, 6) * a[6] + A(2, 8) * a[8],
                 A(3, 1) * a[1] + A(3, 2) * a[2] + aZ + A(3, 6) * a[6] + A(3, 7) * a[7]);
}

// Aᵀ λ (the nonzeros of compute_rolling_rows only).
template <class S>
Vec9<S> rows_transpose_times(const Mat49<S>& A, const Vec4<S>& l) {
  Vec9<S> r;
  r[0] = A(0, 0) * l[0] + A(1, 0) * l[1];
  r[1] = A(2, 1) * l[2] + A(3, 1) * l[3];
  r[2] = A(2, 2) * l[2] + A(3, 2) * l[3];
  const S lY = l[0] + l[2], lZ = l[1] + l[3];
  for (int j = 3; j < 6; ++j) r[j] = A(0, j) * lY + A(1, j) * lZ;
  r[6] = A(0, 6) * l[0] + A(1, 6) * l[1] + A(2, 6) * l[2] + A(3, 6) * l[3];
  r[7] = A(1, 7) * l[1] + A(3, 7) * l[3];
  r[8] = A(0, 8) * l[0] + A(2, 8) * l[2];
  return r;
}

// K x = b for a symmetric positive definite 4×4 K (lower triangle read) by K = L D Lᵀ:
// no square roots, four divisions.
template <class S>
Vec4<S> solve_ldlt4(const Mat4<S>& K, const Vec4<S>& b) {
  const S d0 = K(0, 0), i0 = 1.0 / d0;
  const S l10 = K(1, 0) * i0, l20 = K(2, 0) * i0, l30 = K(3, 0) * i0;
  const S d1 = K(1, 1) - l10 * K(1, 0), i1 = 1.0 / d1;
  const S e21 = K(2, 1) - l20 * K(1, 0), e31 = K(3, 1) - l30 * K(1, 0);
  const S l21 = e21 * i1, l31 = e31 * i1;
  const S d2 = K(2, 2) - l20 * K(2, 0) - l21 * e21, i2 = 1.0 / d2;
  const S e32 = K(3, 2) - l30 * K(2, 0) - l31 * e21;
  const S l32 = e32 * i2;
  const S d3 = K(3, 3) - l30 * K(3, 0) - l31 * e31 - l32 * e32, i3 = 1.0 / d3;
  // L z = b, then D Lᵀ x = z.
  const S z0 = b[0], z1 = b[1] - l10 * z0, z2 = b[2] - l20 * z0 - l21 * z1;
  const S z3 = b[3] - l30 * z0 - l31 * z1 - l32 * z2;
  Vec4<S> x;
  x[3] = z3 * i3;
  x[2] = z2 * i2 - l32 * x[3];
  x[1] = z1 * i1 - l21 * x[2] - l31 * x[3];
  x[0] = z0 * i0 - l10 * x[1] - l20 * x[2] - l30 * x[3];
  return x;
}

// Applied generalised forces τ(X, v, u). Needs positions and contact rates.
template <class S, class T>
void compute_applied_forces(const BasicModel<T>& m, const Configuration<S>& X, Workspace<S>& ws) {
  const auto& p = m.p;
  const ContactGeometry<S>& c = ws.geo;
  const Vec9<S>& v = ws.v;
  ws.f1 = p.k1 * c.dx1 * c.dx1 + p.c_delta1 * c.dx1 * ws.rates.ddx1;
  ws.f2 = p.k2 * c.dx2 * c.dx2 + p.c_delta2 * c.dx2 * ws.rates.ddx2;
  compute_control(m, ws.kin, X.q, Vec3<S>(v.template head<3>()), ws.ctrl);
  ws.force = -ws.f1 * c.G1.transpose() - ws.f2 * c.G2.transpose();
  ws.force.template head<3>() += ws.ctrl.u - finger_gravity_gradient(p, ws.kin);
  ws.force[4] += p.M * p.g;
  // Spin damping: torque −c_φ ω_sx e_x in the frame, Rᵀ of it in body components.
  const S omega_sx = ws.rates.omega_s[0];
  ws.force.template tail<3>() -= (p.c_phi * omega_sx) * c.R.row(0).transpose();
}

// Velocity-level stage and the constrained solve. compute_positions must have run on X.
template <class S, class T>
void compute_forward_dynamics(const BasicModel<T>& m, const Configuration<S>& X, const Vec9<S>& v, Workspace<S>& ws) {
  ws.v = v;
  compute_contact_rates(m.p, ws.kin, ws.geo, v, ws.rates);
  compute_applied_forces(m, X, ws);
  compute_mass_and_bias(m, ws, v, ws.mass, ws.bias);
  const S inv_H2 = 1.0 / ws.mass[1];
  Vec9<S> minv;
  minv << S(m.inv_H1), inv_H2, S(m.inv_Ip), S(m.inv_M), S(m.inv_M), S(m.inv_M), S(m.inv_I[0]), S(m.inv_I[1]),
      S(m.inv_I[2]);
  const Vec9<S> free_acc = minv.cwiseProduct(ws.force - ws.bias);
  Mat4<S> K;
  schur_complement(m, ws.A, ws.geo, inv_H2, K);
  ws.lambda = solve_ldlt4(K, Vec4<S>(-ws.rates.Adot_v - rows_times(ws.A, free_acc)));
  ws.vdot = free_acc + minv.cwiseProduct(rows_transpose_times(ws.A, ws.lambda));
}

}  // namespace softpinch
