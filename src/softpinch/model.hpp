// The constant model: parameters, derived constants, and the controller's reference pose.
//
// A Model never changes once built; everything a computation writes goes into a
// Workspace (workspace.hpp). The estimators of MODEL.md §9 are closed forms in the joint
// angles and depend on q(0) and y01(0) + y02(0), so the initial joint angles are part of
// the model.
#pragma once

#include "softpinch/desired_compression.hpp"
#include "softpinch/parameters.hpp"
#include "softpinch/types.hpp"

namespace softpinch {

// T is double except in analyses that differentiate with respect to a parameter, which
// build a BasicModel of dual numbers from a valid Model (cast_model).
template <class T>
struct BasicModel {
  // Validates p when T is double (throws InvalidValue). q0 = (q11, q20, q21) at t = 0.
  explicit BasicModel(const BasicParameters<T>& p, const Vec3<double>& q0 = Vec3<double>::Zero());

  BasicParameters<T> p;
  Vec3<double> q0 = Vec3<double>::Zero();  // joint angles at t = 0 (the estimators' reference) [rad]
  T H1 = 0;          // inertia of finger 1 about its joint, I_YY11 + m11 (l11/2)²
  T Ip = 0;          // I_YY21 + m21 (l21/2)²
  T fd_over_r = 0;   // f_d/(r1 + r2)
  // Constants of the constrained solve (dynamics.hpp): the inverse masses and the parts of
  // A M⁻¹ Aᵀ that do not move, (1/M + l1²/I_ZZ, 1/M + l1²/I_YY, 1/M − l1 l2/I_ZZ,
  // 1/M + l2²/I_ZZ, 1/M − l1 l2/I_YY, 1/M + l2²/I_YY).
  T inv_H1 = 0, inv_Ip = 0, inv_M = 0;
  Vec3<T> inv_I = Vec3<T>::Zero();  // (1/I_XX, 1/I_YY, 1/I_ZZ)
  Eigen::Matrix<T, 6, 1> schur_const = Eigen::Matrix<T, 6, 1>::Zero();
  T y0_sum0 = 0;     // y01(0) + y02(0) [m]
  Vec4<T> estimator_gain = Vec4<T>::Zero();  // g/(2γ_M), r1/γ_N1, r2/γ_N02, r2/γ_N2 (controller.hpp)
  BasicDesiredCompression<T> dxd;  // Δx_di of §11
};
using Model = BasicModel<double>;

// The model m with its parameters as S (derived constants recomputed in S, q0 kept).
template <class S, class T>
BasicModel<S> cast_model(const BasicModel<T>& m) {
  return BasicModel<S>(cast_parameters<S>(m.p), m.q0);
}

extern template struct BasicModel<double>;

}  // namespace softpinch
