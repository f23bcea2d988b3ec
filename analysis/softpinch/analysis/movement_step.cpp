// One minimising-movement step (movement_step.hpp, equilibrium.hpp): the step problem in
// the whitened coordinates, the points it is built from, the limits on τ, and the Newton
// solution of a step.
#include "softpinch/analysis/movement_step.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "softpinch/analysis/equilibrium_internal.hpp"
#include "softpinch/jet.hpp"

namespace softpinch::analysis {

using detail::D1;
using detail::D2;
using detail::Mat5;

namespace {

// Gauss–Legendre nodes and weights on [0, 1], 6 points (exact for degree 11).
constexpr double kGaussNodes[6] = {0.033765242898423975, 0.1693953067668677, 0.38069040695840151,
                                   0.61930959304159849, 0.83060469323313235, 0.96623475710157603};
constexpr double kGaussWeights[6] = {0.085662246189585248, 0.1803807865240693, 0.23395696728634552,
                                     0.23395696728634552, 0.1803807865240693, 0.085662246189585248};

template <class S>
void evaluate_step(const MovementStep& st, const Eigen::Matrix<S, 5, 1>& eta, S& f, Eigen::Matrix<S, kNumMargins, 1>& g) {
  const Vec9<S> delta = st.B.cast<S>() * eta;
  S V;
  detail::potential_and_margins(*st.model, retract(st.X, delta), V, g);
  f = (V - st.V0) / st.energy_scale + 0.5 * eta.squaredNorm();
  for (int j = 0; j < kNumMargins; ++j) g[j] = g[j] / st.margin_scale[j];
}

}  // namespace

// ---- The step problem ---------------------------------------------------------------------

Configuration<double> MovementStep::configuration(const Vec& eta) const {
  return detail::normalised(retract(X, Vec9<double>(B * eta)));
}

double MovementStep::objective(const Vec& eta) const {
  // V(X ⊞ Bη) − V(X) as ∫₀¹ d/ds V(X ⊞ s Bη) ds (Gauss–Legendre): the difference of two
  // values of V would lose the step's energy to rounding once steps are small.
  const Vec9<double> delta = B * eta;
  double dV = 0;
  for (int i = 0; i < 6; ++i) {
    Vec9<D1> d;
    for (int j = 0; j < kNv; ++j) d[j] = D1(kGaussNodes[i] * delta[j], delta[j]);
    dV += kGaussWeights[i] * detail::potential_of(*model, retract(X, d)).der;
  }
  return dV / energy_scale + 0.5 * eta.squaredNorm();
}

MovementStep::Con MovementStep::constraints(const Vec& eta) const {
  double f;
  Con g;
  evaluate_step(*this, eta, f, g);
  return g;
}

void MovementStep::first_derivatives(const Vec& eta, Vec& grad, Eigen::Matrix<double, kNumMargins, 5>& jac) const {
  for (int j = 0; j < n; ++j) {
    Eigen::Matrix<D1, 5, 1> e = eta.cast<D1>();
    e[j].der = 1;
    D1 f;
    Eigen::Matrix<D1, kNumMargins, 1> g;
    evaluate_step(*this, e, f, g);
    grad[j] = f.der;
    for (int i = 0; i < m; ++i) jac(i, j) = g[i].der;
  }
}

Eigen::Matrix<double, 5, 5> MovementStep::lagrangian_hessian(const Vec& eta, double sigma, const Con& mu) const {
  Eigen::Matrix<double, 5, 5> H;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j <= i; ++j) {
      Eigen::Matrix<D2, 5, 1> e = eta.cast<D2>();
      e[i].val.der = 1;
      e[j].der.val = 1;
      D2 f;
      Eigen::Matrix<D2, kNumMargins, 1> g;
      evaluate_step(*this, e, f, g);
      double h = sigma * f.der.der;
      for (int k = 0; k < m; ++k) h += mu[k] * g[k].der.der;
      H(i, j) = H(j, i) = h;
    }
  }
  return H;
}

MovementStep make_movement_step(const Model& m, const Configuration<double>& X, double tau,
                                const EquilibriumOptions& opt) {
  // The same point and whitening as the Newton path's, with ∇V from potential_gradient: the
  // reference's own gradient, which need not equal the sum of the term gradients to the bit.
  detail::MovementPoint pt;
  pt.X = detail::normalised(X);
  pt.N = null_space_at(m, pt.X);
  pt.gradient = potential_gradient(m, pt.X);
  detail::prepare_metric(m, pt, opt);
  if (!pt.metric_ok) throw std::runtime_error("equilibrium: the metric NᵀGN is not positive definite");
  return detail::movement_step_at(m, pt, tau, detail::scaling(pt, tau));
}

std::unique_ptr<StepSolver> make_step_solver(const EquilibriumOptions& opt) {
  return opt.solver == EquilibriumSolver::nlopt ? make_nlopt_step_solver(opt) : make_ipopt_step_solver(opt);
}

namespace detail {

// ---- The point of the movement and the step's whitening -----------------------------------

MovementPoint make_point(const Model& m, const Configuration<double>& X) {
  MovementPoint pt;
  pt.X = normalised(X);
  pt.N = null_space_at(m, pt.X);
  const TermGradients grad = term_gradients(m, pt.X);
  pt.residual = balance_residual_of(grad, pt.N);
  pt.gradient = grad.rowwise().sum();
  return pt;
}

void prepare_metric(const Model& m, MovementPoint& pt, const EquilibriumOptions& opt) {
  pt.prepared = true;
  Eigen::Matrix<double, 9, 9> G = damping_metric(m, pt.X);
  G.diagonal() += opt.mass_shift * mass_diagonal_at(m, pt.X);
  pt.metric.compute(pt.N.transpose() * G * pt.N);
  pt.metric_ok = pt.metric.info() == Eigen::Success;
  if (!pt.metric_ok) return;
  pt.r = pt.N.transpose() * pt.gradient;
  pt.e = pt.r.dot(pt.metric.solve(pt.r));
  const Mat5 Lt = pt.metric.matrixU();
  pt.LinvT = Lt.triangularView<Eigen::Upper>().solve(Mat5::Identity());
}

void prepare_point(const Model& m, MovementPoint& pt, const EquilibriumOptions& opt) {
  prepare_metric(m, pt, opt);
  if (pt.metric_ok) potential_along_admissible(m, pt.X, pt.N, pt.lin);
}

StepScaling scaling(const MovementPoint& pt, double tau) {
  StepScaling sc;
  sc.energy = std::max(tau * pt.e, 1e-300);
  sc.W = std::sqrt(tau * sc.energy) * pt.LinvT;
  sc.B = pt.N * sc.W;
  return sc;
}

MovementStep movement_step_at(const Model& m, const MovementPoint& pt, double tau, const StepScaling& sc) {
  MovementStep st;
  st.model = &m;
  st.X = pt.X;
  st.tau = tau;
  st.W = sc.W;
  st.B = sc.B;
  st.V0 = potential_at(m, pt.X);
  st.energy_scale = sc.energy;
  st.margin_scale = margin_scales(m.p);
  return st;
}

// ---- Limits on τ ----------------------------------------------------------------------------

namespace {

// ∇²f at η = 0 from the point's Nᵀ H N: I + Wᵀ(NᵀHN)W/E_k.
Mat5 hessian_at_zero(const MovementPoint& pt, const StepScaling& sc) {
  return Mat5::Identity() + sc.W.transpose() * pt.lin.NHN * sc.W / sc.energy;
}

// In the whitened coordinates the step objective's Hessian at η = 0 is I + τ K and the
// balance moves by τ Â η, K and Â independent of τ; the linearised step map of the scaled
// residual is M(τ) = I − τ Â (I + τ K)⁻¹. Wanted: λ_min(I + τ K) ≥ min_curvature and every
// eigenvalue μ of M(τ) in |μ − ½| ≤ ½ (as 1/(1 + τλ), Re λ > 0, is for implicit Euler on a
// stable linear flow); the second only where some τ' > 0 achieves it.
bool contracting_at(const Mat5& A, const Mat5& K, double t) {
  const Mat5 M = Mat5::Identity() - t * A * (Mat5::Identity() + t * K).inverse();
  const Eigen::Matrix<std::complex<double>, 5, 1> mu = Eigen::EigenSolver<Mat5>(M, false).eigenvalues();
  for (int i = 0; i < 5; ++i)
    if (std::abs(mu[i] - 0.5) > 0.5 + 1e-9) return false;
  return true;
}

}  // namespace

double limit_tau(const Model& m, const MovementStep& st, const EquilibriumOptions& opt, bool contraction) {
  const double tau = st.tau;
  const Mat5 H0 = st.lagrangian_hessian(MovementStep::Vec::Zero(), 1.0, MovementStep::Con::Zero());
  const Mat5 K = (H0 - Mat5::Identity()) / tau;
  const BalanceLinearisation lin = balance_linearisation(m, st.X);
  const Mat5 A = st.W.transpose() * lin.J * st.B / (tau * st.energy_scale);
  auto convex = [&](double t) {
    return Eigen::SelfAdjointEigenSolver<Mat5>(Mat5(Mat5::Identity() + t * K)).eigenvalues().minCoeff() >=
           opt.min_curvature;
  };
  double t = tau;
  for (int i = 0; i < 60 && !convex(t); ++i) t *= 0.5;
  if (!contraction) return t;
  double c = t;
  for (int i = 0; i < 60 && !contracting_at(A, K, c); ++i) c *= 0.5;
  return contracting_at(A, K, c) ? c : t;
}

// λ_min(I + tK) = 1 + t λ_min(K) for t > 0.
double limit_tau_at(const Model& m, MovementPoint& pt, double tau, const EquilibriumOptions& opt, bool contraction) {
  const StepScaling sc = scaling(pt, tau);
  const Mat5 K = (hessian_at_zero(pt, sc) - Mat5::Identity()) / tau;
  const double kappa = Eigen::SelfAdjointEigenSolver<Mat5>(K, Eigen::EigenvaluesOnly).eigenvalues()[0];
  auto convex = [&](double t) { return 1.0 + t * kappa >= opt.min_curvature; };
  double t = tau;
  for (int i = 0; i < 60 && !convex(t); ++i) t *= 0.5;
  if (!contraction) return t;
  if (!pt.have_JN) {
    balance_along_admissible(m, pt.X, pt.N, pt.gradient, pt.lin);
    pt.have_JN = true;
  }
  const Mat5 A = sc.W.transpose() * pt.lin.JN * sc.W / (tau * sc.energy);
  double c = t;
  bool ok = contracting_at(A, K, c);
  for (int i = 0; i < 60 && !ok; ++i) {
    c *= 0.5;
    ok = contracting_at(A, K, c);
  }
  return ok ? c : t;
}

// ---- Solving a step -------------------------------------------------------------------------

double refine_interior(const MovementStep& st, MovementStep::Vec& eta, double tol) {
  MovementStep::Vec grad;
  Eigen::Matrix<double, kNumMargins, 5> jac;
  st.first_derivatives(eta, grad, jac);
  double norm = grad.norm();
  for (int i = 0; i < 2 && norm > tol; ++i) {
    const Mat5 H = st.lagrangian_hessian(eta, 1.0, MovementStep::Con::Zero());
    const Eigen::LLT<Mat5> llt(H);
    if (llt.info() != Eigen::Success) break;
    const MovementStep::Vec trial = eta - llt.solve(grad);
    if (!((st.constraints(trial).array() > 1e-8).all())) break;
    MovementStep::Vec g2;
    st.first_derivatives(trial, g2, jac);
    if (!(g2.norm() < norm)) break;
    eta = trial;
    grad = g2;
    norm = g2.norm();
  }
  return norm;
}

namespace {

// ∇f(η) and the scaled margins at X ⊞ Bη: one Jet<5> pass through V and the margins.
void step_gradient(const Model& m, const MovementPoint& pt, const StepScaling& sc, const MarginVector& margin_scale,
                   const Vec5<double>& eta, Vec5<double>& grad, MarginVector& margins) {
  using J = Jet<kNfree>;
  const Configuration<J> Y = retract(pt.X, jet_along<J>(Vec9<double>(sc.B * eta), sc.B));
  FingerKinematics<J> k;
  ContactGeometry<J> c;
  compute_finger_kinematics(m.p, Y.q, k);
  compute_contact_geometry(m.p, k, Y, c);
  const J V = potential_terms(m, Y, k, c).sum();
  for (int a = 0; a < kNfree; ++a) grad[a] = V.der[a] / sc.energy + eta[a];
  const Eigen::Matrix<J, kNumMargins, 1> g = contact_margins(m.p, c);
  for (int j = 0; j < kNumMargins; ++j) margins[j] = g[j].val / margin_scale[j];
}

// ∇²f(η): one Jet2<5> pass through V.
Mat5 step_hessian(const Model& m, const MovementPoint& pt, const StepScaling& sc, const Vec5<double>& eta) {
  using J = Jet2<kNfree>;
  const J V = potential_terms(m, retract(pt.X, jet_along<J>(Vec9<double>(sc.B * eta), sc.B))).sum();
  Mat5 H;
  for (int a = 0; a < kNfree; ++a)
    for (int b = 0; b <= a; ++b) H(a, b) = H(b, a) = V.h[J::index(a, b)] / sc.energy;
  return H + Mat5::Identity();
}

}  // namespace

// The exact Hessian at η = 0, refreshed where |∇f| falls by less than newton_refresh in an
// iteration (or not at all), until |∇f| ≤ subproblem_tolerance (where the reference's
// refine_interior stops) or it stops falling with a fresh Hessian (its rounding floor).
NewtonSolution newton_step(const Model& m, const MovementPoint& pt, const StepScaling& sc,
                           const EquilibriumOptions& opt) {
  NewtonSolution out;
  const MarginVector margin_scale = margin_scales(m.p);
  const double stop = opt.subproblem_tolerance;
  Vec5<double> eta = Vec5<double>::Zero();
  Vec5<double> grad = sc.W.transpose() * pt.r / sc.energy;  // ∇f(0) = Bᵀ∇V/E
  MarginVector margins;
  bool have_margins = false;
  double norm = grad.norm();
  Eigen::LLT<Mat5> llt(hessian_at_zero(pt, sc));
  bool fresh = true;  // llt factors the Hessian at η
  while (llt.info() == Eigen::Success && norm > stop && out.evaluations < opt.newton_max_iterations) {
    const Vec5<double> trial = eta - llt.solve(grad);
    Vec5<double> g2;
    MarginVector m2;
    step_gradient(m, pt, sc, margin_scale, trial, g2, m2);
    ++out.evaluations;
    const double n2 = g2.norm();
    if (!(n2 < norm)) {
      if (fresh) break;  // the rounding floor
      llt.compute(step_hessian(m, pt, sc, eta));
      ++out.hessians;
      fresh = true;
      continue;
    }
    const bool slow = n2 > opt.newton_refresh * norm;
    eta = trial;
    grad = g2;
    norm = n2;
    margins = m2;
    have_margins = true;
    fresh = false;
    if (slow && norm > stop) {
      llt.compute(step_hessian(m, pt, sc, eta));
      ++out.hessians;
      fresh = true;
    }
  }
  if (!have_margins) step_gradient(m, pt, sc, margin_scale, eta, grad, margins);
  out.eta = eta;
  out.grad_norm = norm;
  out.ok = eta.allFinite() && norm <= opt.subproblem_accept && margins.minCoeff() >= opt.newton_margin;
  return out;
}

double scaled_size(const Vec9<double>& delta, double length_scale) {
  return std::max({delta.head<3>().cwiseAbs().maxCoeff(), delta.segment<3>(3).cwiseAbs().maxCoeff() / length_scale,
                   delta.tail<3>().cwiseAbs().maxCoeff()});
}

}  // namespace detail

}  // namespace softpinch::analysis
