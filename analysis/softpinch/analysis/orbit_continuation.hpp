// Branches of periodic orbits in a parameter, by pseudo-arclength continuation of the
// shooting equations of orbit_shooting.hpp, with folds of cycles and period doublings located
// (docs/spin_fate.md, "Branches of orbits"; Seydel, §4.5 for the predictor–corrector, §7.4 for
// the multipliers' crossings; Kuznetsov, Elements of Applied Bifurcation Theory, §10.3).
//
// The unknowns are (δ, p): δ on Σ (n − 1 coordinates) and the parameter p. The equations are
// P(y; p) ⊟ y = 0 and the arclength condition τᵀ((y, p) ⊟ (y_k, p_k)) = Δs, τ the unit
// tangent at the last point; ∂P/∂p is a forward difference in p (one more return). A fold of
// cycles is where the tangent's p-component changes sign; a period doubling where a
// nontrivial multiplier crosses −1 (the product of μ + 1 over the real nontrivial ones changes
// sign). Each is located by the secant method on the arclength to the step before it.
//
// The orbits continued are isolated ones (no pins): a family of orbits has a multiplier at 1
// all along, and an orbit on a drifting family (the closed loop) is no orbit at all.
#pragma once

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "softpinch/analysis/orbit_shooting.hpp"

namespace softpinch::analysis {

struct OrbitBranchOptions {
  double ds = 0.02, ds_min = 1e-6, ds_max = 0.2;  // arclength steps (scaled coordinates and p)
  int max_steps = 200;
  double parameter_step = 1e-7;    // the forward difference in p, relative to max(1, |p|)
  double tolerance = 1e-10;        // Newton's, scaled
  int max_iterations = 10;
  double locate_tolerance = 1e-8;  // a special point's parameter, relative to max(1, |p|)
};

enum class OrbitSpecialKind { fold, period_doubling };
std::string_view orbit_special_kind_name(OrbitSpecialKind k);

template <class Point>
struct OrbitBranchPoint {
  double parameter = 0;
  Point point{};
  double period = 0;
  std::vector<FloquetMultiplier> multipliers;
  double parameter_tangent = 0;  // dp/ds
};

struct OrbitSpecialPoint {
  OrbitSpecialKind kind = OrbitSpecialKind::fold;
  double parameter = 0, parameter_error = 0;  // located to parameter_error (the last secant step)
  double period = 0;
  int after = 0;  // the branch point before it
  bool located = false;
};

template <class Point>
struct OrbitBranch {
  std::vector<OrbitBranchPoint<Point>> points;
  std::vector<OrbitSpecialPoint> special;
  std::string end;  // why it ended: "reached_stop", "max_steps", "step_too_small: …"
};

// The test functions of a point: real nontrivial multipliers' product of (μ + 1).
double period_doubling_test(const std::vector<FloquetMultiplier>& multipliers);

// One corrected point: Newton from the prediction (Y, P) with the arclength condition along
// TAU about (Y0, P0) at distance DS. FACTORY(p) gives the problem at p.
// A corrected point at most this many step lengths from its prediction, its tangent at most
// acos(kMinTangentCosine) from the last one.
inline constexpr double kMaxCorrection = 0.5, kMinTangentCosine = 0.8;

template <class Factory, class Point>
struct ArclengthCorrector {
  const Factory& factory;
  const OrbitBranchOptions& opt;

  std::optional<OrbitBranchPoint<Point>> correct(const Point& y0, double p0, const Eigen::VectorXd& tau, double ds,
                                                 Eigen::VectorXd* tangent_out) const {
    const auto base = factory(p0);
    const int n = base.dimension(), s = base.section_coordinate();
    const Eigen::VectorXd scale = base.scale();
    auto pack = [&](const Eigen::VectorXd& d, double dp) {  // (δ without s, p), scaled
      Eigen::VectorXd v(n);
      for (int i = 0, j = 0; i < n; ++i)
        if (i != s) v[j++] = d[i] / scale[i];
      v[n - 1] = dp;
      return v;
    };
    const Point y_pred = base.retract(y0, unpack(tau, ds, n, s, scale));
    const double p_pred = p0 + ds * tau[n - 1];
    Point y = y_pred;
    double p = p_pred;
    for (int it = 0; it < opt.max_iterations; ++it) {
      const auto problem = factory(p);
      const ReturnStep st = problem.step(y);
      if (!st.ok) return std::nullopt;
      const double h = opt.parameter_step * std::max(1.0, std::abs(p));
      const ReturnStep sp = factory(p + h).step(y);
      if (!sp.ok) return std::nullopt;
      Eigen::MatrixXd salt = Eigen::MatrixXd::Identity(n, n);
      salt.col(s) -= st.field_return / st.field_return[s];
      const Eigen::MatrixXd A = salt * st.monodromy - Eigen::MatrixXd::Identity(n, n);
      Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n, n);
      Eigen::VectorXd rhs(n);
      for (int i = 0, r = 0; i < n; ++i) {
        if (i == s) continue;
        for (int j = 0, c = 0; j < n; ++j)
          if (j != s) K(r, c++) = A(i, j) * scale[j] / scale[i];
        K(r, n - 1) = (sp.residual[i] - st.residual[i]) / h / scale[i];
        rhs[r++] = -st.residual[i] / scale[i];
      }
      K.row(n - 1) = tau.transpose();
      rhs[n - 1] = ds - tau.dot(pack(problem.difference(y0, y), p - p0));
      const Eigen::VectorXd x = K.fullPivLu().solve(rhs);
      y = problem.retract(y, unpack(x, 1.0, n, s, scale));
      p += x[n - 1];
      const double step = x.cwiseAbs().maxCoeff();
      if (!std::isfinite(step)) return std::nullopt;
      if (step <= opt.tolerance) {
        const auto at = factory(p);
        const ReturnStep fin = at.step(y);
        if (!fin.ok) return std::nullopt;
        // Closed relative to its own size, as solve_orbit's: never a cycle shrunk onto an equilibrium.
        const double size = fin.field_start.cwiseQuotient(scale).cwiseAbs().maxCoeff() * fin.period;
        if (!(fin.residual.cwiseQuotient(scale).cwiseAbs().maxCoeff() <= opt.tolerance * std::min(1.0, size)))
          return std::nullopt;
        // The new tangent: the kernel of the Jacobian, oriented along TAU.
        Eigen::FullPivLU<Eigen::MatrixXd> lu(Eigen::MatrixXd(K.topRows(n - 1)));
        Eigen::VectorXd t = lu.kernel().col(0).normalized();
        if (t.dot(tau) < 0) t = -t;
        // A step whose corrector moved far from the prediction, or turned the tangent sharply,
        // may have jumped to another branch: refused, so that the step is halved.
        const double moved = pack(at.difference(y_pred, y), p - p_pred).cwiseAbs().maxCoeff();
        if (ds > 0 && (moved > kMaxCorrection * ds || t.dot(tau) < kMinTangentCosine)) return std::nullopt;
        if (tangent_out) *tangent_out = t;
        OrbitBranchPoint<Point> out;
        out.parameter = p;
        out.point = y;
        out.period = fin.period;
        out.multipliers = classify_multipliers(fin.monodromy, fin.field_start, at.family(y), scale);
        return out;
      }
    }
    return std::nullopt;
  }

  static Eigen::VectorXd unpack(const Eigen::VectorXd& v, double factor, int n, int s, const Eigen::VectorXd& scale) {
    Eigen::VectorXd d = Eigen::VectorXd::Zero(n);
    for (int i = 0, j = 0; i < n; ++i)
      if (i != s) d[i] = factor * v[j++] * scale[i];
    return d;
  }
};

// The branch from the closed orbit START at P0 towards P_STOP. FACTORY(p) returns the
// problem at p (its pins, if any, are not used).
template <class Factory, class Point>
OrbitBranch<Point> continue_orbits(const Factory& factory, const Point& start, double p0, double p_stop,
                                   const OrbitBranchOptions& opt);

}  // namespace softpinch::analysis

#include "softpinch/analysis/orbit_continuation.hxx"
