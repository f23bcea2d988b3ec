// The closed loop in the chart around a configuration X (stability.hpp): z = (δ, ν) ∈ R¹⁴,
//   ż = F(z) = (q̇, ẋ, J_r⁻¹(δθ) ω, ν̇),   X ⊞ δ the configuration, v = N ν its velocity,
// templated on the scalar so that duals give its derivatives exactly.
#pragma once

#include "softpinch/analysis/chart.hpp"
#include "softpinch/analysis/stability.hpp"

namespace softpinch::analysis {

template <class S>
Eigen::Matrix<S, kNz, 1> chart_field(const Model& m, const Configuration<double>& X,
                                     const Eigen::Matrix<S, kNz, 1>& z) {
  const Vec9<S> delta = z.template head<9>();
  const Configuration<S> Xz = retract(X, delta);
  const StateVector<S> y = make_state(Xz, Vec5<S>(z.template tail<5>()), S(0));
  Workspace<S> ws;
  StateVector<S> ydot;
  closed_loop_rhs(m, y, ws, ydot);
  const Vec3<S> th = delta.template tail<3>();
  const Vec3<S> w = ws.v.template tail<3>();
  // J_r⁻¹(θ) = I + ½[θ]× + (1/12 + θ²/720 + …)[θ]×²: the terms kept make F exact to fourth
  // order in z at z = 0 (the first left out is O(|θ|⁴ |ω|)), so its Jacobian and its second
  // and third derivatives there are those of the true field.
  const Vec3<S> thdot = w + 0.5 * th.cross(w) + (1.0 / 12.0) * th.cross(th.cross(w));
  Eigen::Matrix<S, kNz, 1> f;
  f << ws.v.template head<6>(), thdot, ydot.template segment<5>(StateIndex::nu);
  return f;
}

}  // namespace softpinch::analysis
