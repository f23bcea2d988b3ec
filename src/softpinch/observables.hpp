// Every reported quantity of one state of the closed loop, for trajectories and summaries.
#pragma once

#include "softpinch/closed_loop.hpp"

namespace softpinch {

struct Observables {
  Vec3<double> q = Vec3<double>::Zero(), qd = Vec3<double>::Zero();  // joint angles and rates
  Vec3<double> x = Vec3<double>::Zero(), xd = Vec3<double>::Zero();  // object position and velocity, frame
  Vec4<double> quat = Vec4<double>::UnitX();  // unit (w, x, y, z), body to frame
  Vec3<double> omega = Vec3<double>::Zero();  // body angular velocity
  double spin_rate = 0;      // e_xᵀ ω_s, the frame spin rate [rad/s]
  double dx1 = 0, dx2 = 0;   // compressions
  double Y1 = 0, Y2 = 0, Z1 = 0, Z2 = 0;
  double f1 = 0, f2 = 0;     // normal forces
  Vec4<double> lambda = Vec4<double>::Zero();  // rolling multipliers (λ_Y1, λ_Z1, λ_Y2, λ_Z2)
  double M_hat = 0, N_hat1 = 0, N_hat2 = 0, N_hat02 = 0;
  double kinetic = 0, potential = 0, energy = 0;  // K, V, E = K + V
  double dissipation = 0;    // D
  double paper_potential = 0;  // ΔP + W of Eq. 54–55
  double constraint_residual = 0;  // |A v|_∞ [m/s]
  double rim_angle1_deg = 0, rim_angle2_deg = 0;  // contact angles from the link axes
  double dissipated = 0;     // ∫ D dt so far
};

// Fills ws as evaluate_state does.
Observables observe(const Model& m, const StateVector<double>& y, Workspace<double>& ws);

// Observables from a workspace already evaluated at y (no new evaluation).
Observables observe_evaluated(const Model& m, const StateVector<double>& y, const Workspace<double>& ws);

// Contact angle from the link axis, degrees, from cos θ.
double rim_angle_deg(double cos_theta);

}  // namespace softpinch
