// The member of the equilibrium family that a motion oscillates about, and what identifies
// a member (docs/spin_fate.md, "The member a motion oscillates about"; MODEL.md §12–13).
//
// The rest points form a four-dimensional family in the nine-dimensional configuration
// space; the admissible directions at a configuration X̄ span a five-dimensional plane
// X̄ ⊞ N(X̄) ξ, ξ ∈ R⁵, which meets the family transversally wherever the equilibrium is
// non-degenerate (its ten non-zero eigenvalues): 4 + 5 = 9. The member of X̄ is that
// intersection,
//   X* = X̄ ⊞ N(X̄) ξ*,   N(X*)ᵀ∇V(X*) = 0,
// found by Newton's method on ξ (5 equations, 5 unknowns) from ξ = 0 with the exact balance
// Jacobian of balance.hpp, J(X_k) N(X̄) (the chart's second-order term left out of the
// Jacobian only, so the iteration converges to the same root). For a motion, X̄ is the
// time average of the configuration over whole spin periods, taken in the chart about a
// point of the window (window_stats.hpp).
#pragma once

#include <complex>
#include <string>

#include "softpinch/analysis/stability.hpp"

namespace softpinch::analysis {

// What identifies a member, and where it sits. Four of these parametrise the family locally
// (dY, dZ, Zc and spin_angle: test_family_member checks that their gradients restricted to
// the family's tangent have rank four at the paper's X_d); the others are reported beside.
struct MemberCoordinates {
  double dY = 0, dZ = 0;        // Y1 − Y2, Z1 − Z2 [m]
  double Yc = 0, Zc = 0;        // (Y1 + Y2)/2, (Z1 + Z2)/2: the contacts' midpoint on the faces [m]
  double spin_angle = 0;        // φ = atan2(r_Yᵀe_z, r_Yᵀe_y), the object's turn about e_x [rad]
  Vec3<double> q = Vec3<double>::Zero();  // joint angles [rad]
  double potential = 0;         // V(X) [J]
};
MemberCoordinates member_coordinates(const Model& m, const Configuration<double>& X);

// The spin angle of a configuration (as MemberCoordinates::spin_angle).
double spin_angle_of(const Configuration<double>& X);

struct MemberOptions {
  int max_iterations = 30;
  double tolerance = 1e-13;   // stop once balance_residual (balance.hpp) is below this
  double max_step = 0.5;      // a Newton step longer than this (scaled: rad, m/0.01) is cut to it
};

struct FamilyMember {
  bool found = false;
  Configuration<double> X;          // X*
  Vec5<double> xi = Vec5<double>::Zero();  // ξ*: X* = X̄ ⊞ N(X̄) ξ*
  double balance_residual = 0;
  int iterations = 0;
  std::string message;              // why not found; empty when found
};

// The member of X_MEAN. Throws nothing; a non-physical or non-convergent search is
// found = false with a message.
FamilyMember member_of(const Model& m, const Configuration<double>& X_mean, const MemberOptions& opt = {});

// The spin mode at a member at the model's c_φ and at c_φ = 0.
struct MemberSpin {
  std::complex<double> eigenvalue = 0;       // λ_spin at the model's c_φ [1/s]
  std::complex<double> eigenvalue_undamped = 0;  // λ_spin at c_φ = 0 [1/s]
  double frequency_hz = 0;                   // Im λ_spin / 2π at the model's c_φ
  Verdict verdict = Verdict::marginal;       // at the model's c_φ
  bool found = false;                        // a spin mode was identified at both
};
MemberSpin member_spin(const Model& m, const Configuration<double>& X);

}  // namespace softpinch::analysis
