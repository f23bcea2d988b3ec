// Equations of motion with the four rolling multipliers (MODEL.md §5, §7, §8).
//
//   Mass(X) v̇ + b(X, v) = τ(X, v, u) + A(X)ᵀ λ,      A(X) v̇ + Ȧ(X, v) v = 0
//
// Mass(X) = blockdiag(H1, H2(q2), M I3, H) is diagonal here (H2 is diagonal, MODEL.md §2),
// so the constrained solve is a 4×4 Schur complement:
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

// Lower Cholesky factor of a 4×4 symmetric positive definite matrix (no pivoting needed).
template <class S>
void cholesky4(const Mat4<S>& a, Mat4<S>& L) {
  using std::sqrt;
  L.setZero();
  for (int j = 0; j < 4; ++j) {
    S d = a(j, j);
    for (int k = 0; k < j; ++k) d -= L(j, k) * L(j, k);
    L(j, j) = sqrt(d);
    for (int i = j + 1; i < 4; ++i) {
      S s = a(i, j);
      for (int k = 0; k < j; ++k) s -= L(i, k) * L(j, k);
      L(i, j) = s / L(j, j);
    }
  }
}

template <class S>
Vec4<S> cholesky4_solve(const Mat4<S>& L, Vec4<S> b) {
  for (int i = 0; i < 4; ++i) {
    for (int k = 0; k < i; ++k) b[i] -= L(i, k) * b[k];
    b[i] /= L(i, i);
  }
  for (int i = 3; i >= 0; --i) {
    for (int k = i + 1; k < 4; ++k) b[i] -= L(k, i) * b[k];
    b[i] /= L(i, i);
  }
  return b;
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
  const Vec9<S> minv = ws.mass.cwiseInverse();
  const Vec9<S> free_acc = minv.cwiseProduct(ws.force - ws.bias);
  const Eigen::Matrix<S, 4, 9> AMinv = ws.A * minv.asDiagonal();
  const Mat4<S> schur = AMinv * ws.A.transpose();
  cholesky4(schur, ws.schur_L);
  ws.lambda = cholesky4_solve(ws.schur_L, Vec4<S>(-ws.rates.Adot_v - ws.A * free_acc));
  ws.vdot = free_acc + minv.cwiseProduct(ws.A.transpose() * ws.lambda);
}

}  // namespace softpinch
