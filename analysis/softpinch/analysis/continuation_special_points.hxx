// The continuation's special points: folds and Hopf points refined by Brent's method on the
// arclength of a segment, and the end of a segment that records them (continuation.hpp,
// "Folds", "Hopf" and "Ends"). Included by continuation.hxx, not on its own.
#pragma once

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <optional>
#include <utility>
#include <vector>

#include "softpinch/analysis/continuation.hpp"
#include "softpinch/bracketed_root.hpp"

namespace softpinch::analysis::detail {

// The solved samples nearest to s on either side (either may be null).
template <class Sample>
std::pair<const Sample*, const Sample*> samples_around(const std::vector<Sample>& samples, double s) {
  const Sample* lo = nullptr;
  const Sample* hi = nullptr;
  for (const Sample& x : samples) {
    if (x.s <= s && (!lo || x.s > lo->s)) lo = &x;
    if (x.s >= s && (!hi || x.s < hi->s)) hi = &x;
  }
  return {lo, hi};
}

// Linear interpolation of y between the solved samples around s.
template <class Sample>
Eigen::VectorXd interpolate_y(const std::vector<Sample>& samples, double s) {
  const auto [lo, hi] = samples_around(samples, s);
  if (!lo) return hi->solve.y;
  if (!hi || hi->s == lo->s) return lo->solve.y;
  const double f = (s - lo->s) / (hi->s - lo->s);
  return lo->solve.y + f * (hi->solve.y - lo->solve.y);
}

// The segment's start as a sample: s = 0, the node itself as the solve.
template <ContinuationProblem P>
auto ContinuationEngine<P>::start_sample(const Node& k) const -> Sample {
  Sample a;
  a.s = 0;
  a.solve.ok = true;
  a.solve.y = Eigen::VectorXd::Zero(n_ + 1);
  a.solve.X = k.point.X;
  a.solve.p = k.point.p;
  return a;
}

// The corrector solve at arclength s of the segment from k, started where the samples around
// s interpolate to; nullopt when it fails.
template <ContinuationProblem P>
auto ContinuationEngine<P>::sample_at(const Node& k, const std::vector<Sample>& samples, double s)
    -> std::optional<Sample> {
  Sample x;
  x.s = s;
  x.solve = solve(k, Target{false, s, 0}, interpolate_y(samples, s));
  if (!x.solve.ok) return std::nullopt;
  return x;
}

// The special point from Brent's outcome R on the segment from A to B; without one (no
// bracket along the segment's own curve, or a failed solve), the nearer end, unrefined.
template <ContinuationProblem P>
auto ContinuationEngine<P>::found_from(SpecialPointType type, const std::optional<BrentOutcome<Sample>>& r,
                                       const Sample& a, const Sample& b, const Node& k, const Solve& end_solve,
                                       int evaluations) const -> Found {
  Found f;
  SpecialPoint<Point>& sp = f.point;
  sp.type = type;
  const Sample& at = r ? r->best : (std::abs(a.g) <= std::abs(b.g) ? a : b);
  f.s = at.s;
  f.y = at.solve.y;
  sp.X = at.solve.X;
  sp.p = at.solve.p;
  if (type == SpecialPointType::hopf) sp.eigenvalue = at.lambda;
  const double dp = r ? r->best.solve.p - r->other.solve.p : end_solve.p - k.point.p;
  sp.precision = std::abs(dp) / std::max(std::abs(sp.p), sigma_);
  sp.located = r && r->converged();
  // p against g across the segment, for the special point's error: the final bracket is too
  // narrow, its g differs by little more than the spectrum's rounding.
  f.dp_dg = b.g != a.g ? (b.solve.p - a.solve.p) / (b.g - a.g) : 0.0;
  sp.iterations = evaluations;
  return f;
}

template <ContinuationProblem P>
auto ContinuationEngine<P>::refine_fold(const Node& k, const Solve& end_solve, double s_end) -> std::optional<Found> {
  std::vector<Sample> samples;
  Sample a = start_sample(k);
  a.g = k.point.tangent[n_];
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
    r = brent_root(a, b, RootTolerance{opt_.refine_tolerance, 0}, opt_.max_refine, [&](double s) -> std::optional<Sample> {
      ++evaluations;
      std::optional<Sample> x = sample_at(k, samples, s);
      if (!x) return std::nullopt;
      const std::optional<Eigen::VectorXd> t = tangent_along(k, x->solve);
      if (!t) return std::nullopt;
      x->g = (*t)[n_];
      samples.push_back(*x);
      return x;
    });
    if (r->status == RootStatus::evaluation_failed) r.reset();
  }
  return found_from(SpecialPointType::fold, r, a, b, k, end_solve, evaluations);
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
    Sample a = start_sample(k);
    a.lambda = uk[pr.i];
    a.g = a.lambda.real();
    Sample b;
    b.s = s_end;
    b.lambda = ue[pr.j];
    b.g = b.lambda.real();
    b.solve = end_solve;
    samples.push_back(a);
    samples.push_back(b);
    int evaluations = 0;
    std::optional<BrentOutcome<Sample>> r =
        brent_root(a, b, RootTolerance{opt_.refine_tolerance, 0}, opt_.max_refine, [&](double s) -> std::optional<Sample> {
          ++evaluations;
          std::optional<Sample> x = sample_at(k, samples, s);
          if (!x) return std::nullopt;
          // The eigenvalue expected at s, interpolated between the evaluations around it.
          const auto [lo, hi] = samples_around(samples, s);
          std::complex<double> expected = lo ? lo->lambda : hi->lambda;
          if (lo && hi && hi->s > lo->s) expected = lo->lambda + (s - lo->s) / (hi->s - lo->s) * (hi->lambda - lo->lambda);
          const SpectrumSplit sx = split_spectrum(problem_.spectrum(x->solve.X, x->solve.p), n_ - m_, opt_.zero_tolerance);
          const std::vector<std::complex<double>> ux = upper_half(sx.nonzero, sx.max_modulus);
          if (ux.empty()) return std::nullopt;
          x->lambda = *std::min_element(ux.begin(), ux.end(), [&](const auto& l1, const auto& l2) {
            return std::abs(l1 - expected) < std::abs(l2 - expected);
          });
          x->g = x->lambda.real();
          samples.push_back(*x);
          return x;
        });
    if (r->status == RootStatus::evaluation_failed) r.reset();
    found.push_back(found_from(SpecialPointType::hopf, r, a, b, k, end_solve, evaluations));
  }
  return found;
}

// The end of an accepted segment from k to e (at arclength s_end): its special points, the
// point exactly at p_stop (or back at p_start after a fold) where the segment passes it, and
// the point recorded.
template <ContinuationProblem P>
auto ContinuationEngine<P>::finish_segment(Node& k, const Solve& end_solve, Node e, double s_end,
                                           std::optional<BranchEnd> pending, const std::string& pending_detail,
                                           const OnPoint& on_point, Branch<Point>& out) -> SegmentOutcome {
  add_spectrum(e);
  const double s_segment = s_end;
  set_path_error(k, e, s_end, s_segment);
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
    set_path_error(k, e, s_landed, s_segment);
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
    special_point_error(k, s_segment, f);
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

}  // namespace softpinch::analysis::detail
