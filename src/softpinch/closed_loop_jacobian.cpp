// The exact state Jacobian of the closed loop (closed_loop.hpp), for the stiff stepper.
#include "softpinch/closed_loop.hpp"

namespace softpinch {

void closed_loop_state_jacobian(const Model& m, const StateVector<double>& y, Workspace<Dual<double>>& ws,
                                StateMatrix& J) {
  using D = Dual<double>;
  StateVector<D> yd, fd;
  for (int i = 0; i < kNy; ++i) yd[i] = D(y[i], 0.0);
  for (int j = 0; j < StateIndex::dissipated; ++j) {
    yd[j].der = 1;
    closed_loop_rhs(m, yd, ws, fd);
    for (int i = 0; i < kNy; ++i) J(i, j) = fd[i].der;
    yd[j].der = 0;
  }
  J.col(StateIndex::dissipated).setZero();
}

}  // namespace softpinch
