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
// continue_branch is noexcept: exceptions of the problem inside a corrector solve fail that
// solve; anywhere else they end the branch with BranchEnd::error and the message.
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
  int max_steps = 200;               // accepted steps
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
  bool refined = false;                 // the bracket reached refine_tolerance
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
};

enum class BranchEnd {
  reached_end,           // ends exactly at p = p_stop
  max_steps,
  stopped_at_condition,  // end_detail: the name stop_reason gave
  corrector_failed,      // no convergence even at ds_min
  step_too_small,        // the tangent turned too fast even at ds_min
  returned_to_start,     // after a fold, ends exactly at p = p_start
  interrupted,           // on_point returned false
  invalid_input,         // sizes, scales, options, or a start point that is not an equilibrium
  error,                 // an exception outside a corrector solve (end_detail: its message)
};

std::string_view branch_end_name(BranchEnd e) noexcept;
std::string_view special_point_type_name(SpecialPointType t) noexcept;
std::string_view phase_condition_name(PhaseCondition c) noexcept;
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

// ---------------------------------------------------------------------------------------
// Implementation.

inline std::string_view branch_end_name(BranchEnd e) noexcept {
  switch (e) {
    case BranchEnd::reached_end: return "reached_end";
    case BranchEnd::max_steps: return "max_steps";
    case BranchEnd::stopped_at_condition: return "stopped_at_condition";
    case BranchEnd::corrector_failed: return "corrector_failed";
    case BranchEnd::step_too_small: return "step_too_small";
    case BranchEnd::returned_to_start: return "returned_to_start";
    case BranchEnd::interrupted: return "interrupted";
    case BranchEnd::invalid_input: return "invalid_input";
    case BranchEnd::error: return "error";
  }
  return "unknown";
}

inline std::string_view special_point_type_name(SpecialPointType t) noexcept {
  return t == SpecialPointType::fold ? "fold" : "hopf";
}

inline std::string_view phase_condition_name(PhaseCondition c) noexcept {
  return c == PhaseCondition::previous ? "previous" : "midpoint";
}

inline std::optional<PhaseCondition> parse_phase_condition(std::string_view name) noexcept {
  if (name == "previous") return PhaseCondition::previous;
  if (name == "midpoint") return PhaseCondition::midpoint;
  return std::nullopt;
}

template <ContinuationProblem P>
ChartDerivatives chart_derivatives(const P& problem, const typename P::Point& base, const Eigen::VectorXd& w,
                                   double p) noexcept {
  using D = Dual<double>;
  ChartDerivatives out;
  try {
    const int n = problem.dimension();
    const int m = problem.equations();
    if (w.size() != n) {
      out.detail = "chart coordinates have size " + std::to_string(w.size()) + ", not " + std::to_string(n);
      return out;
    }
    out.F.resize(m);
    out.F_w.resize(m, n);
    out.F_p.resize(m);
    Eigen::Matrix<D, Eigen::Dynamic, 1> w_dual(n);
    for (int i = 0; i < n; ++i) w_dual[i] = D(w[i], 0.0);
    for (int j = 0; j <= n; ++j) {
      if (j < n) w_dual[j].der = 1;
      const D p_dual(p, j == n ? 1.0 : 0.0);
      const Eigen::Matrix<D, Eigen::Dynamic, 1> r = problem.residual(base, w_dual, p_dual);
      if (j < n) w_dual[j].der = 0;
      if (r.size() != m) {
        out.detail = "residual has size " + std::to_string(r.size()) + ", not " + std::to_string(m);
        return out;
      }
      for (int i = 0; i < m; ++i) {
        if (j == 0) out.F[i] = r[i].val;
        (j < n ? out.F_w(i, j) : out.F_p[i]) = r[i].der;
      }
    }
    if (!out.F.allFinite() || !out.F_w.allFinite() || !out.F_p.allFinite()) {
      out.detail = "residual or its derivatives not finite";
      return out;
    }
    out.valid = true;
  } catch (const std::exception& e) {
    out.detail = std::string("residual threw: ") + e.what();
  } catch (...) {
    out.detail = "residual threw";
  }
  return out;
}

namespace detail {

// A number in a diagnostic message, 6 significant digits.
inline std::string number_text(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

// Brent's root finder on samples that carry their abscissa s and value g; a and b bracket.
template <class Sample>
struct BrentOutcome {
  bool converged = false;
  Sample best;   // the estimate
  Sample other;  // the far end of the final bracket
};

template <class Sample, class Eval>
std::optional<BrentOutcome<Sample>> brent_root(Sample a, Sample b, double tol, int max_evaluations, Eval&& eval) {
  constexpr double eps = std::numeric_limits<double>::epsilon();
  Sample c = b;
  double d = b.s - a.s, e = d;
  for (int k = 0;; ++k) {
    if ((b.g > 0 && c.g > 0) || (b.g < 0 && c.g < 0)) {
      c = a;
      d = e = b.s - a.s;
    }
    if (std::abs(c.g) < std::abs(b.g)) {
      a = b;
      b = c;
      c = a;
    }
    const double tol1 = 2 * eps * std::abs(b.s) + 0.5 * tol;
    const double xm = 0.5 * (c.s - b.s);
    if (b.g == 0) return BrentOutcome<Sample>{true, b, b};  // an exact root: the bracket is one point
    if (std::abs(xm) <= tol1) return BrentOutcome<Sample>{true, b, c};
    if (k >= max_evaluations) return BrentOutcome<Sample>{false, b, c};
    if (std::abs(e) >= tol1 && std::abs(a.g) > std::abs(b.g)) {
      // Inverse quadratic interpolation, or the secant when only two points differ.
      const double s = b.g / a.g;
      double p, q;
      if (a.s == c.s) {
        p = 2 * xm * s;
        q = 1 - s;
      } else {
        const double qa = a.g / c.g, r = b.g / c.g;
        p = s * (2 * xm * qa * (qa - r) - (b.s - a.s) * (r - 1));
        q = (qa - 1) * (r - 1) * (s - 1);
      }
      if (p > 0) q = -q;
      else p = -p;
      if (2 * p < std::min(3 * xm * q - std::abs(tol1 * q), std::abs(e * q))) {
        e = d;
        d = p / q;
      } else {
        d = xm;
        e = d;
      }
    } else {
      d = xm;
      e = d;
    }
    a = b;
    const double s_next = b.s + (std::abs(d) > tol1 ? d : std::copysign(tol1, xm));
    std::optional<Sample> next = eval(s_next);
    if (!next) return std::nullopt;
    b = std::move(*next);
  }
}

// The family's zeros and the rest of a spectrum.
struct SpectrumSplit {
  Eigen::VectorXcd zeros;    // the `family` of smallest modulus
  Eigen::VectorXcd nonzero;  // the rest, by descending real part (then imaginary part)
  double max_modulus = 0;
  double zero_ratio = 0;
  bool zeros_ok = false;
};

inline SpectrumSplit split_spectrum(const Eigen::VectorXcd& all, int family, double zero_tolerance) {
  SpectrumSplit out;
  const int N = static_cast<int>(all.size());
  std::vector<int> idx(N);
  for (int i = 0; i < N; ++i) idx[i] = i;
  std::stable_sort(idx.begin(), idx.end(), [&](int a, int b) { return std::abs(all[a]) < std::abs(all[b]); });
  const int zeros = std::min(family, N);
  out.zeros.resize(zeros);
  out.nonzero.resize(N - zeros);
  for (int i = 0; i < zeros; ++i) out.zeros[i] = all[idx[i]];
  for (int i = zeros; i < N; ++i) out.nonzero[i - zeros] = all[idx[i]];
  std::sort(out.nonzero.begin(), out.nonzero.end(), [](const std::complex<double>& a, const std::complex<double>& b) {
    return a.real() != b.real() ? a.real() > b.real() : a.imag() > b.imag();
  });
  for (int i = 0; i < N; ++i) out.max_modulus = std::max(out.max_modulus, std::abs(all[i]));
  double largest_zero = 0;
  for (int i = 0; i < zeros; ++i) largest_zero = std::max(largest_zero, std::abs(out.zeros[i]));
  out.zero_ratio = out.max_modulus > 0 ? largest_zero / out.max_modulus : 0;
  out.zeros_ok = N >= family && all.allFinite() && largest_zero <= zero_tolerance * out.max_modulus;
  return out;
}

template <ContinuationProblem P>
class ContinuationEngine {
 public:
  using Point = typename P::Point;
  using OnPoint = std::function<bool(const BranchPoint<Point>&)>;

  ContinuationEngine(const P& problem, const ContinuationOptions& opt) : problem_(problem), opt_(opt) {}

  void run(const Point& X0, double p_start, double p_stop, const OnPoint& on_point, Branch<Point>& out);

 private:
  // An accepted point with what its chart needs.
  struct Node {
    BranchPoint<Point> point;
    Eigen::MatrixXd T;  // (n × (n − m)) family basis at X, scaled, orthonormal
  };
  // What the last row of the corrector fixes: the arclength s, or the parameter p.
  struct Target {
    bool fixed_p = false;
    double s = 0;
    double p = 0;
  };
  struct Solve {
    bool ok = false;
    Eigen::VectorXd y;  // (n+1) (u, π) in the chart of the node
    Point X{};
    double p = 0;
    int iterations = 0;
    Eigen::MatrixXd T;  // the phase conditions' basis it was solved with
    std::string detail;
  };
  // A corrector solve at arclength s of a segment, with the value whose root is sought.
  struct Sample {
    double s = 0;
    double g = 0;
    Solve solve;
    std::complex<double> lambda = 0;  // hopf: the tracked eigenvalue
  };
  // Row-normalised scaled Jacobian at one evaluation.
  struct Scaled {
    Eigen::VectorXd F;  // (m)
    Eigen::MatrixXd J;  // (m × (n+1))
  };
  struct Found {
    double s = 0;        // arclength in the segment
    Eigen::VectorXd y;   // the solve in the segment's chart
    SpecialPoint<Point> point;
  };
  enum class SegmentOutcome { go_on, retry, ended };

  std::optional<Scaled> scaled_jacobian(const Point& base, const Eigen::VectorXd& y, double p, std::string* why) const;
  Eigen::MatrixXd family_basis(const Point& X, double p, const Eigen::MatrixXd& J) const;
  Eigen::VectorXd branch_tangent(const Eigen::MatrixXd& J, const Eigen::MatrixXd& T, const Eigen::VectorXd* previous) const;
  Solve solve(const Node& k, const Target& target, const Eigen::VectorXd& y0);
  Solve newton(const Node& k, const Eigen::MatrixXd& T, const Target& target, Eigen::VectorXd y) const;
  std::optional<Eigen::MatrixXd> phase_basis(const Node& k, double s, std::string* why) const;
  Node evaluate(const Point& X, double p, const Eigen::VectorXd* previous, int iterations, double step) const;
  void add_spectrum(Node& node) const;
  Point point_at(const Node& k, const Eigen::VectorXd& y) const;
  double p_at(const Node& k, const Eigen::VectorXd& y) const { return k.point.p + sigma_ * y[n_]; }
  std::optional<Eigen::VectorXd> tangent_along(const Node& k, const Solve& s) const;
  std::vector<std::complex<double>> upper_half(const Eigen::VectorXcd& nonzero, double max_modulus) const;
  std::vector<std::complex<double>> upper_half(const BranchPoint<Point>& bp) const;
  std::optional<Found> refine_fold(const Node& k, const Solve& end_solve, double s_end);
  std::vector<Found> refine_hopfs(const Node& k, const Node& e, const Solve& end_solve, double s_end);
  SegmentOutcome finish_segment(Node& k, const Solve& end_solve, Node e, double s_end,
                                std::optional<BranchEnd> pending, const std::string& pending_detail,
                                const OnPoint& on_point, Branch<Point>& out);

  const P& problem_;
  ContinuationOptions opt_;
  int n_ = 0, m_ = 0;
  Eigen::VectorXd W_;
  double sigma_ = 1;
  double p_start_ = 0, p_stop_ = 0;
  double dir_ = 0;      // sign of p_stop − p_start
  double length_ = 0;   // |p_stop − p_start|
  int solves_ = 0;
  int folds_passed_ = 0;
};

template <ContinuationProblem P>
auto ContinuationEngine<P>::scaled_jacobian(const Point& base, const Eigen::VectorXd& y, double p,
                                            std::string* why) const -> std::optional<Scaled> {
  const ChartDerivatives d = chart_derivatives(problem_, base, Eigen::VectorXd(W_.cwiseProduct(y.head(n_))), p);
  if (!d.valid) {
    if (why) *why = d.detail;
    return std::nullopt;
  }
  Scaled s;
  s.J.resize(m_, n_ + 1);
  s.J.leftCols(n_) = d.F_w * W_.asDiagonal();
  s.J.col(n_) = sigma_ * d.F_p;
  s.F = d.F;
  for (int i = 0; i < m_; ++i) {
    const double r = s.J.row(i).norm();
    if (r > 0) {
      s.J.row(i) /= r;
      s.F[i] /= r;
    }
  }
  return s;
}

template <ContinuationProblem P>
Eigen::MatrixXd ContinuationEngine<P>::family_basis(const Point& X, double p, const Eigen::MatrixXd& J) const {
  const int family = n_ - m_;
  if (family == 0) return Eigen::MatrixXd(n_, 0);
  // A problem may name its own phase conditions Φ(X) w = 0 (n − m rows in the chart's
  // coordinates): in scaled units Φ W u = 0, i.e. Tᵀu = 0 with T an orthonormal basis of the
  // columns of W Φᵀ. An empty Φ means the default, the family's normal.
  if constexpr (requires { { problem_.phase_rows(X, p) } -> std::convertible_to<Eigen::MatrixXd>; }) {
    const Eigen::MatrixXd phi = problem_.phase_rows(X, p);
    if (phi.rows() == family && phi.cols() == n_) {
      const Eigen::MatrixXd B = W_.asDiagonal() * phi.transpose();
      const Eigen::HouseholderQR<Eigen::MatrixXd> qr(B);
      return qr.householderQ() * Eigen::MatrixXd::Identity(n_, family);
    }
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J.leftCols(n_), Eigen::ComputeFullV);
  return svd.matrixV().rightCols(family);
}

template <ContinuationProblem P>
Eigen::VectorXd ContinuationEngine<P>::branch_tangent(const Eigen::MatrixXd& J, const Eigen::MatrixXd& T,
                                                      const Eigen::VectorXd* previous) const {
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n_, n_ + 1);
  A.topRows(m_) = J;
  A.bottomLeftCorner(n_ - m_, n_) = T.transpose();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
  Eigen::VectorXd t = svd.matrixV().col(n_);
  t.normalize();
  if (previous ? t.dot(*previous) < 0 : t[n_] * dir_ < 0) t = -t;
  return t;
}

template <ContinuationProblem P>
auto ContinuationEngine<P>::point_at(const Node& k, const Eigen::VectorXd& y) const -> Point {
  return problem_.retract(k.point.X, Eigen::VectorXd(W_.cwiseProduct(y.head(n_))));
}

template <ContinuationProblem P>
auto ContinuationEngine<P>::phase_basis(const Node& k, double s, std::string* why) const
    -> std::optional<Eigen::MatrixXd> {
  if (opt_.phase == PhaseCondition::previous || s == 0) return k.T;
  // The family's tangent at the predicted midpoint, in that point's own chart.
  const Eigen::VectorXd half = 0.5 * s * k.point.tangent;
  const Point mid = point_at(k, half);
  const double p_mid = p_at(k, half);
  const std::optional<Scaled> sc = scaled_jacobian(mid, Eigen::VectorXd::Zero(n_ + 1), p_mid, why);
  if (!sc) return std::nullopt;
  return family_basis(mid, p_mid, sc->J);
}

template <ContinuationProblem P>
auto ContinuationEngine<P>::solve(const Node& k, const Target& target, const Eigen::VectorXd& y0) -> Solve {
  ++solves_;
  Solve out;
  try {
    if (!target.fixed_p) {
      const std::optional<Eigen::MatrixXd> T = phase_basis(k, target.s, &out.detail);
      if (!T) return out;
      return newton(k, *T, target, y0);
    }
    // p fixed: the point of the segment's curve at that p, whose arclength s the midpoint
    // needs; s from the start y0, then from each solution until it no longer moves.
    double s = k.point.tangent.dot(y0);
    Eigen::VectorXd y = y0;
    int iterations = 0;
    for (int round = 0; round < opt_.max_newton; ++round) {
      const std::optional<Eigen::MatrixXd> T = phase_basis(k, s, &out.detail);
      if (!T) return out;
      Solve r = newton(k, *T, target, y);
      iterations += r.iterations;
      if (!r.ok) return r;
      const double s_new = k.point.tangent.dot(r.y);
      if (opt_.phase == PhaseCondition::previous || std::abs(s_new - s) <= opt_.newton_tolerance) {
        r.iterations = iterations;
        return r;
      }
      s = s_new;
      y = r.y;
    }
    out.detail = "midpoint of the step did not settle in " + std::to_string(opt_.max_newton) + " solves";
  } catch (const std::exception& e) {
    out.detail = std::string("problem threw: ") + e.what();
  } catch (...) {
    out.detail = "problem threw";
  }
  return out;
}

template <ContinuationProblem P>
auto ContinuationEngine<P>::newton(const Node& k, const Eigen::MatrixXd& T, const Target& target,
                                   Eigen::VectorXd y) const -> Solve {
  Solve out;
  out.T = T;
  const Eigen::VectorXd& t = k.point.tangent;
  if (target.fixed_p) y[n_] = (target.p - k.point.p) / sigma_;
  double previous_update = std::numeric_limits<double>::infinity();
  try {
    for (int it = 1; it <= opt_.max_newton; ++it) {
      const double p = target.fixed_p ? target.p : p_at(k, y);
      std::string why;
      const std::optional<Scaled> sc = scaled_jacobian(k.point.X, y, p, &why);
      if (!sc) {
        out.detail = why;
        return out;
      }
      // [J; Tᵀ 0; last row] Δ = −[F; Tᵀu; tᵀy − s]  (last row: tᵀ, or e_πᵀ with p fixed).
      Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n_ + 1, n_ + 1);
      Eigen::VectorXd r(n_ + 1);
      M.topRows(m_) = sc->J;
      r.head(m_) = sc->F;
      M.block(m_, 0, n_ - m_, n_) = T.transpose();
      r.segment(m_, n_ - m_) = T.transpose() * y.head(n_);
      if (target.fixed_p) {
        M(n_, n_) = 1;
        r[n_] = 0;
      } else {
        M.row(n_) = t.transpose();
        r[n_] = t.dot(y) - target.s;
      }
      const Eigen::VectorXd delta = -Eigen::ColPivHouseholderQR<Eigen::MatrixXd>(M).solve(r);
      const double update = delta.lpNorm<Eigen::Infinity>();
      if (!std::isfinite(update)) {
        out.detail = "corrector update not finite";
        return out;
      }
      y += delta;
      if (update <= opt_.newton_tolerance) {
        const double p_new = target.fixed_p ? target.p : p_at(k, y);
        Point X = point_at(k, y);
        const double res = problem_.residual_norm(X, p_new);
        if (res <= opt_.residual_tolerance) {
          out.ok = true;
          out.y = y;
          out.X = std::move(X);
          out.p = p_new;
          out.iterations = it;
          return out;
        }
      } else if (it >= 2 && update > previous_update) {
        out.detail = "corrector stopped contracting (update " + number_text(update) + ")";
        return out;
      }
      previous_update = update;
    }
    out.detail = "corrector did not converge in " + std::to_string(opt_.max_newton) + " iterations";
  } catch (const std::exception& e) {
    out.detail = std::string("problem threw: ") + e.what();
  } catch (...) {
    out.detail = "problem threw";
  }
  return out;
}

template <ContinuationProblem P>
auto ContinuationEngine<P>::evaluate(const Point& X, double p, const Eigen::VectorXd* previous, int iterations,
                                     double step) const -> Node {
  Node node;
  node.point.X = X;
  node.point.p = p;
  node.point.newton_iterations = iterations;
  node.point.step = step;
  std::string why;
  const std::optional<Scaled> sc = scaled_jacobian(X, Eigen::VectorXd::Zero(n_ + 1), p, &why);
  if (!sc) throw std::runtime_error("derivatives at a converged point: " + why);
  node.T = family_basis(X, p, sc->J);
  node.point.tangent = branch_tangent(sc->J, node.T, previous);
  node.point.residual = problem_.residual_norm(X, p);
  return node;
}

template <ContinuationProblem P>
void ContinuationEngine<P>::add_spectrum(Node& node) const {
  BranchPoint<Point>& bp = node.point;
  const SpectrumSplit sp = split_spectrum(problem_.spectrum(bp.X, bp.p), n_ - m_, opt_.zero_tolerance);
  bp.eigenvalues = sp.nonzero;
  bp.zero_eigenvalues = sp.zeros;
  bp.zero_ratio = sp.zero_ratio;
  bp.zeros_ok = sp.zeros_ok;
  bp.spectral_abscissa = -std::numeric_limits<double>::infinity();
  for (const auto& l : sp.nonzero) bp.spectral_abscissa = std::max(bp.spectral_abscissa, l.real());
  bp.stable = sp.nonzero.allFinite() && bp.spectral_abscissa < 0;
}

template <ContinuationProblem P>
std::optional<Eigen::VectorXd> ContinuationEngine<P>::tangent_along(const Node& k, const Solve& s) const {
  const std::optional<Scaled> sc = scaled_jacobian(k.point.X, s.y, s.p, nullptr);
  if (!sc) return std::nullopt;
  return branch_tangent(sc->J, s.T, &k.point.tangent);
}

template <ContinuationProblem P>
std::vector<std::complex<double>> ContinuationEngine<P>::upper_half(const Eigen::VectorXcd& nonzero,
                                                                    double max_modulus) const {
  std::vector<std::complex<double>> out;
  for (const auto& l : nonzero)
    if (l.imag() > opt_.complex_tolerance * max_modulus) out.push_back(l);
  return out;
}

template <ContinuationProblem P>
std::vector<std::complex<double>> ContinuationEngine<P>::upper_half(const BranchPoint<Point>& bp) const {
  double max_modulus = 0;
  for (const auto& l : bp.eigenvalues) max_modulus = std::max(max_modulus, std::abs(l));
  for (const auto& l : bp.zero_eigenvalues) max_modulus = std::max(max_modulus, std::abs(l));
  return upper_half(bp.eigenvalues, max_modulus);
}

// Linear interpolation of y between the solved samples around s.
template <class Sample>
Eigen::VectorXd interpolate_y(const std::vector<Sample>& samples, double s) {
  const Sample* lo = nullptr;
  const Sample* hi = nullptr;
  for (const Sample& x : samples) {
    if (x.s <= s && (!lo || x.s > lo->s)) lo = &x;
    if (x.s >= s && (!hi || x.s < hi->s)) hi = &x;
  }
  if (!lo) return hi->solve.y;
  if (!hi || hi->s == lo->s) return lo->solve.y;
  const double f = (s - lo->s) / (hi->s - lo->s);
  return lo->solve.y + f * (hi->solve.y - lo->solve.y);
}

template <ContinuationProblem P>
auto ContinuationEngine<P>::refine_fold(const Node& k, const Solve& end_solve, double s_end) -> std::optional<Found> {
  std::vector<Sample> samples;
  Sample a;
  a.s = 0;
  a.g = k.point.tangent[n_];
  a.solve.ok = true;
  a.solve.y = Eigen::VectorXd::Zero(n_ + 1);
  a.solve.X = k.point.X;
  a.solve.p = k.point.p;
  Sample b;
  b.s = s_end;
  b.solve = end_solve;
  const std::optional<Eigen::VectorXd> tb = tangent_along(k, end_solve);
  if (!tb) return std::nullopt;
  b.g = (*tb)[n_];
  samples.push_back(a);
  samples.push_back(b);
  int evaluations = 0;
  std::optional<BrentOutcome<Sample>> r;
  if (a.g * b.g < 0) {
    r = brent_root(a, b, opt_.refine_tolerance, opt_.max_refine, [&](double s) -> std::optional<Sample> {
      ++evaluations;
      Sample x;
      x.s = s;
      x.solve = solve(k, Target{false, s, 0}, interpolate_y(samples, s));
      if (!x.solve.ok) return std::nullopt;
      const std::optional<Eigen::VectorXd> t = tangent_along(k, x.solve);
      if (!t) return std::nullopt;
      x.g = (*t)[n_];
      samples.push_back(x);
      return x;
    });
  }
  Found f;
  SpecialPoint<Point>& sp = f.point;
  sp.type = SpecialPointType::fold;
  if (r) {
    f.s = r->best.s;
    f.y = r->best.solve.y;
    sp.X = r->best.solve.X;
    sp.p = r->best.solve.p;
    sp.precision = std::abs(r->best.solve.p - r->other.solve.p) / std::max(std::abs(sp.p), sigma_);
    sp.refined = r->converged;
  } else {
    // No bracket along the segment's own curve (or a failed solve): the nearer end.
    const Sample& near = std::abs(a.g) <= std::abs(b.g) ? a : b;
    f.s = near.s;
    f.y = near.solve.y;
    sp.X = near.solve.X;
    sp.p = near.solve.p;
    sp.precision = std::abs(end_solve.p - k.point.p) / std::max(std::abs(sp.p), sigma_);
    sp.refined = false;
  }
  sp.iterations = evaluations;
  return f;
}

template <ContinuationProblem P>
auto ContinuationEngine<P>::refine_hopfs(const Node& k, const Node& e, const Solve& end_solve, double s_end)
    -> std::vector<Found> {
  std::vector<Found> found;
  const std::vector<std::complex<double>> uk = upper_half(k.point);
  const std::vector<std::complex<double>> ue = upper_half(e.point);
  // Pair by nearest distance, greedily.
  struct Pair {
    double distance;
    int i, j;
  };
  std::vector<Pair> pairs;
  for (int i = 0; i < static_cast<int>(uk.size()); ++i)
    for (int j = 0; j < static_cast<int>(ue.size()); ++j) pairs.push_back({std::abs(uk[i] - ue[j]), i, j});
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.distance < b.distance; });
  std::vector<char> used_k(uk.size(), 0), used_e(ue.size(), 0);
  for (const Pair& pr : pairs) {
    if (used_k[pr.i] || used_e[pr.j]) continue;
    used_k[pr.i] = used_e[pr.j] = 1;
    if (!(uk[pr.i].real() * ue[pr.j].real() < 0)) continue;

    std::vector<Sample> samples;
    Sample a;
    a.s = 0;
    a.lambda = uk[pr.i];
    a.g = a.lambda.real();
    a.solve.ok = true;
    a.solve.y = Eigen::VectorXd::Zero(n_ + 1);
    a.solve.X = k.point.X;
    a.solve.p = k.point.p;
    Sample b;
    b.s = s_end;
    b.lambda = ue[pr.j];
    b.g = b.lambda.real();
    b.solve = end_solve;
    samples.push_back(a);
    samples.push_back(b);
    int evaluations = 0;
    const std::optional<BrentOutcome<Sample>> r =
        brent_root(a, b, opt_.refine_tolerance, opt_.max_refine, [&](double s) -> std::optional<Sample> {
          ++evaluations;
          Sample x;
          x.s = s;
          x.solve = solve(k, Target{false, s, 0}, interpolate_y(samples, s));
          if (!x.solve.ok) return std::nullopt;
          // The eigenvalue expected at s, interpolated between the evaluations around it.
          const Sample* lo = nullptr;
          const Sample* hi = nullptr;
          for (const Sample& q : samples) {
            if (q.s <= s && (!lo || q.s > lo->s)) lo = &q;
            if (q.s >= s && (!hi || q.s < hi->s)) hi = &q;
          }
          std::complex<double> expected = lo ? lo->lambda : hi->lambda;
          if (lo && hi && hi->s > lo->s) expected = lo->lambda + (s - lo->s) / (hi->s - lo->s) * (hi->lambda - lo->lambda);
          const SpectrumSplit sx = split_spectrum(problem_.spectrum(x.solve.X, x.solve.p), n_ - m_, opt_.zero_tolerance);
          const std::vector<std::complex<double>> ux = upper_half(sx.nonzero, sx.max_modulus);
          if (ux.empty()) return std::nullopt;
          x.lambda = *std::min_element(ux.begin(), ux.end(), [&](const auto& l1, const auto& l2) {
            return std::abs(l1 - expected) < std::abs(l2 - expected);
          });
          x.g = x.lambda.real();
          samples.push_back(x);
          return x;
        });
    Found f;
    SpecialPoint<Point>& sp = f.point;
    sp.type = SpecialPointType::hopf;
    if (r) {
      f.s = r->best.s;
      f.y = r->best.solve.y;
      sp.X = r->best.solve.X;
      sp.p = r->best.solve.p;
      sp.eigenvalue = r->best.lambda;
      sp.precision = std::abs(r->best.solve.p - r->other.solve.p) / std::max(std::abs(sp.p), sigma_);
      sp.refined = r->converged;
    } else {
      const Sample& near = std::abs(a.g) <= std::abs(b.g) ? a : b;
      f.s = near.s;
      f.y = near.solve.y;
      sp.X = near.solve.X;
      sp.p = near.solve.p;
      sp.eigenvalue = near.lambda;
      sp.precision = std::abs(end_solve.p - k.point.p) / std::max(std::abs(sp.p), sigma_);
      sp.refined = false;
    }
    sp.iterations = evaluations;
    found.push_back(std::move(f));
  }
  return found;
}

template <ContinuationProblem P>
auto ContinuationEngine<P>::finish_segment(Node& k, const Solve& end_solve, Node e, double s_end,
                                           std::optional<BranchEnd> pending, const std::string& pending_detail,
                                           const OnPoint& on_point, Branch<Point>& out) -> SegmentOutcome {
  add_spectrum(e);
  std::vector<Found> found;
  if (opt_.detect_folds && k.point.tangent[n_] * e.point.tangent[n_] < 0) {
    std::optional<Found> f = refine_fold(k, end_solve, s_end);
    if (f) found.push_back(std::move(*f));
  }
  if (opt_.detect_hopf) {
    std::vector<Found> h = refine_hopfs(k, e, end_solve, s_end);
    for (Found& f : h) found.push_back(std::move(f));
  }
  std::sort(found.begin(), found.end(), [](const Found& a, const Found& b) { return a.s < b.s; });

  // Did the segment leave [p_start, p_stop]? Walk its known points in order of arclength.
  struct Mark {
    double s;
    Eigen::VectorXd y;
    double p;
    bool fold;
  };
  std::vector<Mark> marks;
  marks.push_back({0, Eigen::VectorXd::Zero(n_ + 1), k.point.p, false});
  for (const Found& f : found)
    if (f.point.type == SpecialPointType::fold) marks.push_back({f.s, f.y, f.point.p, true});
  marks.push_back({s_end, end_solve.y, end_solve.p, false});
  int folds = folds_passed_;
  for (std::size_t i = 1; i < marks.size() && dir_ != 0; ++i) {
    const Mark& a = marks[i - 1];
    const Mark& b = marks[i];
    if (a.fold) ++folds;
    const double phi_a = dir_ * (a.p - p_start_), phi_b = dir_ * (b.p - p_start_);
    double bound;
    BranchEnd kind;
    if (phi_a <= length_ && phi_b > length_) {
      bound = p_stop_;
      kind = BranchEnd::reached_end;
    } else if (opt_.stop_at_start && folds > 0 && phi_a >= 0 && phi_b < 0) {
      bound = p_start_;
      kind = BranchEnd::returned_to_start;
    } else {
      continue;
    }
    const Eigen::VectorXd y0 = a.y + (bound - a.p) / (b.p - a.p) * (b.y - a.y);
    const Solve landed = solve(k, Target{true, 0, bound}, y0);
    if (!landed.ok) return SegmentOutcome::retry;
    const double s_landed = k.point.tangent.dot(landed.y);
    e = evaluate(landed.X, landed.p, &k.point.tangent, landed.iterations, s_landed);
    add_spectrum(e);
    s_end = s_landed;
    std::erase_if(found, [&](const Found& f) { return f.s > s_landed; });
    pending = kind;
    break;
  }

  const int before = static_cast<int>(out.points.size()) - 1;
  for (Found& f : found) {
    if (f.point.type == SpecialPointType::fold) {
      ++folds_passed_;
      const SpectrumSplit sp = split_spectrum(problem_.spectrum(f.point.X, f.point.p), n_ - m_, opt_.zero_tolerance);
      f.point.eigenvalues = sp.nonzero;
      if (sp.nonzero.size() > 0) {
        f.point.eigenvalue = *std::min_element(sp.nonzero.begin(), sp.nonzero.end(),
                                               [](const auto& l1, const auto& l2) { return std::abs(l1) < std::abs(l2); });
      }
    } else {
      f.point.eigenvalues = split_spectrum(problem_.spectrum(f.point.X, f.point.p), n_ - m_, opt_.zero_tolerance).nonzero;
    }
    f.point.residual = problem_.residual_norm(f.point.X, f.point.p);
    f.point.arclength = k.point.arclength + f.s;
    f.point.after_point = before;
    out.special.push_back(std::move(f.point));
  }
  e.point.arclength = k.point.arclength + s_end;
  e.point.step = s_end;
  out.points.push_back(e.point);
  ++out.steps;
  k = std::move(e);
  const bool go_on = !on_point || on_point(out.points.back());
  if (pending) {
    out.end = *pending;
    out.end_detail = *pending == BranchEnd::stopped_at_condition ? pending_detail : std::string();
    return SegmentOutcome::ended;
  }
  if (!go_on) {
    out.end = BranchEnd::interrupted;
    out.end_detail = "on_point returned false";
    return SegmentOutcome::ended;
  }
  return SegmentOutcome::go_on;
}

template <ContinuationProblem P>
void ContinuationEngine<P>::run(const Point& X0, double p_start, double p_stop, const OnPoint& on_point,
                                Branch<Point>& out) {
  auto invalid = [&](std::string why) {
    out.end = BranchEnd::invalid_input;
    out.end_detail = std::move(why);
  };
  n_ = problem_.dimension();
  m_ = problem_.equations();
  if (n_ < 1 || m_ < 1 || m_ > n_) return invalid("need 1 ≤ equations ≤ dimension");
  W_ = problem_.scales();
  if (W_.size() != n_ || !W_.allFinite() || (W_.array() <= 0).any())
    return invalid("scales must be n finite positive numbers");
  if (!std::isfinite(p_start) || !std::isfinite(p_stop)) return invalid("p_start and p_stop must be finite");
  const ContinuationOptions& o = opt_;
  if (!(o.ds > 0 && o.ds_min > 0 && o.ds_max >= o.ds_min && o.max_steps >= 0 && o.max_newton >= 1 &&
        o.newton_tolerance > 0 && o.residual_tolerance > 0 && o.refine_tolerance > 0 && o.zero_tolerance >= 0 &&
        o.complex_tolerance >= 0 && o.max_tangent_angle > 0 && o.step_growth >= 1 && o.max_refine >= 1 &&
        o.parameter_scale >= 0 && std::isfinite(o.parameter_scale)))
    return invalid("continuation options out of range");
  sigma_ = o.parameter_scale > 0 ? o.parameter_scale : (p_start != 0 ? std::abs(p_start) : 1.0);
  p_start_ = p_start;
  p_stop_ = p_stop;
  dir_ = p_stop > p_start ? 1.0 : (p_stop < p_start ? -1.0 : 0.0);
  length_ = std::abs(p_stop - p_start);
  out.parameter_scale = sigma_;
  out.scales = W_;

  // The start: polished at p_start within its own phase conditions.
  Point X = X0;
  int iterations = 0;
  if (o.polish_start) {
    Node chart = evaluate(X0, p_start, nullptr, 0, 0);
    const Solve s = solve(chart, Target{true, 0, p_start}, Eigen::VectorXd::Zero(n_ + 1));
    out.corrector_solves = solves_;
    if (!s.ok) return invalid("the start point is not an equilibrium at p = " + number_text(p_start) + ": " + s.detail);
    X = s.X;
    iterations = s.iterations;
  }
  if (std::string reason = problem_.stop_reason(X, p_start); !reason.empty()) {
    out.end = BranchEnd::stopped_at_condition;
    out.end_detail = std::move(reason);
    return;
  }
  Node k = evaluate(X, p_start, nullptr, iterations, 0);
  add_spectrum(k);
  out.points.push_back(k.point);
  if (on_point && !on_point(out.points.back())) {
    out.end = BranchEnd::interrupted;
    out.end_detail = "on_point returned false";
    return;
  }
  if (dir_ == 0) {
    out.end = BranchEnd::reached_end;
    return;
  }

  double ds = std::clamp(o.ds, o.ds_min, o.ds_max);
  while (out.steps < o.max_steps) {
    std::string last_failure;
    bool turned = false;
    SegmentOutcome outcome = SegmentOutcome::retry;
    while (outcome == SegmentOutcome::retry) {
      if (ds < o.ds_min) {
        out.end = turned ? BranchEnd::step_too_small : BranchEnd::corrector_failed;
        out.end_detail = "at p = " + number_text(k.point.p) + ", step below ds_min: " + last_failure;
        out.corrector_solves = solves_;
        return;
      }
      const Eigen::VectorXd predictor = ds * k.point.tangent;
      const Solve c = solve(k, Target{false, ds, 0}, predictor);
      std::string reason = c.ok ? problem_.stop_reason(c.X, c.p)
                                : problem_.stop_reason(point_at(k, predictor), p_at(k, predictor));
      if (!reason.empty()) {
        // Bisect on the arclength to the boundary of the admissible set.
        double lo = 0, hi = ds;
        Eigen::VectorXd y_lo = Eigen::VectorXd::Zero(n_ + 1), y_hi = c.ok ? c.y : predictor;
        std::optional<Solve> best;
        for (int it = 0; hi - lo > o.refine_tolerance && it < o.max_refine; ++it) {
          const double mid = 0.5 * (lo + hi);
          const Eigen::VectorXd y0 = y_lo + (mid - lo) / (hi - lo) * (y_hi - y_lo);
          Solve sm = solve(k, Target{false, mid, 0}, y0);
          std::string r = sm.ok ? problem_.stop_reason(sm.X, sm.p) : problem_.stop_reason(point_at(k, y0), p_at(k, y0));
          if (sm.ok && r.empty()) {
            lo = mid;
            y_lo = sm.y;
            best = std::move(sm);
          } else {
            hi = mid;
            y_hi = sm.ok ? sm.y : y0;
            if (!r.empty()) reason = std::move(r);
          }
        }
        if (!best) {
          out.end = BranchEnd::stopped_at_condition;
          out.end_detail = reason;
          out.corrector_solves = solves_;
          return;
        }
        Node e = evaluate(best->X, best->p, &k.point.tangent, best->iterations, lo);
        outcome = finish_segment(k, *best, std::move(e), lo, BranchEnd::stopped_at_condition, reason, on_point, out);
        if (outcome == SegmentOutcome::retry) {
          ds *= 0.5;
          ++out.rejected_steps;
          last_failure = "could not land on the end of the parameter range";
        }
        continue;
      }
      if (!c.ok) {
        ds *= 0.5;
        ++out.rejected_steps;
        last_failure = c.detail;
        turned = false;
        continue;
      }
      Node e = evaluate(c.X, c.p, &k.point.tangent, c.iterations, ds);
      const double angle = std::acos(std::clamp(e.point.tangent.dot(k.point.tangent), -1.0, 1.0));
      if (angle > o.max_tangent_angle) {
        ds *= 0.5;
        ++out.rejected_steps;
        last_failure = "the tangent turned by " + number_text(angle) + " rad";
        turned = true;
        continue;
      }
      const double used = ds;
      outcome = finish_segment(k, c, std::move(e), used, std::nullopt, std::string(), on_point, out);
      if (outcome == SegmentOutcome::retry) {
        ds *= 0.5;
        ++out.rejected_steps;
        last_failure = "could not land on the end of the parameter range";
        turned = false;
      } else if (c.iterations <= o.easy_newton && angle <= 0.5 * o.max_tangent_angle) {
        ds = std::min(ds * o.step_growth, o.ds_max);
      }
    }
    if (outcome == SegmentOutcome::ended) {
      out.corrector_solves = solves_;
      return;
    }
  }
  out.end = BranchEnd::max_steps;
  out.end_detail = std::to_string(o.max_steps) + " steps";
  out.corrector_solves = solves_;
}

}  // namespace detail

template <ContinuationProblem P>
Branch<typename P::Point> continue_branch(
    const P& problem, const typename P::Point& X0, double p_start, double p_stop, const ContinuationOptions& opt,
    const std::function<bool(const BranchPoint<typename P::Point>&)>& on_point) noexcept {
  Branch<typename P::Point> out;
  try {
    detail::ContinuationEngine<P> engine(problem, opt);
    engine.run(X0, p_start, p_stop, on_point, out);
  } catch (const std::exception& e) {
    out.end = BranchEnd::error;
    out.end_detail = e.what();
  } catch (...) {
    out.end = BranchEnd::error;
    out.end_detail = "unknown exception";
  }
  return out;
}

}  // namespace softpinch::analysis
