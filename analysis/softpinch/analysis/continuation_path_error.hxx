// The continuation's path error: step doubling on a step, its accumulation along the branch,
// and the error it gives a special point (continuation.hpp, "Path error" and "A special
// point's error"). Included by continuation.hxx, not on its own.
#pragma once

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <optional>
#include <stdexcept>
#include <vector>

#include "softpinch/analysis/continuation.hpp"

namespace softpinch::analysis::detail {

template <ContinuationProblem P>
bool ContinuationEngine<P>::has_difference() const {
  return requires(const P& q, const Point& a) {
    { q.difference(a, a) } -> std::convertible_to<Eigen::VectorXd>;
  };
}

template <ContinuationProblem P>
Eigen::VectorXd ContinuationEngine<P>::difference(const Point& base, const Point& X) const {
  if constexpr (requires(const P& q, const Point& a) {
                  { q.difference(a, a) } -> std::convertible_to<Eigen::VectorXd>;
                }) {
    return problem_.difference(base, X);
  } else {
    throw std::logic_error("the problem has no difference(base, X)");
  }
}

// e of the step from k to END at arclength s: END against two steps of s/2, (one − two) over
// 1 − 2^(1−q), its part along T_END (a shift along the curve) taken out; nullopt when a half
// step fails or the estimate is not finite.
template <ContinuationProblem P>
auto ContinuationEngine<P>::local_error(const Node& k, const Solve& end, double s, const Eigen::VectorXd& t_end)
    -> std::optional<Eigen::VectorXd> {
  const Solve h = solve(k, Target{false, 0.5 * s, 0}, Eigen::VectorXd(0.5 * end.y));
  if (!h.ok) return std::nullopt;
  const Node half = evaluate(h.X, h.p, &k.point.tangent, h.iterations, 0.5 * s);
  const Solve two = solve(half, Target{false, 0.5 * s, 0}, Eigen::VectorXd(0.5 * s * half.point.tangent));
  if (!two.ok) return std::nullopt;
  Eigen::VectorXd d(n_ + 1);
  d.head(n_) = difference(end.X, two.X).cwiseQuotient(W_);
  d[n_] = (two.p - end.p) / sigma_;
  d -= t_end.dot(d) * t_end;
  const Eigen::VectorXd e = -d / (1 - std::pow(2.0, 1 - order_));
  if (!e.allFinite()) return std::nullopt;
  return e;
}

// segment_error_ and segment_carried_ of the step from k to END at arclength s; false when
// one of their steps fails.
template <ContinuationProblem P>
bool ContinuationEngine<P>::estimate_segment(const Node& k, const Solve& end, double s, const Eigen::VectorXd& t_end) {
  std::optional<Eigen::VectorXd> e = local_error(k, end, s, t_end);
  if (!e) return false;
  std::optional<Eigen::VectorXd> c = transported(k, end, s, t_end);
  if (!c) return false;
  segment_error_ = std::move(*e);
  segment_carried_ = std::move(*c);
  return true;
}

// E_k carried through the step (DΦ E_k): the same step from k's point moved by −f E_k towards
// the continuous curve, against END, over f; f ≥ 1 keeps rounding small against the move.
// nullopt when the moved step fails.
template <ContinuationProblem P>
auto ContinuationEngine<P>::transported(const Node& k, const Solve& end, double s, const Eigen::VectorXd& t_end)
    -> std::optional<Eigen::VectorXd> {
  const Eigen::VectorXd& E = k.point.path_error_vector;
  const double norm = E.lpNorm<Eigen::Infinity>();
  if (norm == 0) return E;
  const double factor = std::max(1.0, 1e-6 / norm);
  const Eigen::VectorXd shift = -factor * E;
  const Node moved = evaluate(point_at(k, shift), p_at(k, shift), &k.point.tangent, 0, 0);
  const Solve m = solve(moved, Target{false, s, 0}, Eigen::VectorXd(s * moved.point.tangent));
  if (!m.ok) return std::nullopt;
  Eigen::VectorXd d(n_ + 1);
  d.head(n_) = difference(end.X, m.X).cwiseQuotient(W_);
  d[n_] = (m.p - end.p) / sigma_;
  d -= t_end.dot(d) * t_end;
  const Eigen::VectorXd carried = -d / factor;
  if (!carried.allFinite()) return std::nullopt;
  return carried;
}

// ‖e‖∞ over the step's share of the tolerance, path_tolerance · s / (2L): half of it, for
// what the path makes of the errors before.
template <ContinuationProblem P>
double ContinuationEngine<P>::path_ratio(const Eigen::VectorXd& e, double s) const {
  return e.lpNorm<Eigen::Infinity>() / (0.5 * opt_.path_tolerance * s / path_length_);
}

// E at arclength s of the segment from k whose end (at S_END) has the carried E_k and the
// step's error of segment_carried_ and segment_error_: the one linear in s, the other as s^q.
template <ContinuationProblem P>
Eigen::VectorXd ContinuationEngine<P>::segment_path_error(const Node& k, double s, double s_end) const {
  const double f = s_end > 0 ? std::clamp(s / s_end, 0.0, 1.0) : 1.0;
  return k.point.path_error_vector + f * (segment_carried_ - k.point.path_error_vector) +
         std::pow(f, order_) * segment_error_;
}

template <ContinuationProblem P>
bool ContinuationEngine<P>::segment_has_error(const Node& k) const {
  return estimate_ && k.point.path_error_vector.size() == n_ + 1 && segment_error_.size() == n_ + 1 &&
         segment_carried_.size() == n_ + 1;
}

// E at E's point, at arclength s of the segment from k (segment_path_error).
template <ContinuationProblem P>
void ContinuationEngine<P>::set_path_error(const Node& k, Node& e, double s, double s_end) const {
  BranchPoint<Point>& bp = e.point;
  if (n_ == m_) {
    bp.path_error_vector = Eigen::VectorXd::Zero(n_ + 1);
    bp.path_error = 0;
    return;
  }
  if (!segment_has_error(k)) return;
  Eigen::VectorXd E = segment_path_error(k, s, s_end);
  E -= bp.tangent.dot(E) * bp.tangent;
  const double f = s_end > 0 ? std::clamp(s / s_end, 0.0, 1.0) : 1.0;
  bp.path_error_step = std::pow(f, order_) * segment_error_;
  bp.path_error = E.lpNorm<Eigen::Infinity>();
  bp.path_error_vector = std::move(E);
}

// F's error in p (header "A special point's error") and whether it is refined.
template <ContinuationProblem P>
void ContinuationEngine<P>::special_point_error(const Node& k, double s_end, Found& f) const {
  SpecialPoint<Point>& sp = f.point;
  const double width = sp.precision * std::max(std::abs(sp.p), sigma_);
  sp.refined = false;
  if (n_ == m_) {
    sp.path_error = 0;
    sp.error = width;
    sp.refined = sp.located;
    return;
  }
  if (!segment_has_error(k)) return;
  const Eigen::VectorXd E = segment_path_error(k, f.s, s_end);
  sp.path_error = E.lpNorm<Eigen::Infinity>();
  if (!(sp.path_error >= 0)) return;
  // Towards the continuous curve by f E, f ≥ 1 so that the spectrum's rounding stays small.
  const double factor = sp.path_error > 0 ? std::max(1.0, 1e-6 / sp.path_error) : 1.0;
  const Eigen::VectorXd shift = -factor * E;
  double dp = sigma_ * shift[n_];
  if (sp.type == SpecialPointType::hopf && sp.path_error > 0) {
    try {
      const Point Z = problem_.retract(sp.X, Eigen::VectorXd(W_.cwiseProduct(shift.head(n_))));
      const SpectrumSplit sz = split_spectrum(problem_.spectrum(Z, sp.p + dp), n_ - m_, opt_.zero_tolerance);
      const std::vector<std::complex<double>> uz = upper_half(sz.nonzero, sz.max_modulus);
      if (uz.empty()) return;
      const std::complex<double> lz = *std::min_element(uz.begin(), uz.end(), [&](const auto& a, const auto& b) {
        return std::abs(a - sp.eigenvalue) < std::abs(b - sp.eigenvalue);
      });
      dp -= (lz.real() - sp.eigenvalue.real()) * f.dp_dg;
    } catch (...) {
      return;  // no spectrum at the shifted point: the error stays unknown
    }
  }
  // Twice the first-order estimate, for the terms it leaves out (the tests hold the whole
  // between the distance to finer runs and ten times it).
  sp.error = 2 * std::abs(dp) / factor + width;
  sp.refined = sp.located && sp.path_error <= opt_.path_tolerance;
}

}  // namespace softpinch::analysis::detail
