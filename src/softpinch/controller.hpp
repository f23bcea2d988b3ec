// The blind controller of MODEL.md §9 (Eq. 29–33) with its estimators in closed form.
//
//   u_i = −C_i q̇_i + (−1)^i (f_d/(r1+r2)) J0iᵀ(x01 − x02) − (M̂ g/2) ∂y0i/∂q_i − r_i N̂_i e_i − r_i N̂_0i e_0i
//   M̂ = M̂(0) + (g/(2γ_M)) (y01 + y02 − y01(0) − y02(0))
//   N̂_1 = N̂_1(0) + (r1/γ_N1)(q11 − q11(0)),  N̂_2 = N̂_2(0) + (r2/γ_N2)(q21 − q21(0)),
//   N̂_02 = N̂_02(0) + (r2/γ_N02)(q20 − q20(0)),  N̂_01 = 0.
// With gravity_compensation the fingers' own gravity torques ∂P_i/∂q_i are added.
#pragma once

#include "softpinch/kinematics.hpp"
#include "softpinch/model.hpp"

namespace softpinch {

template <class S>
struct ControllerOutput {
  S M_hat{}, N_hat1{}, N_hat2{}, N_hat02{};  // estimates [kg], [N]
  Vec3<S> u = Vec3<S>::Zero();               // joint torques (u1, u2) [N m]
};

// Finger gravity torques ∂(P1 + P2)/∂q, P1 = −m11 g (l11/2) c11, P2 = −m21 g (l21/2) c21 c20.
template <class S, class T>
Vec3<S> finger_gravity_gradient(const BasicParameters<T>& p, const FingerKinematics<S>& k) {
  const T w1 = p.m11 * p.g * 0.5 * p.l11;
  const T w2 = p.m21 * p.g * 0.5 * p.l21;
  return Vec3<S>(w1 * k.s11, w2 * k.c21 * k.s20, w2 * k.s21 * k.c20);
}

template <class S, class T>
void compute_estimates(const BasicModel<T>& m, const FingerKinematics<S>& k, const Vec3<S>& q, ControllerOutput<S>& out) {
  const auto& p = m.p;
  out.M_hat = p.M_hat0 + m.estimator_gain[0] * (k.x01[1] + k.x02[1] - m.y0_sum0);
  out.N_hat1 = p.N_hat1_0 + m.estimator_gain[1] * (q[0] - m.q0[0]);
  out.N_hat02 = p.N_hat02_0 + m.estimator_gain[2] * (q[1] - m.q0[1]);
  out.N_hat2 = p.N_hat2_0 + m.estimator_gain[3] * (q[2] - m.q0[2]);
}

template <class S, class T>
void compute_control(const BasicModel<T>& m, const FingerKinematics<S>& k, const Vec3<S>& q, const Vec3<S>& qd,
                     ControllerOutput<S>& out) {
  const auto& p = m.p;
  compute_estimates(m, k, q, out);
  const Vec3<S> d12 = k.x01 - k.x02;
  const S half_Mg = 0.5 * p.g * out.M_hat;
  out.u[0] = -p.c1 * qd[0] - m.fd_over_r * k.J01.dot(d12) - half_Mg * k.J01[1] - p.r1 * out.N_hat1;
  out.u.template tail<2>() = m.fd_over_r * (k.J02.transpose() * d12) - half_Mg * k.J02.row(1).transpose();
  out.u[1] += -p.c20 * qd[1] - p.r2 * out.N_hat02;
  out.u[2] += -p.c2 * qd[2] - p.r2 * out.N_hat2;
  if (p.gravity_compensation) out.u += finger_gravity_gradient(p, k);
}

}  // namespace softpinch
