#include "softpinch/stable_step.hpp"

#include <cmath>
#include <limits>

#include "softpinch/simulator.hpp"

namespace softpinch {

double stability_boundary(Method method) {
  switch (method) {
    case Method::dopri5: return kDopri5StabilityBoundary;
    case Method::dop853: return 6.1;
    case Method::rk4: return 2.785;
    case Method::rodas4:
    case Method::ros34pw2:
    case Method::automatic: break;
  }
  return std::numeric_limits<double>::infinity();
}

double stable_step(const Model& m, Method method, const StateVector<double>& y) {
  const double boundary = stability_boundary(method);
  if (!std::isfinite(boundary)) return boundary;
  JacobianWorkspace ws;
  StateMatrix J;
  closed_loop_state_jacobian(m, y, ws, J);
  const double rho = spectral_radius(J);
  return rho > 0 ? boundary / rho : std::numeric_limits<double>::infinity();
}

double minimum_steps(const Model& m, const SimulationOptions& sim, const StateVector<double>& y0) {
  if (sim.method == Method::rk4) return std::ceil(sim.t_end / sim.dt_fixed);
  const double h = std::min(sim.control.h_max, stable_step(m, sim.method, y0));
  return std::ceil(sim.t_end / h);
}

}  // namespace softpinch
