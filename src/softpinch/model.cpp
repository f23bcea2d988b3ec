#include "softpinch/model.hpp"

#include <type_traits>

#include "softpinch/dual.hpp"
#include "softpinch/kinematics.hpp"

namespace softpinch {

template <class T>
BasicModel<T>::BasicModel(const BasicParameters<T>& params, const Vec3<double>& q_initial)
    : p(params), q0(q_initial) {
  if constexpr (std::is_same_v<T, double>) validate(p);
  H1 = p.I_YY11 + p.m11 * 0.25 * p.l11 * p.l11;
  Ip = p.I_YY21 + p.m21 * 0.25 * p.l21 * p.l21;
  fd_over_r = p.f_d / (p.r1 + p.r2);
  inv_H1 = 1.0 / H1;
  inv_Ip = 1.0 / Ip;
  inv_M = 1.0 / p.M;
  inv_I << 1.0 / p.I_XX, 1.0 / p.I_YY, 1.0 / p.I_ZZ;
  schur_const << inv_M + p.l1 * p.l1 * inv_I[2], inv_M + p.l1 * p.l1 * inv_I[1], inv_M - p.l1 * p.l2 * inv_I[2],
      inv_M + p.l2 * p.l2 * inv_I[2], inv_M - p.l1 * p.l2 * inv_I[1], inv_M + p.l2 * p.l2 * inv_I[1];
  estimator_gain << p.g / (2.0 * p.gamma_M), p.r1 / p.gamma_N1, p.r2 / p.gamma_N02, p.r2 / p.gamma_N2;
  FingerKinematics<T> k;
  compute_finger_kinematics(p, Vec3<T>(q0.cast<T>()), k);
  y0_sum0 = k.x01[1] + k.x02[1];
  dxd = desired_compression(p);
}

template struct BasicModel<double>;
template struct BasicModel<Dual<double>>;
template struct BasicModel<Dual<Dual<double>>>;

}  // namespace softpinch
