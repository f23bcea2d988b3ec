// Pseudo-arclength continuation of a family of equilibria in one parameter, with fold and
// Hopf detection and refinement. Generic: any problem satisfying ContinuationProblem.
//
// Setting. Points X of an n-dimensional manifold with local coordinates w (X ⊞ w =
// retract(X, w)), a parameter p, and m ≤ n balance equations F(X, p) = 0. At fixed p the
// equilibria form an (n − m)-dimensional family; the linearised dynamics has n − m zero
// eigenvalues on it.
//
// Scaled units. W = diag(scales()), σ = parameter scale (|p_start|, or 1 when p_start = 0).
// Around the previous point (X_k, p_k) the unknowns are y = (u, π) ∈ Rⁿ⁺¹ with
//   X = X_k ⊞ W u,   p = p_k + σ π,
// and J = [F_w W   σ F_p] (m × (n+1)) is exact: one Dual<double> pass through
// residual<Dual> per column, at the current iterate. Each row of J (and of F) is divided by
// its norm, which changes no solution and keeps the linear algebra well scaled.
//
// Phase conditions. The branch is the curve through the start whose tangent is orthogonal
// to the family everywhere (scaled metric); the family's tangent at a point Z is ker(F_w W)
// in Z's own chart, with the orthonormal basis T(Z) (n × (n − m)): the right singular vectors
// of F_w W beyond its m singular values. A step satisfies Tᵀu = 0, so (X, p) follows that
// curve rather than drifting along the family; ContinuationOptions::phase says where T is
// taken:
//   previous: T_k = T(X_k), the start of the step, where the curve's tangent is known: an
//     explicit Euler step. The discrete path leaves the curve along the family by O(ds) over
//     a branch, so with a family of more than one point (the pinch's is 4-dimensional) the
//     end point and the special points move with ds at first order.
//   midpoint (the default): T_mid = T at the predicted midpoint (X_k ⊞ W (s/2) t_u,
//     p_k + σ (s/2) t_π) of a solve at arclength s. Still orthogonal to the family's
//     tangent, but taken where the step is second-order accurate: the curve's chord is
//     parallel to its tangent at the chord's midpoint to O(s³), and the predicted midpoint
//     is within O(s²) of the curve's, so the curve satisfies the step's conditions to O(s³)
//     and the discrete path is second order (a midpoint rule). T_mid is fixed during the
//     solve, so Newton stays exact; each solve has its own: every trial step, every Brent
//     and bisection solve at its s, and a solve at fixed p, whose s is that of its own
//     solution (re-solved from there until s moves by ≤ newton_tolerance, one or two times).
//     Cost: one Jacobian more per solve. T_mid is taken in the midpoint's chart and applied
//     to u in X_k's; the two agree on the chord to O(s³) when X ⊞ (τ + h)w = (X ⊞ τw) ⊞ hw
//     (additive coordinates, a rotation composed with Exp as in chart.hpp): the pinch's
//     retraction is of that kind; another one gives first order back.
//   The trapezoid rule (the average of the family projectors at both ends) is second order
//   as well, but its basis depends on the unknown end through an SVD: Newton would need the
//   derivative of the kernel, or lose its quadratic convergence to a lagged basis. The
//   midpoint's is known before the solve.
//   Why midpoint is the default: on the pinch (k from 3e5 to 2e4, c_φ = 0) the Hopf point's
//   error falls from 1.1e-4 (previous) to 1.0e-6 (midpoint) at ds_max = 0.01, and midpoint
//   at ds_max = 0.05 beats previous at 0.005 with a sixth of the corrector solves; the
//   observed orders are 1 and 2 (reports/continuation.md).
//
// A problem with a family may name difference(base, X) (optional: w with base ⊞ w = X), which
// the path-error estimate needs ("Path error" below).
//
// A problem may instead name its own n − m phase conditions: phase_rows(X, p) (optional, an
// (n − m) × n matrix Φ in the chart's coordinates; empty for the default), and then the step
// satisfies Φ(X_k) W u = 0 (T_k an orthonormal basis of the columns of W Φᵀ).
//
// Branch tangent. t_k is the unit null vector of the n × (n+1) matrix [F_w W  σF_p; T_kᵀ 0]
// (its last right singular vector) with T_k = T(X_k) under either phase condition: the
// curve's own tangent at X_k (the predictor and the arclength row need it, not the chord's),
// oriented so that t_kᵀ t_{k−1} > 0, the first one so that its π component has the sign of
// p_stop − p_start.
//
// Step. Predictor y = ds t_k; corrector: Newton on
//   F(X_k ⊞ W u, p_k + σπ) = 0 (m),   Tᵀ u = 0 (n − m, T as above),   t_kᵀ y = ds (1),
// converged when ‖Δy‖∞ ≤ newton_tolerance and residual_norm ≤ residual_tolerance; a step
// whose updates stop contracting fails. Failed steps and steps whose tangent turns by more
// than max_tangent_angle are retried with ds/2 (below ds_min: corrector_failed or
// step_too_small); steps that converge in ≤ easy_newton iterations let ds grow by
// step_growth up to ds_max. The arclength of the branch adds up the ds of the steps.
//
// Ends. A step that passes p_stop is replaced by the point exactly at p = p_stop: the same
// Newton with the last row π = (p_stop − p_k)/σ, started on the chord (midpoint: that of the
// arclength it lands at, as above). After a fold, a branch that comes back to p_start ends
// exactly there the same way (returned_to_start, unless stop_at_start is off). A step that
// reaches a point where stop_reason is non-empty is bisected on its arclength, each trial a
// corrector solve, to refine_tolerance; the branch ends at the last admissible point with
// stopped_at_condition and the condition's name.
//
// Spectrum. spectrum(X, p) at every point: the n − m eigenvalues of smallest modulus are the
// family's zeros (checked: each ≤ zero_tolerance · max|λ|), the rest is the non-zero
// spectrum, sorted by descending real part; stable when all of it has Re < 0.
//
// Folds: t_k's π component changes sign between consecutive points. Refined by Brent's
// method on the arclength s ∈ (0, s_{k+1}) of the segment for the root of the π component of
// the null vector of [F_w W  σF_p; Tᵀ 0] at the corrector solve at s, T that solve's phase
// basis. It vanishes where F_w loses rank (for any T transversal to the family): the fold of
// the equilibria in p, whatever the phase condition. The reported eigenvalue is the non-zero
// eigenvalue of smallest modulus (real, ≈ 0).
// Hopf: the complex eigenvalues with Im > complex_tolerance · max|λ| of consecutive points are
// paired by nearest distance (greedy); a pair whose real part changes sign is a crossing.
// Refined by Brent on s for the root of Re λ(s), λ(s) the upper-half eigenvalue at the
// corrector solve nearest to the value interpolated from the evaluations around s.
// Brent stops when the bracket on s is below refine_tolerance (scaled arclength, so |Δp| ≤
// refine_tolerance · σ ≤ refine_tolerance · max(|p|, σ), and X to the same relative
// precision). Special points are kept in order of arclength; the branch continues past them.
//
// Path error. With a family (n > m) the branch is the solution of the phase conditions, an
// ODE through the family: the discrete path leaves the continuous curve by its local error at
// every step, and every later point and special point inherits it. Each accepted step from X_k
// of arclength s is compared with two steps of s/2 (the second from the solved midpoint, with
// its own tangent, phase basis and chart): with local error C s^q (q = 3 at the midpoint, 2 at
// the previous point) one step is off by C s^q and two halves by 2^(1−q) C s^q, so
//   e = (y_one − y_two) / (1 − 2^(1−q)),   y_two − y_one = problem.difference(X_one, X_two)
// scaled by W (and Δp / σ), with its component along the tangent at X_one taken out (that is a
// shift along the curve, not off it). Errors are accumulated with their sign,
//   E_{k+1} = DΦ_k E_k + e_k  (orthogonal to t_{k+1}),
// DΦ_k E_k the same step taken from X_k ⊖ f E_k (towards the continuous curve; f ≥ 1 keeps
// rounding small against the move), its end against X_{k+1}, over f: how the curve carries an
// offset from its start (on a drifting family it is not the identity). Cost per step: two
// corrector solves for the halves, one for the carried offset. BranchPoint::path_error is
// ‖E‖∞. With path_tolerance > 0 a step is accepted when ‖e_k‖∞ ≤ path_tolerance · s / (2L),
// L = max(1, |p_stop − p_start| / σ) the range in scaled units (half of the tolerance for
// what the path makes of earlier errors), so that ‖E‖ stays below path_tolerance over a
// branch of that length; the next step is s · 0.9 (tol / err)^(1/(q−1)),
// within [0.2 s, step_growth · s] and ds_max (a rejected one retries with that factor, at most
// 0.9). path_tolerance = 0: no estimate and no control (the error stays unknown). A problem
// with a family needs difference(base, X) (w with base ⊞ w = X) for the estimate; without a
// family there is no path error (E = 0: the corrector lands on the curve F = 0 itself).
//
// A special point's error. The continuous curve passes, to first order, through
// Z = X* ⊖ E(s*) (E interpolated in the segment: the carried E_k linearly in s, e_k as s^q), at
// p_Z = p* − σ E_π. Its special point is where g (the fold's t_π, the Hopf pair's Re λ) vanishes
// along it, so
//   Δp = (p_Z − p*) − (g(Z) − g(X*)) dp/dg,
// dp/dg across the segment (the final bracket is too narrow: there g differs by little more
// than rounding; fold: 0, p is stationary there). SpecialPoint::error =
// 2|Δp| + the bracket's width in p: twice the first-order estimate, for the terms it leaves out. g(Z) is taken at X* ⊖ f E with f = max(1, 1e-6 / ‖E‖∞), Δp
// divided by f, so that rounding in the spectrum stays small against the shift. refined: the
// bracket closed (located) and ‖E‖∞ ≤ path_tolerance at the point (always, without a family).
//
// continue_branch is noexcept: exceptions of the problem inside a corrector solve fail that
// solve; anywhere else they end the branch with BranchEnd::error and the message.
//
// This header holds the declarations; the engine's code is in continuation.hxx (included at
// the end) and continuation_special_points.hxx (folds, Hopf points, the end of a segment).
#pragma once

#include <algorithm>
#include <cmath>
#include <complex>
#include <concepts>
#include <cstddef>
#include <cstdio>
#include <exception>
#include <functional>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/QR>
#include <Eigen/SVD>

#include "softpinch/dual.hpp"
#include "softpinch/stop_request.hpp"

namespace softpinch::analysis {

// What continue_branch needs of a problem (see the header comment for the meaning).
template <class P>
concept ContinuationProblem =
    std::copyable<typename P::Point> && std::default_initializable<typename P::Point> &&
    requires(const P& problem, const typename P::Point& X, const Eigen::VectorXd& w, double p,
             const Eigen::Matrix<Dual<double>, Eigen::Dynamic, 1>& w_dual, const Dual<double>& p_dual) {
      { problem.dimension() } -> std::convertible_to<int>;
      { problem.equations() } -> std::convertible_to<int>;
      { problem.residual(X, w, p) } -> std::convertible_to<Eigen::VectorXd>;
      { problem.residual(X, w_dual, p_dual) } -> std::convertible_to<Eigen::Matrix<Dual<double>, Eigen::Dynamic, 1>>;
      { problem.retract(X, w) } -> std::convertible_to<typename P::Point>;
      { problem.scales() } -> std::convertible_to<Eigen::VectorXd>;
      { problem.spectrum(X, p) } -> std::convertible_to<Eigen::VectorXcd>;
      { problem.stop_reason(X, p) } -> std::convertible_to<std::string>;
      { problem.residual_norm(X, p) } -> std::convertible_to<double>;
    };

// Where the step's phase conditions take the family's tangent (header comment, "Phase conditions").
enum class PhaseCondition {
  previous,  // at the step's start X_k: the discrete path is first order in ds
  midpoint,  // at the predicted midpoint X_k ⊞ W (s/2) t_k: second order
};

struct ContinuationOptions {
  PhaseCondition phase = PhaseCondition::midpoint;
  double ds = 0.02;                  // first step, scaled arclength
  double ds_min = 1e-7;              // a step below this ends the branch
  double ds_max = 0.2;
  int max_steps = 2000;              // accepted steps (a first-order phase under path control needs ~1000 for a decade)
  double parameter_scale = 0;        // σ; 0: |p_start|, or 1 when p_start = 0
  int max_newton = 10;               // corrector iterations per solve
  double newton_tolerance = 1e-9;    // ‖Δ(u, π)‖∞, scaled
  double residual_tolerance = 1e-9;  // problem.residual_norm at a converged point
  double refine_tolerance = 1e-10;   // special points and condition boundaries: bracket on s (relative in p)
  double zero_tolerance = 1e-9;      // relative to max|λ|, for the family's zeros
  double complex_tolerance = 1e-6;   // Im λ > complex_tolerance · max|λ| counts as complex (Hopf)
  double max_tangent_angle = 0.5;    // [rad] between consecutive tangents; more rejects the step
  double step_growth = 1.5;
  int easy_newton = 3;               // a step converging in ≤ this many iterations lets ds grow
  int max_refine = 100;              // corrector solves per refinement (Brent) or bisection
  bool polish_start = true;          // Newton at p_start (phase-conditioned) on X0 first
  bool detect_folds = true;
  bool detect_hopf = true;
  bool stop_at_start = true;         // after a fold, end exactly at p_start when the branch returns there
  // Largest accumulated path error, scaled ‖E‖∞ (header "Path error"); 0: neither estimated nor controlled.
  double path_tolerance = 1e-6;
};

enum class SpecialPointType { fold, hopf };

template <class Point>
struct SpecialPoint {
  SpecialPointType type = SpecialPointType::fold;
  double p = 0;
  Point X{};
  double arclength = 0;                 // scaled, from the start of the branch
  std::complex<double> eigenvalue = 0;  // hopf: the crossing eigenvalue (Im > 0); fold: the real one ≈ 0
  double precision = 0;                 // |Δp| / max(|p|, σ) across the final bracket
  int iterations = 0;                   // corrector solves of the refinement
  bool located = false;                 // the bracket reached refine_tolerance (on the discrete path)
  bool refined = false;                 // located, on a path within path_tolerance (header "Path error")
  double error = std::numeric_limits<double>::quiet_NaN();       // estimated |p − p on the continuous curve|
  double path_error = std::numeric_limits<double>::quiet_NaN();  // ‖E‖∞ there, scaled
  double residual = 0;                  // problem.residual_norm(X, p)
  Eigen::VectorXcd eigenvalues;         // non-zero spectrum there, by descending real part
  int after_point = 0;                  // index in Branch::points of the point before it
};

template <class Point>
struct BranchPoint {
  Point X{};
  double p = 0;
  double arclength = 0;               // scaled, from the start of the branch
  Eigen::VectorXd tangent;            // (n+1) unit tangent (u, π) in this point's scaled chart
  double residual = 0;                // problem.residual_norm(X, p)
  Eigen::VectorXcd eigenvalues;       // non-zero spectrum, by descending real part
  Eigen::VectorXcd zero_eigenvalues;  // the n − m of smallest modulus: the family's zeros
  double zero_ratio = 0;              // max|zero| / max|λ|
  bool zeros_ok = false;              // every family zero ≤ zero_tolerance · max|λ|
  double spectral_abscissa = -std::numeric_limits<double>::infinity();  // max Re of the non-zero spectrum
  bool stable = false;                // all of the non-zero spectrum has Re < 0
  int newton_iterations = 0;          // corrector iterations that found this point
  double step = 0;                    // arclength from the previous point (0 at the start)
  // E: estimated (discrete − continuous) path, scaled (u, π) (n+1), orthogonal to the tangent;
  // empty where it is not estimated (header "Path error").
  Eigen::VectorXd path_error_vector;
  Eigen::VectorXd path_error_step;    // the part e of it that the step to this point made
  double path_error = std::numeric_limits<double>::quiet_NaN();  // ‖E‖∞
};

enum class BranchEnd {
  reached_end,           // ends exactly at p = p_stop
  max_steps,
  stopped_at_condition,  // end_detail: the name stop_reason gave
  corrector_failed,      // no convergence even at ds_min
  step_too_small,        // the tangent turned too fast even at ds_min
  returned_to_start,     // after a fold, ends exactly at p = p_start
  interrupted,           // on_point returned false, or a stop was requested (stop_request.hpp)
  invalid_input,         // sizes, scales, options, or a start point that is not an equilibrium
  error,                 // an exception outside a corrector solve (end_detail: its message)
};

std::string_view branch_end_name(BranchEnd e) noexcept;
std::string_view special_point_type_name(SpecialPointType t) noexcept;
std::string_view phase_condition_name(PhaseCondition c) noexcept;
// q of the local error C s^q of one step: 2 (previous), 3 (midpoint).
int local_error_order(PhaseCondition c) noexcept;
// E at arclength s of the segment from A to B (the engine's interpolation, header "Path
// error"); empty when either end has none.
template <class Point>
Eigen::VectorXd path_error_at(const BranchPoint<Point>& a, const BranchPoint<Point>& b, double s,
                              PhaseCondition c);
// The condition called NAME ("previous", "midpoint"); nullopt for any other name.
std::optional<PhaseCondition> parse_phase_condition(std::string_view name) noexcept;

template <class Point>
struct Branch {
  std::vector<BranchPoint<Point>> points;
  std::vector<SpecialPoint<Point>> special;  // in order of arclength
  BranchEnd end = BranchEnd::error;
  std::string end_detail;
  double parameter_scale = 0;  // σ used
  Eigen::VectorXd scales;      // W used
  int steps = 0;               // accepted steps
  int rejected_steps = 0;
  int corrector_solves = 0;    // all of them, refinements and bisections included
  double path_tolerance = 0;   // the tolerance kept (0: none)
  bool path_error_estimated = false;  // every point carries E
  double max_path_error = std::numeric_limits<double>::quiet_NaN();  // largest ‖E‖∞ over the points
};

// F(base ⊞ w, p) and its exact derivatives, one Dual<double> pass per column.
struct ChartDerivatives {
  bool valid = false;   // sizes right and every value finite
  std::string detail;   // why not
  Eigen::VectorXd F;    // (m)
  Eigen::MatrixXd F_w;  // (m × n)
  Eigen::VectorXd F_p;  // (m)
};

template <ContinuationProblem P>
ChartDerivatives chart_derivatives(const P& problem, const typename P::Point& base, const Eigen::VectorXd& w,
                                   double p) noexcept;

template <ContinuationProblem P>
Branch<typename P::Point> continue_branch(
    const P& problem, const typename P::Point& X0, double p_start, double p_stop, const ContinuationOptions& opt = {},
    const std::function<bool(const BranchPoint<typename P::Point>&)>& on_point = {}) noexcept;

}  // namespace softpinch::analysis

// The engine's code (Pinocchio's .hpp/.hxx split): declarations above, templates there.
#include "softpinch/analysis/continuation.hxx"
