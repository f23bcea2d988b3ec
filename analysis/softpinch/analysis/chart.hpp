// Local coordinates around a configuration, and the exact derivatives of the potential
// that the equilibrium and stability analyses need (MODEL.md §12–13).
//
// A configuration increment δ ∈ R⁹ is in velocity coordinates: X ⊞ δ = (q + δq, x + δx,
// quat ⊗ Exp(δθ)), δθ a body-frame rotation increment. Gradients "with respect to the
// velocity coordinates" are ∂/∂δ at δ = 0, so ∇V · v = dV/dt for every velocity v.
#pragma once

#include "softpinch/closed_loop.hpp"
#include "softpinch/dual.hpp"
#include "softpinch/rotation.hpp"

namespace softpinch::analysis {

// X ⊞ δ.
template <class S>
Configuration<S> retract(const Configuration<double>& X, const Vec9<S>& delta) {
  Configuration<S> out;
  out.q = X.q.cast<S>() + delta.template head<3>();
  out.x = X.x.cast<S>() + delta.template segment<3>(3);
  out.quat = quaternion_plus(Vec4<S>(X.quat.cast<S>()), Vec3<S>(delta.template tail<3>()));
  return out;
}

// δ with X ⊞ δ = Y (rotation part through the logarithm).
inline Vec9<double> local_difference(const Configuration<double>& X, const Configuration<double>& Y) {
  Vec9<double> d;
  d.head<3>() = Y.q - X.q;
  d.segment<3>(3) = Y.x - X.x;
  Vec4<double> conj = X.quat.normalized();
  conj.tail<3>() *= -1;
  d.tail<3>() = quaternion_log(quaternion_multiply(conj, Vec4<double>(Y.quat.normalized())));
  return d;
}

// V(X) = E − K (energy.hpp).
template <class S>
S potential_at(const Model& m, const Configuration<S>& X) {
  Workspace<S> ws;
  compute_positions(m, X, ws);
  return potential_energy(m, X, ws);
}

// ∇V(X) in velocity coordinates, exact (one dual pass per coordinate).
inline Vec9<double> potential_gradient(const Model& m, const Configuration<double>& X) {
  using D = Dual<double>;
  Vec9<double> g;
  for (int j = 0; j < kNv; ++j) {
    Vec9<D> delta = Vec9<D>::Zero();
    delta[j].der = 1;
    g[j] = potential_at(m, retract(X, delta)).der;
  }
  return g;
}

// N(X), the 9×5 basis of admissible velocities (constraints.hpp).
inline Mat95<double> null_space_at(const Model& m, const Configuration<double>& X) {
  Workspace<double> ws;
  compute_positions(m, X, ws);
  return null_space_basis(m.p, ws.kin, ws.geo);
}

// N(X)ᵀ ∇V(X): zero exactly at an equilibrium (§12).
inline Vec5<double> balance_force(const Model& m, const Configuration<double>& X) {
  return null_space_at(m, X).transpose() * potential_gradient(m, X);
}

// The damping metric G(X) with D = vᵀ G v (energy.hpp's D written as a quadratic form):
//   G = c_φ (Rᵀe_x)(Rᵀe_x)ᵀ on ω  +  diag(c1, c20, c2) on q̇  +  Σ c_Δi Δx_i G_iᵀ G_i.
inline Eigen::Matrix<double, 9, 9> damping_metric(const Model& m, const Configuration<double>& X) {
  Workspace<double> ws;
  compute_positions(m, X, ws);
  const Parameters& p = m.p;
  Eigen::Matrix<double, 9, 9> G = Eigen::Matrix<double, 9, 9>::Zero();
  const Vec3<double> ex_body = ws.geo.R.row(0).transpose();
  G.bottomRightCorner<3, 3>() = p.c_phi * ex_body * ex_body.transpose();
  G(0, 0) += p.c1;
  G(1, 1) += p.c20;
  G(2, 2) += p.c2;
  G += p.c_delta1 * ws.geo.dx1 * ws.geo.G1.transpose() * ws.geo.G1;
  G += p.c_delta2 * ws.geo.dx2 * ws.geo.G2.transpose() * ws.geo.G2;
  return G;
}

// Diagonal of the mass matrix at X.
inline Vec9<double> mass_diagonal_at(const Model& m, const Configuration<double>& X) {
  Workspace<double> ws;
  compute_positions(m, X, ws);
  Vec9<double> mass, bias;
  compute_mass_and_bias(m, ws, Vec9<double>(Vec9<double>::Zero()), mass, bias);
  return mass;
}

}  // namespace softpinch::analysis
