// Energy, dissipation and the paper's ΔP + W (MODEL.md §10, Eq. 52–55).
//
//   E = K + V,
//   V = k1Δx1³/3 + k2Δx2³/3 + (f_d/(2(r1+r2)))|x01 − x02|² + M g ((y01 + y02)/2 − y)
//       + P1 + P2 + (γ_M/2)(M̂ − M)² + Σ (γ_Ni/2) N̂_i² + (γ_N02/2) N̂_02²
//   (P1 + P2 are left out when the controller compensates the fingers' gravity),
//   dE/dt = −D,  D = c_φ (e_xᵀ ω_s)² + Σ q̇_iᵀ C_i q̇_i + Σ c_Δi Δx_i Δẋ_i².
#pragma once

#include "softpinch/controller.hpp"
#include "softpinch/workspace.hpp"

namespace softpinch {

template <class S>
S kinetic_energy(const Vec9<S>& mass_diagonal, const Vec9<S>& v) {
  return 0.5 * mass_diagonal.dot(v.cwiseProduct(v));
}

// V(X) = E − K. Needs compute_positions on X.
template <class S, class T>
S potential_energy(const BasicModel<T>& m, const Configuration<S>& X, const Workspace<S>& ws) {
  const auto& p = m.p;
  const ContactGeometry<S>& c = ws.geo;
  const FingerKinematics<S>& k = ws.kin;
  ControllerOutput<S> est;
  compute_estimates(m, k, X.q, est);
  S V = (p.k1 / 3.0) * c.dx1 * c.dx1 * c.dx1 + (p.k2 / 3.0) * c.dx2 * c.dx2 * c.dx2;
  V += (0.5 * m.fd_over_r) * (k.x01 - k.x02).squaredNorm();
  V += p.M * p.g * (0.5 * (k.x01[1] + k.x02[1]) - X.x[1]);
  if (!p.gravity_compensation) {
    V -= p.m11 * p.g * 0.5 * p.l11 * k.c11;
    V -= p.m21 * p.g * 0.5 * p.l21 * k.c21 * k.c20;
  }
  const S dM = est.M_hat - p.M;
  V += 0.5 * p.gamma_M * dM * dM + 0.5 * p.gamma_N1 * est.N_hat1 * est.N_hat1 +
       0.5 * p.gamma_N2 * est.N_hat2 * est.N_hat2 + 0.5 * p.gamma_N02 * est.N_hat02 * est.N_hat02;
  return V;
}

// D(X, v) ≥ 0. Needs compute_forward_dynamics (or compute_contact_rates) on X, v.
template <class S, class T>
S dissipation(const BasicModel<T>& m, const Workspace<S>& ws) {
  const auto& p = m.p;
  const Vec9<S>& v = ws.v;
  const S wx = ws.rates.omega_s[0];
  return p.c_phi * wx * wx + p.c1 * v[0] * v[0] + p.c20 * v[1] * v[1] + p.c2 * v[2] * v[2] +
         p.c_delta1 * ws.geo.dx1 * ws.rates.ddx1 * ws.rates.ddx1 +
         p.c_delta2 * ws.geo.dx2 * ws.rates.ddx2 * ws.rates.ddx2;
}

// The paper's ΔP + W (Eq. 54–55), reported beside E; not monotone (MODEL.md §10).
template <class S, class T>
S paper_potential(const BasicModel<T>& m, const Configuration<S>& X, const Workspace<S>& ws) {
  const auto& p = m.p;
  const ContactGeometry<S>& c = ws.geo;
  ControllerOutput<S> est;
  compute_estimates(m, ws.kin, X.q, est);
  // ∫_0^δ k((Δx_d + ξ)² − Δx_d²) dξ = k(δ³/3 + Δx_d δ²).
  const S d1 = c.dx1 - m.dxd.dx1, d2 = c.dx2 - m.dxd.dx2;
  S W = p.k1 * (d1 * d1 * d1 / 3.0 + m.dxd.dx1 * d1 * d1) + p.k2 * (d2 * d2 * d2 / 3.0 + m.dxd.dx2 * d2 * d2);
  const S dY = c.Y1 - c.Y2, dZ = c.Z1 - c.Z2;
  W += 0.5 * m.fd_over_r * (dY * dY + dZ * dZ);
  W += p.M * p.g * (0.5 * (ws.kin.x01[1] + ws.kin.x02[1]) - X.x[1]);
  const S dM = est.M_hat - p.M;
  W += 0.5 * p.gamma_M * dM * dM + 0.5 * p.gamma_N1 * est.N_hat1 * est.N_hat1 +
       0.5 * p.gamma_N2 * est.N_hat2 * est.N_hat2 + 0.5 * p.gamma_N02 * est.N_hat02 * est.N_hat02;
  return W;
}

}  // namespace softpinch
