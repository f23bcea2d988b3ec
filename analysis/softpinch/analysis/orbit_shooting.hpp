// Periodic orbits by single shooting on a return map, on a family of equilibria
// (docs/spin_fate.md, "Periodic orbits and the return map's drift"; Seydel, Practical
// Bifurcation and Stability Analysis, 3rd ed., §7.3 for shooting and the monodromy matrix).
//
// A PROBLEM gives the return map P of a section Σ = { y : y_s = 0 } in tangent coordinates
// (δ ∈ Rⁿ, y ⊞ δ; δ_s = 0 stays on Σ) with the monodromy M = ∂φ_T/∂y0 and the field at both
// ends, and k PINS p(y). On a family of equilibria the return map has k slow directions
// (along the family, and the swing's amplitude) whose multipliers are 1 + O(A²), which makes
// I − ∂P nearly singular. The unfolded problem
//
//   P(y) ⊟ y = U μ,   p(y) = p(y_start)                         (n − 1 + k equations)
//
// with U the return map's dominant k-dimensional invariant subspace on Σ (its k least
// contracting directions, by orthogonal iteration) is regular where the pins tell the slow
// directions apart: its solution is the point at the start's pins whose return differs from
// it only along the slow directions (the fast modes balanced, no transient after it), and μ
// is that difference per period: the drift. μ = 0 is a periodic orbit. With the pins
// released, Newton's method on P(y) ⊟ y = 0 alone then looks for a periodic orbit near; one
// is reported only when that converges, never otherwise. "Closed" means closed to the
// tolerance: a drift smaller than it is not seen (`softpinch orbit` therefore also demands
// that the pins' change per period be within its own error).
//
// Newton's matrix is [ (I − f_T e_sᵀ / f_T,s) M − I, −U ; G, 0 ] with rows and columns s
// left out, G = ∂p/∂δ: the first block is the return map's derivative on Σ (the return time
// moves with the start, Seydel §7.3).
#pragma once

#include <algorithm>
#include <cmath>
#include <complex>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>

namespace softpinch::analysis {

// One return in the tangent coordinates at its start y0.
struct ReturnStep {
  bool ok = false;
  std::string failure;        // why no return
  double period = 0;
  Eigen::VectorXd residual;   // P(y0) ⊟ y0 (n), its component s zero
  Eigen::MatrixXd monodromy;  // ∂φ_T/∂δ0 at fixed T (n×n)
  Eigen::VectorXd field_start, field_return;  // f(y0), f(P(y0)) (n)
};

enum class OrbitStatus { closed, drifts, failed };
std::string_view orbit_status_name(OrbitStatus s);

enum class MultiplierKind { time, family, nontrivial };
std::string_view multiplier_kind_name(MultiplierKind k);

struct FloquetMultiplier {
  std::complex<double> value = 0;
  MultiplierKind kind = MultiplierKind::nontrivial;
  // The eigenvector's share in the span of the field and the family's directions (scaled
  // coordinates): near 1 for the trivial ones.
  double alignment = 0;
};

struct OrbitOptions {
  double tolerance = 1e-10;   // Newton's step and the closing residual, scaled coordinates
  int max_iterations = 12;    // of the unfolded solve
  int search_iterations = 6;  // of the search with the pins released (0: no search)
  double max_search_step = 0.05;  // a search step longer than this (scaled) is cut to it
};

template <class Point>
struct OrbitSolve {
  OrbitStatus status = OrbitStatus::failed;
  std::string message;
  Point point{};                  // on Σ: the orbit's start, or the unfolded solution
  double period = 0;
  Eigen::VectorXd drift;          // μ (k): P(y) ⊟ y = U μ
  Eigen::MatrixXd unfolding;      // U (n×k): the slow directions the return differs along
  Eigen::VectorXd pin_change;     // p(P(y)) − p(y): the pins' change over the period (k)
  double closing_residual = 0;    // |P(y) ⊟ y|, scaled max norm
  double step_norm = 0;           // the last Newton step, scaled max norm
  Eigen::MatrixXd monodromy;      // at POINT
  Eigen::VectorXd field;          // f(POINT)
  std::vector<FloquetMultiplier> multipliers;
  int iterations = 0, search_iterations = 0;
};

// The multipliers of M with the trivial ones named: the 1 + f whose eigenvectors lie most in
// the span of the field F and the family's directions FAMILY (n×f) are trivial, the one of
// them along F and nearest 1 the time's, the others the family's. SCALE: the coordinates'
// typical sizes.
std::vector<FloquetMultiplier> classify_multipliers(const Eigen::MatrixXd& monodromy, const Eigen::VectorXd& field,
                                                    const Eigen::MatrixXd& family, const Eigen::VectorXd& scale);

// An orthonormal basis of the dominant K-dimensional invariant subspace of A (the K
// eigenvalues largest in modulus), by orthogonal iteration from START (n×K).
Eigen::MatrixXd dominant_subspace(const Eigen::MatrixXd& A, const Eigen::MatrixXd& start);

// The Newton step of the unfolded system at STEP, with k pins (G k×n, g the pins' offset
// from their start): δ (n, δ_s = 0), μ (k), and U (n×k, row s zero), the return map's
// dominant k-dimensional invariant subspace on Σ.
struct UnfoldedStep {
  Eigen::VectorXd delta, drift;
  Eigen::MatrixXd unfolding;
};
UnfoldedStep unfolded_newton_step(const ReturnStep& step, int s, const Eigen::MatrixXd& G, const Eigen::VectorXd& g);

// Newton's method on P(y) ⊟ y = 0 alone from Z (its return ZS), steps cut to
// max_search_step: the orbit's start when it converges (ZS then its return), else nullopt.
template <class Problem, class Closes>
std::optional<typename Problem::Point> search_orbit(const Problem& problem, typename Problem::Point z,
                                                    ReturnStep& zs, const OrbitOptions& opt, Closes&& closes,
                                                    int& iterations) {
  const Eigen::VectorXd scale = problem.scale();
  const Eigen::MatrixXd no_pins(0, problem.dimension());
  for (int it = 0; it < opt.search_iterations; ++it) {
    Eigen::VectorXd delta = unfolded_newton_step(zs, problem.section_coordinate(), no_pins, Eigen::VectorXd(0)).delta;
    const double len = delta.cwiseQuotient(scale).cwiseAbs().maxCoeff();
    if (!std::isfinite(len)) return std::nullopt;
    if (len > opt.max_search_step) delta *= opt.max_search_step / len;
    z = problem.retract(z, delta);
    zs = problem.step(z);
    iterations = it + 1;
    if (!zs.ok) return std::nullopt;
    if (len <= opt.tolerance && closes(zs.residual.cwiseQuotient(scale).cwiseAbs().maxCoeff())) return z;
  }
  return std::nullopt;
}

// The problem's interface (a concept; see closed_loop_orbit.hpp and the tests' plain fields):
//   using Point = …;
//   int dimension() const;                               n
//   int section_coordinate() const;                      s
//   Eigen::VectorXd scale() const;                       typical sizes of δ's coordinates
//   Point retract(const Point& y, const Eigen::VectorXd& delta) const;      y ⊞ δ
//   Eigen::VectorXd difference(const Point& y, const Point& z) const;       z ⊟ y (continuation)
//   ReturnStep step(const Point& y) const;
//   Eigen::VectorXd pins(const Point& y) const;          k values (k may be 0)
//   Eigen::MatrixXd pin_gradient(const Point& y) const;  k×n
//   Eigen::MatrixXd family(const Point& y) const;        n×f
template <class Problem>
OrbitSolve<typename Problem::Point> solve_orbit(const Problem& problem, const typename Problem::Point& start,
                                                const OrbitOptions& opt) {
  using Point = typename Problem::Point;
  const int s = problem.section_coordinate();
  const Eigen::VectorXd scale = problem.scale();
  auto scaled = [&](const Eigen::VectorXd& v) { return v.cwiseQuotient(scale).cwiseAbs().maxCoeff(); };
  const Eigen::VectorXd pins0 = problem.pins(start);
  OrbitSolve<Point> out;
  Point y = start;
  ReturnStep st;
  auto fail = [&](const std::string& why) {
    out.status = OrbitStatus::failed;
    out.message = why;
    out.point = y;
    return out;
  };
  // The unfolded solve at the start's pins.
  bool converged = false;
  for (int it = 0; it < opt.max_iterations && !converged; ++it) {
    st = problem.step(y);
    if (!st.ok) return fail("the return failed: " + st.failure);
    const UnfoldedStep u = unfolded_newton_step(st, s, problem.pin_gradient(y), Eigen::VectorXd(problem.pins(y) - pins0));
    out.drift = u.drift;
    out.step_norm = scaled(u.delta);
    out.iterations = it + 1;
    y = problem.retract(y, u.delta);
    converged = out.step_norm <= opt.tolerance;
  }
  st = problem.step(y);
  if (!st.ok) return fail("the return failed: " + st.failure);
  if (!converged) return fail("the unfolded solve did not converge in " + std::to_string(opt.max_iterations) +
                              " Newton steps (last step " + std::to_string(out.step_norm) + ", scaled)");
  {
    const UnfoldedStep u = unfolded_newton_step(st, s, problem.pin_gradient(y), Eigen::VectorXd(problem.pins(y) - pins0));
    out.drift = u.drift;
    out.unfolding = u.unfolding;
  }
  // The pins' change over the period, exact: P(y) = y ⊞ (P(y) ⊟ y).
  auto pin_change = [&](const Point& z, const ReturnStep& zs) {
    return Eigen::VectorXd(problem.pins(problem.retract(z, zs.residual)) - problem.pins(z));
  };
  out.pin_change = pin_change(y, st);
  out.status = OrbitStatus::drifts;
  out.closing_residual = scaled(st.residual);
  // Closed means closed relative to the orbit's own size (the distance it travels), so that a
  // cycle shrinking onto the equilibria is never taken for an orbit.
  const double size = scaled(st.field_start) * st.period;
  auto closes = [&](double residual) { return residual <= opt.tolerance * std::min(1.0, size); };
  Point best = y;
  ReturnStep best_step = st;
  // The search with the pins released: a periodic orbit only where Newton converges.
  if (!closes(out.closing_residual) && pins0.size() > 0) {
    ReturnStep zs = st;
    const std::optional<Point> z = search_orbit(problem, y, zs, opt, closes, out.search_iterations);
    if (z) {
      best = *z;
      best_step = zs;
      out.status = OrbitStatus::closed;
      out.closing_residual = scaled(zs.residual);
      out.drift = Eigen::VectorXd::Zero(pins0.size());
      out.pin_change = pin_change(*z, zs);
    }
  } else if (closes(out.closing_residual)) {
    out.status = OrbitStatus::closed;
  }
  out.point = best;
  out.period = best_step.period;
  out.monodromy = best_step.monodromy;
  out.field = best_step.field_start;
  out.multipliers = classify_multipliers(best_step.monodromy, best_step.field_start, problem.family(best), scale);
  return out;
}

}  // namespace softpinch::analysis
