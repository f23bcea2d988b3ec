// The exact state Jacobian of the closed loop (closed_loop.hpp), for the stiff stepper.
#include "softpinch/closed_loop.hpp"

namespace softpinch {

void closed_loop_state_jacobian(const Model& m, const StateVector<double>& y, JacobianWorkspace& ws, StateMatrix& J) {
  constexpr int kSeeded = StateIndex::dissipated;
  StateVector<JacobianScalar> yj, fj;
  for (int i = 0; i < kNy; ++i) yj[i] = JacobianScalar(y[i]);
  for (int j = 0; j < kSeeded; ++j) yj[j].der[static_cast<size_t>(j)] = 1;
  closed_loop_rhs(m, yj, ws, fj);
  for (int i = 0; i < kNy; ++i)
    for (int j = 0; j < kSeeded; ++j) J(i, j) = fj[i].der[static_cast<size_t>(j)];
  J.col(StateIndex::dissipated).setZero();
}

}  // namespace softpinch
