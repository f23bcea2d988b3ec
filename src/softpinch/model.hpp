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

struct Model {
  // Validates p (throws InvalidValue). q0 = (q11, q20, q21) at t = 0.
  explicit Model(const Parameters& p, const Vec3<double>& q0 = Vec3<double>::Zero());

  Parameters p;
  Vec3<double> q0 = Vec3<double>::Zero();  // joint angles at t = 0 (the estimators' reference) [rad]
  double H1 = 0;          // inertia of finger 1 about its joint, I_YY11 + m11 (l11/2)²
  double Ip = 0;          // I_YY21 + m21 (l21/2)²
  double fd_over_r = 0;   // f_d/(r1 + r2)
  double y0_sum0 = 0;     // y01(0) + y02(0) [m]
  DesiredCompression dxd; // Δx_di of §11
};

}  // namespace softpinch
