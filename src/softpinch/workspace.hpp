// Everything one evaluation of the closed loop writes. Built once, reused; no field is
// ever resized, so evaluating allocates nothing.
#pragma once

#include "softpinch/constraints.hpp"
#include "softpinch/controller.hpp"

namespace softpinch {

template <class S>
struct Workspace {
  // Position level (compute_positions).
  FingerKinematics<S> kin;
  ContactGeometry<S> geo;
  Mat49<S> A;             // rolling rows (4×9), rows (Y1, Z1, Y2, Z2)
  // Velocity level and dynamics (compute_forward_dynamics).
  Vec9<S> v;              // (q̇11, q̇20, q̇21, ẋ frame, ω body)
  ContactRates<S> rates;
  S f1, f2;               // normal forces f_i = k_i Δx_i² + c_Δi Δx_i Δẋ_i [N]
  ControllerOutput<S> ctrl;
  Vec9<S> mass;           // diagonal of the mass matrix blockdiag(H1, H2, M I3, H)
  Vec9<S> bias;           // b(X, v): Coriolis, centrifugal and gyroscopic terms
  Vec9<S> force;          // τ(X, v, u): gravity, normal forces, spin damping, controller
  Vec4<S> lambda;         // rolling multipliers (λ_Y1, λ_Z1, λ_Y2, λ_Z2) [N]
  Vec9<S> vdot;           // generalised acceleration
};

}  // namespace softpinch
