// Contact geometry (MODEL.md §4, Eq. 4–7), from the configuration alone.
//
//   Δx_1 = r1 + l1 + (x01 − x)ᵀ r_X,   Δx_2 = r2 + l2 − (x02 − x)ᵀ r_X
//   Y_i = (x0i − x)ᵀ r_Y,   Z_i = (x0i − x)ᵀ r_Z
//   x_i = x0i + ρ_i r_X,    ρ_1 = r1 − Δx1,  ρ_2 = −(r2 − Δx2)
// The contact point O_i has body coordinates b_i = ((−1)^i l_i, Y_i, Z_i). Its angle from
// the link axis a_i is θ_i with cos θ_i = −(−1)^i r_Xᵀ a_i; past the rim when θ_i ≥ 90°.
#pragma once

#include "softpinch/kinematics.hpp"
#include "softpinch/rotation.hpp"

namespace softpinch {

template <class S>
struct ContactGeometry {
  Mat3<S> R;              // body to frame; columns r_X, r_Y, r_Z
  Vec3<S> p1, p2;         // x0i − x in body components [m]
  S dx1, dx2;             // tip compressions Δx_i [m]
  S Y1, Y2, Z1, Z2;       // contact coordinates on the faces [m]
  S rho1, rho2;           // x_i − x0i = ρ_i r_X [m]
  Vec3<S> xc1, xc2;       // contact points x_i, frame [m]
  S cos_rim1, cos_rim2;   // cos θ_i, contact angle from the link axis
  Row9<S> G1, G2;         // ∂Δx_i/∂v (1×9): Δẋ_i = G_i v, and finger/object normal forces −f_i G_iᵀ
};

template <class S, class T>
void compute_contact_geometry(const BasicParameters<T>& p, const FingerKinematics<S>& k,
                              const Configuration<S>& X, ContactGeometry<S>& c) {
  c.R = rotation_matrix(X.quat);
  const auto rX = c.R.col(0);
  c.p1 = c.R.transpose() * (k.x01 - X.x);
  c.p2 = c.R.transpose() * (k.x02 - X.x);
  c.dx1 = p.r1 + p.l1 + c.p1[0];
  c.dx2 = p.r2 + p.l2 - c.p2[0];
  c.Y1 = c.p1[1]; c.Z1 = c.p1[2];
  c.Y2 = c.p2[1]; c.Z2 = c.p2[2];
  c.rho1 = p.r1 - c.dx1;
  c.rho2 = c.dx2 - p.r2;
  c.xc1 = k.x01 + c.rho1 * rX;
  c.xc2 = k.x02 + c.rho2 * rX;
  c.cos_rim1 = rX.dot(k.a1);
  c.cos_rim2 = -rX.dot(k.a2);
  // Δx1 = const + (x01 − x)ᵀ r_X; a body increment δθ turns r_X by R(δθ × e_X),
  // so ∂Δx1/∂ω = e_X × p1 = (0, −Z1, Y1), and likewise with the sign of Δx2.
  c.G1.setZero();
  c.G1(0) = rX.dot(k.J01);
  c.G1.template segment<3>(3) = -rX.transpose();
  c.G1(7) = -c.Z1; c.G1(8) = c.Y1;
  c.G2.setZero();
  c.G2.template segment<2>(1) = -(rX.transpose() * k.J02);
  c.G2.template segment<3>(3) = rX.transpose();
  c.G2(7) = c.Z2; c.G2(8) = -c.Y2;
}

// The margins of the physical conditions of §4, all > 0 while the grasp holds, in the order
// Δx_i, r_i − Δx_i, h/2 ∓ Y_i, d/2 ∓ Z_i, cos θ_i (i = 1, 2 within each pair).
inline constexpr int kNumMargins = 14;
template <class S, class T>
Eigen::Matrix<S, kNumMargins, 1> contact_margins(const BasicParameters<T>& p, const ContactGeometry<S>& c) {
  const T hh = 0.5 * p.h, hd = 0.5 * p.d;
  Eigen::Matrix<S, kNumMargins, 1> g;
  g << c.dx1, c.dx2, p.r1 - c.dx1, p.r2 - c.dx2, hh - c.Y1, hh + c.Y1, hh - c.Y2, hh + c.Y2, hd - c.Z1,
      hd + c.Z1, hd - c.Z2, hd + c.Z2, c.cos_rim1, c.cos_rim2;
  return g;
}

}  // namespace softpinch
