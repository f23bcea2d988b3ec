// The Hopf point of the spin mode in the spin viscosity c_φ, at an equilibrium and along a
// branch of equilibria (docs/stability.md, "The Hopf point in c_φ"; MODEL.md §7, §13).
//
// V contains no c_φ (MODEL.md §12), so an equilibrium X stays an equilibrium for every c_φ,
// and the spin torque −c_φ (e_xᵀω_s) e_x enters the closed loop linearly: the Jacobian of
// stability.hpp is affine in c_φ,
//   J(c) = J0 + c J1,   J0 = J(0),   J1 = (J(c_ref) − J0) / c_ref,
// both exact (dual numbers) and the difference exact up to rounding. The spin mode λ(c) (the
// non-zero eigenvalue with the largest kinetic-energy share in ω_X, Im λ > 0, as
// analyse_stability picks it) is a simple eigenvalue with
//   dλ/dc = (uᵀ J1 v) / (uᵀ v),   J v = λ v,   Jᵀ u = λ u
// (u the left eigenvector, conjugated). c_φ* solves Re λ(c) = 0: Newton with that exact
// derivative, safeguarded by a bracket [a, b] with Re λ(a) > 0 > Re λ(b) (bisection when a
// Newton step leaves it), to |Δc| ≤ relative_tolerance · c. The eigenvalue problems of the
// pencil are solved in long double, so that the root is that of the pencil J0 + c J1 to well
// below 1e-10; how far rounding in J0 itself moves it is estimated as rounding_floor.
//
// A curve c_φ*(k) along a branch of equilibria in a parameter k (the tips' stiffness) is the
// point-wise located c_φ*; where c_φ*(k) reaches 0, Re λ_spin(k, c_φ = 0) changes sign
// between two branch points: that stiffness is the Hopf point of the branch at c_φ = 0.
//
// No function here does I/O or lets an exception escape; results carry a status.
#pragma once

#include <complex>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "softpinch/analysis/stability.hpp"

namespace softpinch::analysis {

enum class HopfStatus {
  located,                      // Re λ_spin(c*) = 0 with c* > 0
  spin_stable_without_damping,  // Re λ_spin(0) ≤ 0: no crossing for c ≥ 0 (re_at_zero says how stable)
  no_crossing_found,            // Re λ_spin > 0 on all of [0, c_max]
  failed,                       // no spin mode, a non-finite Jacobian, a real eigenvalue at the
                                // crossing, no convergence (message)
};
std::string_view hopf_status_name(HopfStatus s);

struct HopfOptions {
  double relative_tolerance = 1e-10;  // stop once |Δc| ≤ this · c
  int max_iterations = 60;            // Newton or bisection steps after the bracket is found
  double c_max = 1.0;                 // largest c_φ searched [N m s]
  double reference_c = 1e-3;          // c_ref of J1 = (J(c_ref) − J(0)) / c_ref [N m s]
  double zero_tolerance = 1e-9;       // |λ| ≤ this · max |λ| is a zero eigenvalue (as analyse_stability)
};

struct DampingHopf {
  HopfStatus status = HopfStatus::failed;
  double c_star = std::numeric_limits<double>::quiet_NaN();  // c_φ* [N m s]
  std::complex<double> eigenvalue = 0;    // λ_spin(c*) (Im > 0) [1/s]
  double frequency_hz = std::numeric_limits<double>::quiet_NaN();  // Im λ_spin(c*) / 2π
  double re_derivative = std::numeric_limits<double>::quiet_NaN(); // d Re λ_spin/dc at c* [1/(s N m s)]
  double re_at_zero = std::numeric_limits<double>::quiet_NaN();    // Re λ_spin(0) [1/s]
  double im_at_zero = std::numeric_limits<double>::quiet_NaN();    // Im λ_spin(0) [1/s]
  double spin_share = 0;              // the mode's kinetic-energy share in ω_X at c*
  double relative_precision = std::numeric_limits<double>::quiet_NaN();  // last |Δc| / c*
  // Estimated relative change of c* from rounding in J (entry-wise relative errors ε move λ
  // by at most ε |u|ᵀ|J||v| / |uᵀv|; divided by |c* d Re λ/dc|): below it, c* is a root of
  // the computed pencil only.
  double rounding_floor = std::numeric_limits<double>::quiet_NaN();
  double bracket_low = 0, bracket_high = 0;  // the final bracket [N m s]
  // max |J(c_model) − (J0 + c_model J1)| / max |J(c_model)|, c_model the model's own c_φ
  // (with c_model = c_ref: at 10 c_ref): the affine form checked at a third value.
  double affinity_error = std::numeric_limits<double>::quiet_NaN();
  int iterations = 0;                 // eigenvalue problems solved after the one at c = 0
  std::string message;                // one line: how it ended
  // Estimated |c* − the root at the exact equilibrium| [N m s] (locate_damping_hopf_with_error):
  // c* max(relative_precision, rounding_floor), plus how far c* moves when X is polished again
  // (the equilibrium's own error carried to c*); NaN unless located.
  double c_star_error = std::numeric_limits<double>::quiet_NaN();
};

// c_φ* at the equilibrium X of m (m.p.c_phi is not used but for the affinity check).
DampingHopf locate_damping_hopf(const Model& m, const Configuration<double>& X, const HopfOptions& opt = {}) noexcept;

// locate_damping_hopf, with c_star_error: located again at X polished once more
// (polish_equilibrium), the move added to the root's own precision.
DampingHopf locate_damping_hopf_with_error(const Model& m, const Configuration<double>& X,
                                           const HopfOptions& opt = {}) noexcept;

// ---- Along a branch of equilibria ----------------------------------------------------------

// The estimate of a branch point on the converged path: the point moved by `factor` times its
// estimated path error towards it (factor ≥ 1 keeps rounding small against the move; the
// effect is divided by it), the model at its parameter.
struct CurveShift {
  double parameter = 0;
  Model model{Parameters{}};
  Configuration<double> X;
  double factor = 1;
  bool within_tolerance = false;  // the branch's path error there is within its tolerance
};

// One point of a branch: the branch parameter's value, the model there, its equilibrium, and
// where a branch estimates its path error, the point's estimate on the converged path.
struct CurveInput {
  double parameter = 0;
  Model model{Parameters{}};
  Configuration<double> X;
  std::optional<CurveShift> converged;
};

struct HopfCurvePoint {
  double parameter = 0;
  DampingHopf hopf;
};

// locate_damping_hopf at every point, in the order given.
std::vector<HopfCurvePoint> damping_hopf_curve(const std::vector<CurveInput>& points,
                                               const HopfOptions& opt = {}) noexcept;

// The branch point at a parameter value between two given ones (the continuation's own
// step), or nothing when it cannot be had. Lets hopf_curve_zeros refine a zero.
using BranchPointAt = std::function<std::optional<CurveInput>(double parameter)>;

// Where c_φ*(k) reaches 0: Re λ_spin(k, 0) changes sign between neighbouring points.
struct HopfCurveZero {
  double low = 0, high = 0;     // the bracketing parameter values (the last bracket when refined)
  double parameter = std::numeric_limits<double>::quiet_NaN();  // the root (refined) or the secant estimate
  bool located = false;         // parameter is a root on the discrete branch to |Δk| ≤ tolerance · k
  bool refined = false;         // located, on a branch whose path error there is within its tolerance
  // Estimated |parameter − the converged path's zero|: the bracket plus the branch's path error
  // carried to k, (k_Z − k) − (Re λ(Z) − Re λ(k)) dk/dRe λ with Z the point's CurveShift; NaN
  // without one.
  double error = std::numeric_limits<double>::quiet_NaN();
  int iterations = 0;           // branch points asked of point_at
  double re_low = 0, re_high = 0;  // Re λ_spin(k, 0) at low and high [1/s]
  std::string message;
};

// Every sign change of re_at_zero between neighbours of CURVE (skipping failed points). With
// POINT_AT, each is refined by Brent's method (inverse quadratic interpolation, the secant or
// bisection, always inside the bracket) on Re λ_spin(k, 0) until the bracket is at most
// tolerance · |k|; without it (or when point_at gives nothing) the secant estimate between
// the two points is reported with refined = false. The error is taken from the CurveShift of
// the branch point at the root (point_at's, or the bracket's end).
std::vector<HopfCurveZero> hopf_curve_zeros(const std::vector<HopfCurvePoint>& curve, const BranchPointAt& point_at = {},
                                            double tolerance = 1e-10, int max_iterations = 60,
                                            const HopfOptions& opt = {}) noexcept;

// ---- Pieces exposed for the tests -----------------------------------------------------------

// The spin mode of J0 + c J1 (in long double), with dλ/dc. found = false when there is none.
struct SpinOfPencil {
  bool found = false;
  std::complex<double> eigenvalue = 0;
  std::complex<double> derivative = 0;  // dλ/dc = uᵀ J1 v / uᵀ v
  double share = 0;
  double condition = 0;                 // |u| |v| / |uᵀ v|
  double matrix_norm = 0;               // |J0 + c J1|_F
  double entrywise_sensitivity = 0;     // |u|ᵀ |J0 + c J1| |v| / |uᵀ v| [1/s]
};
SpinOfPencil spin_of_pencil(const Model& m, const Configuration<double>& X, const Matrix14& J0,
                            const Matrix14& J1, double c, double zero_tolerance = 1e-9) noexcept;

// J0 and J1 of the affine form (throws InvalidValue only for a model that could not be built).
struct DampingPencil {
  Matrix14 J0 = Matrix14::Zero(), J1 = Matrix14::Zero();
};
DampingPencil damping_pencil(const Model& m, const Configuration<double>& X, double reference_c = 1e-3);

// m with c_φ = c (same q0); throws InvalidValue for c < 0.
Model with_spin_damping(const Model& m, double c);

}  // namespace softpinch::analysis
