#include "softpinch/observables.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace softpinch {

double rim_angle_deg(double cos_theta) {
  return std::acos(std::clamp(cos_theta, -1.0, 1.0)) * 180.0 / std::numbers::pi;
}

Observables observe_evaluated(const Model& m, const StateVector<double>& y, const Workspace<double>& ws) {
  Observables o;
  const Configuration<double> X = configuration_of(y);
  const ContactGeometry<double>& c = ws.geo;
  o.q = X.q;
  o.qd = ws.v.head<3>();
  o.x = X.x;
  o.xd = ws.v.segment<3>(3);
  o.quat = X.quat.normalized();
  o.omega = ws.v.tail<3>();
  o.spin_rate = ws.rates.omega_s[0];
  o.dx1 = c.dx1; o.dx2 = c.dx2;
  o.Y1 = c.Y1; o.Y2 = c.Y2; o.Z1 = c.Z1; o.Z2 = c.Z2;
  o.f1 = ws.f1; o.f2 = ws.f2;
  o.lambda = ws.lambda;
  o.M_hat = ws.ctrl.M_hat; o.N_hat1 = ws.ctrl.N_hat1; o.N_hat2 = ws.ctrl.N_hat2; o.N_hat02 = ws.ctrl.N_hat02;
  o.kinetic = kinetic_energy(ws.mass, ws.v);
  o.potential = potential_energy(m, X, ws);
  o.energy = o.kinetic + o.potential;
  o.dissipation = dissipation(m, ws);
  o.paper_potential = paper_potential(m, X, ws);
  o.constraint_residual = (ws.A * ws.v).cwiseAbs().maxCoeff();
  o.rim_angle1_deg = rim_angle_deg(c.cos_rim1);
  o.rim_angle2_deg = rim_angle_deg(c.cos_rim2);
  o.dissipated = y[StateIndex::dissipated];
  return o;
}

Observables observe(const Model& m, const StateVector<double>& y, Workspace<double>& ws) {
  evaluate_state(m, y, ws);
  return observe_evaluated(m, y, ws);
}

}  // namespace softpinch
