// Rotations: unit quaternions (w, x, y, z), rotation matrices and the exponential map.
// Templated on the scalar so that dual numbers pass through.
#pragma once

#include <cmath>

#include "softpinch/types.hpp"

namespace softpinch {

// Rotation matrix of the unit quaternion quat/|quat| (body to frame).
template <class S>
Mat3<S> rotation_matrix(const Vec4<S>& quat) {
  using std::sqrt;
  const S n = sqrt(quat.squaredNorm());
  const S w = quat[0] / n, x = quat[1] / n, y = quat[2] / n, z = quat[3] / n;
  Mat3<S> R;
  R << 1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y),
       2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x),
       2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y);
  return R;
}

// dquat/dt = ½ quat ⊗ (0, ω) for body angular velocity ω (MODEL.md §1: dR/dt = R[ω]×).
template <class S>
Vec4<S> quaternion_rate(const Vec4<S>& quat, const Vec3<S>& omega_body) {
  const S w = quat[0];
  const Vec3<S> u = quat.template tail<3>();
  Vec4<S> dq;
  dq[0] = -0.5 * u.dot(omega_body);
  dq.template tail<3>() = 0.5 * (w * omega_body + u.cross(omega_body));
  return dq;
}

// Quaternion of the rotation vector θ (axis·angle): Exp(θ) = (cos(|θ|/2), sin(|θ|/2) θ/|θ|).
// Below |θ| = 0.1 both factors are Taylor polynomials in |θ|²/4 (next terms under 1e-24), so
// dual numbers get exact derivatives of every order at and near θ = 0, where the closed
// form's derivatives would cancel catastrophically.
template <class S>
Vec4<S> quaternion_exp(const Vec3<S>& theta) {
  using std::cos; using std::sin; using std::sqrt;
  const S a2 = theta.squaredNorm();
  S c, s;  // cos(|θ|/2) and sin(|θ|/2)/|θ|
  if (a2 < 1e-2) {
    const S x = 0.25 * a2;
    c = 1.0 - x * (1.0 / 2 - x * (1.0 / 24 - x * (1.0 / 720 - x * (1.0 / 40320 - x * (1.0 / 3628800 - x / 479001600.0)))));
    s = 0.5 * (1.0 - x * (1.0 / 6 - x * (1.0 / 120 - x * (1.0 / 5040 - x * (1.0 / 362880 - x * (1.0 / 39916800 - x / 6227020800.0))))));
  } else {
    const S a = sqrt(a2);
    c = cos(0.5 * a);
    s = sin(0.5 * a) / a;
  }
  Vec4<S> q;
  q[0] = c;
  q.template tail<3>() = s * theta;
  return q;
}

// Hamilton product a ⊗ b.
template <class S>
Vec4<S> quaternion_multiply(const Vec4<S>& a, const Vec4<S>& b) {
  Vec4<S> r;
  r[0] = a[0] * b[0] - a.template tail<3>().dot(b.template tail<3>());
  r.template tail<3>() = a[0] * b.template tail<3>() + b[0] * a.template tail<3>() +
                         a.template tail<3>().cross(b.template tail<3>());
  return r;
}

// Body-frame increment on SO(3): quat ⊞ θ = quat ⊗ Exp(θ), i.e. R Exp([θ]×).
template <class S>
Vec4<S> quaternion_plus(const Vec4<S>& quat, const Vec3<S>& theta_body) {
  return quaternion_multiply(quat, quaternion_exp(theta_body));
}

// Rotation vector of a unit quaternion (the inverse of quaternion_exp), angle in [0, π].
inline Vec3<double> quaternion_log(Vec4<double> q) {
  q.normalize();
  if (q[0] < 0) q = -q;
  const double s = q.tail<3>().norm();
  if (s < 1e-12) return 2.0 * q.tail<3>();
  return (2.0 * std::atan2(s, q[0]) / s) * q.tail<3>();
}

}  // namespace softpinch
