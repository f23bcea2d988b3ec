// The one root finder of a scalar function inside a bracket: the simulator's event times,
// the return map's section crossings (analysis/section_return), the Hopf curve's zeros
// (analysis/hopf) and the continuation's folds and Hopf points (continuation_special_points).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>

namespace softpinch {

// A point of the function: abscissa s, value g. Callers may carry more (a solved state) in a
// type of their own with the same two members.
struct RootSample {
  double s = 0;
  double g = 0;
};

// The bracket is small enough once half its width is at most
// 2 ε |s| + (absolute + relative |s|) / 2, s the best estimate.
struct RootTolerance {
  double absolute = 0;
  double relative = 0;
};

enum class RootStatus { converged, out_of_evaluations, evaluation_failed };

template <class Sample>
struct BrentOutcome {
  RootStatus status = RootStatus::out_of_evaluations;
  Sample best;      // the estimate (on a failed evaluation: the best before it)
  Sample other;     // the far end of the last bracket; best itself when g(best) = 0 exactly
  int evaluations = 0;
  bool converged() const { return status == RootStatus::converged; }
};

// Brent's method (Brent, Algorithms for Minimization without Derivatives, 1973, ch. 4):
// inverse quadratic interpolation, or the secant, where it stays inside the bracket and shrinks
// it fast enough, else bisection; never leaves the bracket. A and B bracket a root (g of
// opposite signs). EVAL(s) returns the sample at s, or nullopt when the function cannot be
// evaluated there; at most MAX_EVALUATIONS calls.
template <class Sample, class Eval>
BrentOutcome<Sample> brent_root(Sample a, Sample b, RootTolerance tol, int max_evaluations, Eval&& eval) {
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
    const double tol1 = 2 * eps * std::abs(b.s) + 0.5 * (tol.absolute + tol.relative * std::abs(b.s));
    const double xm = 0.5 * (c.s - b.s);
    if (b.g == 0) return {RootStatus::converged, b, b, k};  // an exact root: the bracket is one point
    if (std::abs(xm) <= tol1) return {RootStatus::converged, b, c, k};
    if (k >= max_evaluations) return {RootStatus::out_of_evaluations, b, c, k};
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
    if (!next) return {RootStatus::evaluation_failed, a, c, k + 1};
    b = std::move(*next);
  }
}

// The first point known to be past the root of g on [a, b], g(a) > 0 ≥ g(b): where an event
// has happened (g ≤ 0), within TOL (plus rounding) of the crossing.
template <class G>
double root_past(G g, double a, double b, double ga, double gb, double tol) {
  const BrentOutcome<RootSample> r = brent_root(RootSample{a, ga}, RootSample{b, gb}, RootTolerance{tol, 0}, 200,
                                                [&](double s) { return std::optional<RootSample>({s, g(s)}); });
  return r.best.g <= 0 ? r.best.s : r.other.s;
}

}  // namespace softpinch
