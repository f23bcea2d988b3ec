// The closed loop as an ordinary differential equation on the reduced state
//
//   y = (q (3), x (3), quat (4), ν (5), ∫D dt (1)),  ν = (q̇11, q̇20, q̇21, r_Xᵀẋ, ω_X).
//
// The full velocity is always v = N(X) ν (constraints.hpp), so A v = 0 holds to rounding
// at every state the integrator visits, with no projection or stabilisation. The
// acceleration comes from the multiplier form of dynamics.hpp, whose Ȧv term makes v̇
// consistent with d/dt(A v) = 0; ν̇ takes its free components:
//   d/dt(r_Xᵀẋ) = r_Xᵀẍ + (ω_s × r_X)ᵀẋ,   d/dt ω_X = ω̇_X.
// The orientation is the unit quaternion quat/|quat|, so R stays exactly on SO(3).
#pragma once

#include "softpinch/dual.hpp"
#include "softpinch/dynamics.hpp"
#include "softpinch/energy.hpp"
#include "softpinch/jet.hpp"
#include "softpinch/rotation.hpp"

namespace softpinch {

inline constexpr int kNy = 16;
template <class S> using StateVector = Eigen::Matrix<S, kNy, 1>;

// Index of each block in the state vector.
struct StateIndex {
  static constexpr int q = 0, x = 3, quat = 6, nu = 10, dissipated = 15;
};

template <class S>
Configuration<S> configuration_of(const StateVector<S>& y) {
  return {y.template segment<3>(StateIndex::q), y.template segment<3>(StateIndex::x),
          y.template segment<4>(StateIndex::quat)};
}

// State from a configuration, a free velocity and the dissipated energy so far.
template <class S>
StateVector<S> make_state(const Configuration<S>& X, const Vec5<S>& nu, const S& dissipated = S(0)) {
  StateVector<S> y;
  y << X.q, X.x, X.quat, nu, dissipated;
  return y;
}

// Evaluates positions, v = N ν and the forward dynamics of y into ws.
template <class S, class T>
void evaluate_state(const BasicModel<T>& m, const StateVector<S>& y, Workspace<S>& ws) {
  const Configuration<S> X = configuration_of(y);
  compute_positions(m, X, ws);
  const Vec9<S> v = admissible_velocity(m.p, ws.kin, ws.geo, Vec5<S>(y.template segment<5>(StateIndex::nu)));
  compute_forward_dynamics(m, X, v, ws);
}

// ẏ = f(y).
template <class S, class T>
void closed_loop_rhs(const BasicModel<T>& m, const StateVector<S>& y, Workspace<S>& ws, StateVector<S>& ydot) {
  evaluate_state(m, y, ws);
  const Vec9<S>& v = ws.v;
  const Vec3<S> xd = v.template segment<3>(3);
  const Vec3<S> rX = ws.geo.R.col(0);
  ydot.template segment<3>(StateIndex::q) = v.template head<3>();
  ydot.template segment<3>(StateIndex::x) = xd;
  ydot.template segment<4>(StateIndex::quat) =
      quaternion_rate(Vec4<S>(y.template segment<4>(StateIndex::quat)), Vec3<S>(v.template tail<3>()));
  ydot.template segment<3>(StateIndex::nu) = ws.vdot.template head<3>();
  ydot[StateIndex::nu + 3] = rX.dot(ws.vdot.template segment<3>(3)) + ws.rates.omega_s.cross(rX).dot(xd);
  ydot[StateIndex::nu + 4] = ws.vdot[6];
  ydot[StateIndex::dissipated] = dissipation(m, ws);
}

// The closed loop in the form the steppers of integrator.hpp take: f(t, y) → ẏ, written
// through the caller's workspace (so it holds the last evaluation), and the projection of
// y back onto |quat| = 1 after each accepted step.
struct ClosedLoopOde {
  const Model* model;
  Workspace<double>* ws;
  void operator()(double, const StateVector<double>& y, StateVector<double>& ydot) const {
    closed_loop_rhs(*model, y, *ws, ydot);
  }
};

// ∂f/∂y of closed_loop_rhs at y, exact: one pass of Jet<15> (the value and the derivatives
// along the 15 components the right-hand side reads, jet.hpp), bit for bit the 15
// Dual<double> passes it replaces, through the caller's workspace. The last column (∫D dt)
// is zero, as nothing depends on it.
using StateMatrix = Eigen::Matrix<double, kNy, kNy>;
using JacobianScalar = Jet<StateIndex::dissipated>;
using JacobianWorkspace = Workspace<JacobianScalar>;
void closed_loop_state_jacobian(const Model& m, const StateVector<double>& y, JacobianWorkspace& ws, StateMatrix& J);

// The Jacobian in the form the Rosenbrock stepper takes (rodas4.hpp).
struct ClosedLoopJacobian {
  const Model* model;
  JacobianWorkspace* ws;
  void operator()(double, const StateVector<double>& y, StateMatrix& J) const {
    closed_loop_state_jacobian(*model, y, *ws, J);
  }
};

struct NormaliseQuaternion {
  void operator()(StateVector<double>& y) const { y.segment<4>(StateIndex::quat).normalize(); }
};

}  // namespace softpinch

namespace softpinch {
extern template void compute_positions<double>(const Model&, const Configuration<double>&, Workspace<double>&);
extern template void compute_forward_dynamics<double>(const Model&, const Configuration<double>&,
                                                      const Vec9<double>&, Workspace<double>&);
extern template void closed_loop_rhs<double>(const Model&, const StateVector<double>&, Workspace<double>&,
                                             StateVector<double>&);
}  // namespace softpinch
