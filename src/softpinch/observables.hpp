// Every reported quantity of one state of the closed loop, for trajectories and summaries.
#pragma once

#include "softpinch/closed_loop.hpp"

namespace softpinch {

struct Observables {
  Vec3<double> q, qd;        // joint angles and rates
  Vec3<double> x, xd;        // object position and velocity, frame
  Vec4<double> quat;         // unit (w, x, y, z), body to frame
  Vec3<double> omega;        // body angular velocity
  double spin_rate;          // e_xᵀ ω_s, the frame spin rate [rad/s]
  double dx1, dx2;           // compressions
  double Y1, Y2, Z1, Z2;
  double f1, f2;             // normal forces
  Vec4<double> lambda;       // rolling multipliers (λ_Y1, λ_Z1, λ_Y2, λ_Z2)
  double M_hat, N_hat1, N_hat2, N_hat02;
  double kinetic, potential, energy;  // K, V, E = K + V
  double dissipation;        // D
  double paper_potential;    // ΔP + W of Eq. 54–55
  double constraint_residual;  // |A v|_∞ [m/s]
  double rim_angle1_deg, rim_angle2_deg;  // contact angles from the link axes
  double dissipated;         // ∫ D dt so far
};

// Fills ws as evaluate_state does.
Observables observe(const Model& m, const StateVector<double>& y, Workspace<double>& ws);

// Observables from a workspace already evaluated at y (no new evaluation).
Observables observe_evaluated(const Model& m, const StateVector<double>& y, const Workspace<double>& ws);

// Contact angle from the link axis, degrees, from cos θ.
double rim_angle_deg(double cos_theta);

}  // namespace softpinch
