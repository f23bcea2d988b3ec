// The balance N(X)ᵀ∇V(X) = 0: its relative residual, its exact linearisations, the rolling
// reactions (balance.hpp, MODEL.md §12), and the physical checks the equilibrium shares.
#include "softpinch/analysis/balance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/QR>

#include "softpinch/analysis/equilibrium_internal.hpp"
#include "softpinch/jet.hpp"

namespace softpinch::analysis {

namespace detail {

double smallest_margin(const Model& m, const Configuration<double>& X) {
  Workspace<double> ws;
  compute_positions(m, X, ws);
  const Margins mg = physical_margins(m, ws.geo);
  return *std::min_element(mg.value.begin(), mg.value.end());
}

std::string_view failed_condition(const Margins& mg) {
  for (int j = 0; j < kNumMargins; ++j)
    if (!(mg.value[j] > 0)) return status_name(Margins::status_of(j));
  return {};
}

std::string first_failed_condition(const Model& m, const Configuration<double>& X) {
  Workspace<double> ws;
  compute_positions(m, X, ws);
  const std::string_view failed = failed_condition(physical_margins(m, ws.geo));
  return failed.empty() ? "none" : std::string(failed);
}

MarginVector margin_scales(const Parameters& p) {
  MarginVector s;
  s << p.r1, p.r2, p.r1, p.r2, 0.5 * p.h, 0.5 * p.h, 0.5 * p.h, 0.5 * p.h, 0.5 * p.d, 0.5 * p.d, 0.5 * p.d, 0.5 * p.d,
      1.0, 1.0;
  return s;
}

TermGradients term_gradients(const Model& m, const Configuration<double>& X) {
  using J = Jet<kNv>;
  const Vec9<J> delta = jet_along<J>(Vec9<double>::Zero().eval(), Eigen::Matrix<double, kNv, kNv>::Identity().eval());
  const Eigen::Matrix<J, kNumTerms, 1> t = potential_terms(m, retract(X, delta));
  TermGradients grad;
  for (int i = 0; i < kNumTerms; ++i)
    for (int j = 0; j < kNv; ++j) grad(j, i) = t[i].der[j];
  return grad;
}

double balance_residual_of(const TermGradients& grad, const Mat95<double>& N) {
  const Vec5<double> r = N.transpose() * grad.rowwise().sum();
  double worst = 0;
  for (int a = 0; a < kNfree; ++a) {
    // Largest single contribution N_ja ∂_j V_t to r_a.
    const double s = (grad.cwiseAbs().transpose() * N.col(a).cwiseAbs().asDiagonal()).maxCoeff();
    const double rel = s > 0 ? std::abs(r[a]) / s : (r[a] == 0 ? 0.0 : std::numeric_limits<double>::infinity());
    worst = std::max(worst, rel);
  }
  return worst;
}

void potential_along_admissible(const Model& m, const Configuration<double>& X, const Mat95<double>& N,
                                AdmissibleLinearisation& out) {
  using J = Jet2<kNfree>;
  const J V = potential_terms(m, retract(X, jet_along<J>(Vec9<double>::Zero().eval(), N))).sum();
  for (int a = 0; a < kNfree; ++a) {
    out.r[a] = V.g[a];
    for (int b = 0; b <= a; ++b) out.NHN(a, b) = out.NHN(b, a) = V.h[J::index(a, b)];
  }
}

void balance_along_admissible(const Model& m, const Configuration<double>& X, const Mat95<double>& N,
                              const Vec9<double>& gradient, AdmissibleLinearisation& out) {
  Mat5 dN;  // (∇Vᵀ ∂_b N_a)_ab
  {
    using J = Jet<kNfree>;
    const Configuration<J> Y = retract(X, jet_along<J>(Vec9<double>::Zero().eval(), N));
    FingerKinematics<J> k;
    ContactGeometry<J> c;
    compute_finger_kinematics(m.p, Y.q, k);
    compute_contact_geometry(m.p, k, Y, c);
    const Mat95<J> NY = null_space_basis(m.p, k, c);
    for (int a = 0; a < kNfree; ++a)
      for (int b = 0; b < kNfree; ++b) {
        double sum = 0;
        for (int j = 0; j < kNv; ++j) sum += gradient[j] * NY(j, a).der[b];
        dN(a, b) = sum;
      }
  }
  const Vec3<double> g_theta = gradient.tail<3>();
  for (int a = 0; a < kNfree; ++a)
    for (int b = 0; b < kNfree; ++b) {
      const Vec3<double> na = N.block<3, 1>(6, a), nb = N.block<3, 1>(6, b);
      out.JN(a, b) = out.NHN(a, b) + dN(a, b) + 0.5 * g_theta.dot(nb.cross(na));
    }
}

}  // namespace detail

double balance_residual(const Model& m, const Configuration<double>& X) {
  return detail::balance_residual_of(detail::term_gradients(m, X), null_space_at(m, X));
}

AdmissibleLinearisation admissible_linearisation(const Model& m, const Configuration<double>& X) {
  AdmissibleLinearisation out;
  const Mat95<double> N = null_space_at(m, X);
  detail::potential_along_admissible(m, X, N, out);
  detail::balance_along_admissible(m, X, N, detail::term_gradients(m, X).rowwise().sum(), out);
  return out;
}

Vec4<double> rolling_reactions(const Model& m, const Configuration<double>& X) {
  Workspace<double> ws;
  compute_positions(m, X, ws);
  const Eigen::Matrix<double, 9, 4> At = ws.A.transpose();
  return At.colPivHouseholderQr().solve(potential_gradient(m, X));
}

BalanceLinearisation balance_linearisation(const Model& m, const Configuration<double>& X) {
  using detail::D2;
  // r_a(δ) = d/ds V(Y ⊞ s N_a(Y)) at s = 0 with Y = X ⊞ δ: outer dual layer δ_k, inner s.
  BalanceLinearisation out;
  const Configuration<D2> X2 = cast_configuration<D2>(X);
  for (int k = 0; k < kNv; ++k) {
    Vec9<D2> delta = Vec9<D2>::Zero();
    delta[k].der.val = 1;
    const Configuration<D2> Y = plus_configuration(X2, delta);
    Workspace<D2> ws;
    compute_finger_kinematics(m.p, Y.q, ws.kin);
    compute_contact_geometry(m.p, ws.kin, Y, ws.geo);
    const Mat95<D2> N = null_space_basis(m.p, ws.kin, ws.geo);
    D2 s;
    s.val.der = 1;
    for (int a = 0; a < kNfree; ++a) {
      const Vec9<D2> step = s * N.col(a);
      const D2 V = detail::potential_of(m, plus_configuration(Y, step));
      out.J(a, k) = V.der.der;
      if (k == 0) out.r[a] = V.val.der;
    }
  }
  return out;
}

}  // namespace softpinch::analysis
