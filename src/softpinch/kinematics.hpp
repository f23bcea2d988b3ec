// Finger kinematics (MODEL.md §2): link axes, tip centres, their Jacobians and the
// tips' angular velocities.
//
//   a1 = Rz(q11) e_y = (−sin q11, cos q11, 0),            x01 = l11 a1
//   a2 = Rx(q20) Rz(q21) e_y = (−s21, c21 c20, c21 s20),   x02 = O' + l21 a2,  O' = (L, 0, 0)
//   J0i = ∂x0i/∂qi,   ω_f1 = q̇11 e_z,   ω_f2 = W2 q̇2 = q̇20 e_x + q̇21 Rx(q20) e_z
#pragma once

#include <cmath>

#include "softpinch/parameters.hpp"
#include "softpinch/types.hpp"

namespace softpinch {

template <class S>
struct FingerKinematics {
  Vec3<S> a1, a2;    // link axes, frame components
  Vec3<S> x01, x02;  // tip centres, frame [m]
  Vec3<S> J01;       // ∂x01/∂q11 (3×1)
  Mat32<S> J02;      // ∂x02/∂(q20, q21) (3×2)
  Vec3<S> w2_q21;    // Rx(q20) e_z: ω_f2 = q̇20 e_x + q̇21 w2_q21
  // Angle-only values reused by the dynamics.
  S s11, c11, s20, c20, s21, c21;
};

// Positions and Jacobians from q = (q11, q20, q21).
// sin x and cos x; for double one call of the C library's sincos, the same values as
// sin and cos (glibc computes both with the same argument reduction and kernels).
template <class S>
void sin_cos(const S& x, S& s, S& c) {
  using std::cos; using std::sin;
  s = sin(x);
  c = cos(x);
}
#if defined(__GLIBC__)
inline void sin_cos(double x, double& s, double& c) { ::sincos(x, &s, &c); }
#endif

template <class S, class T>
void compute_finger_kinematics(const BasicParameters<T>& p, const Vec3<S>& q, FingerKinematics<S>& k) {
  sin_cos(q[0], k.s11, k.c11);
  sin_cos(q[1], k.s20, k.c20);
  sin_cos(q[2], k.s21, k.c21);
  k.a1 << -k.s11, k.c11, S(0);
  k.x01 = p.l11 * k.a1;
  k.J01 << -p.l11 * k.c11, -p.l11 * k.s11, S(0);
  k.a2 << -k.s21, k.c21 * k.c20, k.c21 * k.s20;
  k.x02 = p.l21 * k.a2;
  k.x02[0] += p.L;
  k.J02.col(0) << S(0), -p.l21 * k.c21 * k.s20, p.l21 * k.c21 * k.c20;
  k.J02.col(1) << -p.l21 * k.c21, -p.l21 * k.s21 * k.c20, -p.l21 * k.s21 * k.s20;
  k.w2_q21 << S(0), -k.s20, k.c20;
}

// Tip angular velocities, frame components.
template <class S>
Vec3<S> tip_angular_velocity_1(const Vec3<S>& qd) { return Vec3<S>(S(0), S(0), qd[0]); }

template <class S>
Vec3<S> tip_angular_velocity_2(const FingerKinematics<S>& k, const Vec3<S>& qd) {
  Vec3<S> w = qd[2] * k.w2_q21;
  w[0] += qd[1];
  return w;
}

// J̇01 q̇1 and J̇02 q̇2: the tip-centre accelerations at zero joint acceleration.
template <class S, class T>
Vec3<S> tip_bias_acceleration_1(const BasicParameters<T>& p, const FingerKinematics<S>& k, const Vec3<S>& qd) {
  return (-p.l11 * qd[0] * qd[0]) * k.a1;
}

template <class S, class T>
Vec3<S> tip_bias_acceleration_2(const BasicParameters<T>& p, const FingerKinematics<S>& k, const Vec3<S>& qd) {
  const S w0 = qd[1], w1 = qd[2];
  // l21 (∂²a2/∂q20² w0² + 2 ∂²a2/∂q20∂q21 w0 w1 + ∂²a2/∂q21² w1²), with
  // ∂²a2/∂q20² = −(0, c21 c20, c21 s20), ∂²a2/∂q20∂q21 = (0, s21 s20, −s21 c20),
  // ∂²a2/∂q21² = (s21, −c21 c20, −c21 s20).
  const S sq = w0 * w0 + w1 * w1, cross = 2.0 * w0 * w1;
  return p.l21 * Vec3<S>(k.s21 * (w1 * w1), -k.c21 * k.c20 * sq + k.s21 * k.s20 * cross,
                         -k.c21 * k.s20 * sq - k.s21 * k.c20 * cross);
}

// d/dt(W2) q̇2 = q̇20 q̇21 d/dq20 Rx(q20) e_z.
template <class S>
Vec3<S> tip_angular_bias_2(const FingerKinematics<S>& k, const Vec3<S>& qd) {
  return Vec3<S>(S(0), -k.c20, -k.s20) * (qd[1] * qd[2]);
}

}  // namespace softpinch
