// The continuation's corrector: Newton on a step's equations within its phase conditions,
// and the evaluation of a solved point (continuation.hpp: the step's equations and the
// phase conditions). Included by continuation.hxx, not on its own.
#pragma once

#include <cmath>
#include <exception>
#include <optional>
#include <string>

#include "softpinch/analysis/continuation.hpp"

namespace softpinch::analysis::detail {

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
  throw_if_stop_requested();  // ends the branch as interrupted (continue_branch), not this solve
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

// Newton on the step's equations; an exception of the problem passes to solve, which fails
// the solve with its message.
template <ContinuationProblem P>
auto ContinuationEngine<P>::newton(const Node& k, const Eigen::MatrixXd& T, const Target& target,
                                   Eigen::VectorXd y) const -> Solve {
  Solve out;
  out.T = T;
  const Eigen::VectorXd& t = k.point.tangent;
  if (target.fixed_p) y[n_] = (target.p - k.point.p) / sigma_;
  double previous_update = std::numeric_limits<double>::infinity();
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
      out.detail = "corrector stopped contracting (update " + format_digits(update, 6) + ")";
      return out;
    }
    previous_update = update;
  }
  out.detail = "corrector did not converge in " + std::to_string(opt_.max_newton) + " iterations";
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


}  // namespace softpinch::analysis::detail
