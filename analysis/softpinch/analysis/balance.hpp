// The balance of the closed loop at rest (MODEL.md §12): V's terms, the relative balance
// residual of N(X)ᵀ∇V(X) = 0, the rolling reactions, and the exact linearisations of the
// balance (in all directions, and along the admissible ones) that the polish and the
// movement's step limits use.
#pragma once

#include "softpinch/analysis/chart.hpp"
#include "softpinch/simulator.hpp"

namespace softpinch::analysis {

// Relative balance residual. With V = Σ_t V_t split into its terms (potential_terms),
// r = N(X)ᵀ∇V(X) has the components r_a = Σ_t Σ_j N_ja ∂_jV_t (j over the 9 velocity
// coordinates), and
//   balance_residual = max_a |r_a| / s_a,   s_a = max_{t,j} |N_ja ∂_jV_t|,
// i.e. each of the five balance equations (three joint torques, the force along r_X, the
// torque about r_X) relative to the largest single generalised-force contribution that
// enters it: one term (a normal force, the controller's internal force, its gravity
// feed-forward M g/2, the object's weight, a finger's weight, an estimator term) acting
// through one velocity coordinate. Exact balance shows as ~1e-15 (rounding).
double balance_residual(const Model& m, const Configuration<double>& X);

// λ with ∇V(X) = A(X)ᵀλ in least squares: at rest the rolling reactions balance −∇V
// (MODEL.md §8 with v = v̇ = 0). Order (λ_Y1, λ_Z1, λ_Y2, λ_Z2) [N].
Vec4<double> rolling_reactions(const Model& m, const Configuration<double>& X);

inline constexpr int kNumTerms = 11;
// V's terms, in the order: k1Δx1³/3, k2Δx2³/3, (f_d/(2(r1+r2)))|x01 − x02|², M g (y01+y02)/2,
// −M g y, P1, P2, (γ_M/2)(M̂ − M)², (γ_N1/2)N̂_1², (γ_N2/2)N̂_2², (γ_N02/2)N̂_02². Their sum is
// potential_energy (P1, P2 are zero with gravity compensation).
// The terms from the kinematics and contact geometry already computed at X.
template <class S>
Eigen::Matrix<S, kNumTerms, 1> potential_terms(const Model& m, const Configuration<S>& X, const FingerKinematics<S>& k,
                                               const ContactGeometry<S>& c) {
  const Parameters& p = m.p;
  ControllerOutput<S> est;
  compute_estimates(m, k, X.q, est);
  const S dM = est.M_hat - p.M;
  Eigen::Matrix<S, kNumTerms, 1> t;
  t[0] = (p.k1 / 3.0) * c.dx1 * c.dx1 * c.dx1;
  t[1] = (p.k2 / 3.0) * c.dx2 * c.dx2 * c.dx2;
  t[2] = (0.5 * m.fd_over_r) * (k.x01 - k.x02).squaredNorm();
  t[3] = (0.5 * p.M * p.g) * (k.x01[1] + k.x02[1]);
  t[4] = -p.M * p.g * X.x[1];
  t[5] = p.gravity_compensation ? S(0) : S(-p.m11 * p.g * 0.5 * p.l11 * k.c11);
  t[6] = p.gravity_compensation ? S(0) : S(-p.m21 * p.g * 0.5 * p.l21 * k.c21 * k.c20);
  t[7] = 0.5 * p.gamma_M * dM * dM;
  t[8] = 0.5 * p.gamma_N1 * est.N_hat1 * est.N_hat1;
  t[9] = 0.5 * p.gamma_N2 * est.N_hat2 * est.N_hat2;
  t[10] = 0.5 * p.gamma_N02 * est.N_hat02 * est.N_hat02;
  return t;
}

template <class S>
Eigen::Matrix<S, kNumTerms, 1> potential_terms(const Model& m, const Configuration<S>& X) {
  FingerKinematics<S> k;
  ContactGeometry<S> c;
  compute_finger_kinematics(m.p, X.q, k);
  compute_contact_geometry(m.p, k, X, c);
  return potential_terms(m, X, k, c);
}

// The kNumMargins margins of physical_margins (simulator.hpp), same order, for any scalar.
template <class S>
Eigen::Matrix<S, kNumMargins, 1> margins_of(const Model& m, const ContactGeometry<S>& c) {
  return contact_margins(m.p, c);
}

// Y ⊞ δ for a configuration of any scalar (chart.hpp's retract has a plain base point).
template <class S>
Configuration<S> plus_configuration(const Configuration<S>& Y, const Vec9<S>& delta) {
  Configuration<S> out;
  out.q = Y.q + delta.template head<3>();
  out.x = Y.x + delta.template segment<3>(3);
  out.quat = quaternion_plus(Y.quat, Vec3<S>(delta.template tail<3>()));
  return out;
}

template <class S>
Configuration<S> cast_configuration(const Configuration<double>& X) {
  return {X.q.cast<S>(), X.x.cast<S>(), X.quat.cast<S>()};
}

// r(X) = N(X)ᵀ∇V(X) and its exact Jacobian J = ∂r(X ⊞ δ)/∂δ at δ = 0 (5×9).
struct BalanceLinearisation {
  Vec5<double> r = Vec5<double>::Zero();
  Eigen::Matrix<double, 5, 9> J = Eigen::Matrix<double, 5, 9>::Zero();
};
BalanceLinearisation balance_linearisation(const Model& m, const Configuration<double>& X);

// The same along the admissible directions, with the potential's Hessian there, all exact:
// r = Nᵀ∇V, Nᵀ H N with H = ∂²V(X ⊞ δ)/∂δ² at δ = 0 (9×9), and J N (5×5), from
//   (J N)_ab = (Nᵀ H N)_ab + ∇Vᵀ ∂_b N_a + ½ ∇_θV · (N_θb × N_θa),
// ∂_b the derivative along N_b and N_θ the rotation rows of N: the last term is the
// second-order part of two body-frame increments, (X ⊞ u) ⊞ w = X ⊞ (u + w + ½ (0, 0, u_θ × w_θ))
// + O(3). One second-order pass of V along N and one first-order pass of N (src/softpinch/jet.hpp).
struct AdmissibleLinearisation {
  Vec5<double> r = Vec5<double>::Zero();
  Eigen::Matrix<double, 5, 5> NHN = Eigen::Matrix<double, 5, 5>::Zero();
  Eigen::Matrix<double, 5, 5> JN = Eigen::Matrix<double, 5, 5>::Zero();
};
AdmissibleLinearisation admissible_linearisation(const Model& m, const Configuration<double>& X);

}  // namespace softpinch::analysis
