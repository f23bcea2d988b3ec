// continue_orbits (orbit_continuation.hpp): the step loop and the location of special points.
#pragma once

#include <algorithm>
#include <cmath>

#include "softpinch/bracketed_root.hpp"

namespace softpinch::analysis {

namespace orbit_branch_detail {

template <class Point>
struct Located {
  double s = 0, g = 0;
  OrbitBranchPoint<Point> at;
};

// The special point of KIND between LAST (at arclength 0 along TAU) and the point at DS, by
// Brent's method on the arclength with G(point, tangent) the test function.
template <class Corrector, class Point, class Test>
OrbitSpecialPoint locate(const Corrector& corr, const OrbitBranchPoint<Point>& last,
                         const OrbitBranchPoint<Point>& next, const Eigen::VectorXd& tau, double ds, double g0,
                         double g1, OrbitSpecialKind kind, int after, Test&& test, const OrbitBranchOptions& opt) {
  OrbitSpecialPoint sp;
  sp.kind = kind;
  sp.after = after;
  const double span = std::max(1.0, std::abs(last.parameter));
  auto eval = [&](double s) -> std::optional<Located<Point>> {
    Eigen::VectorXd t;
    const auto at = corr.correct(last.point, last.parameter, tau, s, &t);
    if (!at) return std::nullopt;
    return Located<Point>{s, test(*at, t), *at};
  };
  Located<Point> a{0, g0, last}, b{ds, g1, next};
  // A tolerance on the arclength that puts the parameter within locate_tolerance: |dp/ds| ≤ 1.
  const auto r = brent_root(a, b, RootTolerance{opt.locate_tolerance * span, 0}, 40, eval);
  sp.parameter = r.best.at.parameter;
  sp.period = r.best.at.period;
  sp.parameter_error = std::abs(r.best.at.parameter - r.other.at.parameter);
  sp.located = r.converged();
  return sp;
}

}  // namespace orbit_branch_detail

template <class Factory, class Point>
OrbitBranch<Point> continue_orbits(const Factory& factory, const Point& start, double p0, double p_stop,
                                   const OrbitBranchOptions& opt) {
  using Corrector = ArclengthCorrector<Factory, Point>;
  const Corrector corr{factory, opt};
  OrbitBranch<Point> b;
  const int n = factory(p0).dimension();
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(n);
  tau[n - 1] = p_stop >= p0 ? 1 : -1;
  // The start, closed at p0 (ds = 0 along the parameter fixes it), and the branch's tangent there.
  Eigen::VectorXd t0;
  const auto first = corr.correct(start, p0, tau, 0.0, &t0);
  if (!first) {
    b.end = "the start does not close into an orbit at the first parameter";
    return b;
  }
  tau = t0;
  b.points.push_back(*first);
  b.points.back().parameter_tangent = tau[n - 1];
  auto fold_test = [n](const OrbitBranchPoint<Point>&, const Eigen::VectorXd& t) { return t[n - 1]; };
  auto pd_test = [](const OrbitBranchPoint<Point>& at, const Eigen::VectorXd&) {
    return period_doubling_test(at.multipliers);
  };
  double ds = opt.ds;
  for (int k = 0; k < opt.max_steps;) {
    const OrbitBranchPoint<Point> last = b.points.back();
    if ((p_stop - last.parameter) * (p_stop - p0) <= 0) {
      b.end = "reached_stop";
      return b;
    }
    Eigen::VectorXd t;
    auto next = corr.correct(last.point, last.parameter, tau, ds, &t);
    if (!next) {
      ds /= 2;
      if (ds < opt.ds_min) {
        b.end = "step_too_small: no orbit closes within the smallest step";
        return b;
      }
      continue;
    }
    next->parameter_tangent = t[n - 1];
    const int after = static_cast<int>(b.points.size()) - 1;
    if (tau[n - 1] * t[n - 1] < 0)
      b.special.push_back(orbit_branch_detail::locate(corr, last, *next, tau, ds, tau[n - 1], t[n - 1],
                                                      OrbitSpecialKind::fold, after, fold_test, opt));
    const double pd0 = period_doubling_test(last.multipliers), pd1 = period_doubling_test(next->multipliers);
    if (pd0 * pd1 < 0)
      b.special.push_back(orbit_branch_detail::locate(corr, last, *next, tau, ds, pd0, pd1,
                                                      OrbitSpecialKind::period_doubling, after, pd_test, opt));
    b.points.push_back(*next);
    tau = t;
    ds = std::min(1.5 * ds, opt.ds_max);
    ++k;
  }
  b.end = "max_steps";
  return b;
}

}  // namespace softpinch::analysis
