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

// Quaternion of the rotation vector θ (axis·angle): Exp(θ).
template <class S>
Vec4<S> quaternion_exp(const Vec3<S>& theta) {
  using std::cos; using std::sin; using std::sqrt;
  const S a2 = theta.squaredNorm();
  Vec4<S> q;
  if (a2 < 1e-16) {  // second-order series; exact to rounding there
    q[0] = 1.0 - a2 / 8.0;
    q.template tail<3>() = (0.5 - a2 / 48.0) * theta;
  } else {
    const S a = sqrt(a2);
    q[0] = cos(0.5 * a);
    q.template tail<3>() = (sin(0.5 * a) / a) * theta;
  }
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
