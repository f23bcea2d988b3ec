// Equilibria: the minimising movement, the Newton polish, the balance residual and the
// rolling reactions (equilibrium.hpp, MODEL.md §12). The sub-problem solvers live in
// equilibrium_ipopt.cpp and equilibrium_nlopt.cpp.
#include "softpinch/analysis/equilibrium.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>

#include "softpinch/analysis/jet.hpp"

namespace softpinch::analysis {

std::string_view solver_name(EquilibriumSolver s) {
  switch (s) {
    case EquilibriumSolver::ipopt: return "ipopt";
    case EquilibriumSolver::nlopt: return "nlopt";
  }
  return "unknown";
}

EquilibriumSolver parse_solver(std::string_view name) {
  if (name == "ipopt") return EquilibriumSolver::ipopt;
  if (name == "nlopt") return EquilibriumSolver::nlopt;
  throw std::invalid_argument("unknown equilibrium solver '" + std::string(name) + "' (allowed: ipopt, nlopt)");
}

std::string_view equilibrium_status_name(EquilibriumStatus s) {
  switch (s) {
    case EquilibriumStatus::converged: return "converged";
    case EquilibriumStatus::not_converged: return "not_converged";
    case EquilibriumStatus::failed: return "failed";
  }
  return "unknown";
}

std::string_view equilibrium_failure_name(EquilibriumFailure f) {
  switch (f) {
    case EquilibriumFailure::none: return "none";
    case EquilibriumFailure::starting_point_not_physical: return "starting_point_not_physical";
    case EquilibriumFailure::metric_not_positive_definite: return "metric_not_positive_definite";
    case EquilibriumFailure::step_not_solved: return "step_not_solved";
    case EquilibriumFailure::step_too_long: return "step_too_long";
    case EquilibriumFailure::rest_point_not_physical: return "rest_point_not_physical";
    case EquilibriumFailure::internal_error: return "internal_error";
  }
  return "unknown";
}

std::unique_ptr<StepSolver> make_step_solver(const EquilibriumOptions& opt) {
  return opt.solver == EquilibriumSolver::nlopt ? make_nlopt_step_solver(opt) : make_ipopt_step_solver(opt);
}

namespace {

using D1 = Dual<double>;
using D2 = Dual<Dual<double>>;
using Mat5 = Eigen::Matrix<double, 5, 5>;
using TermGradients = Eigen::Matrix<double, kNv, kNumTerms>;  // ∇V_t, one column per term

template <class S>
S potential_of(const Model& m, const Configuration<S>& Y) {
  Workspace<S> ws;
  compute_finger_kinematics(m.p, Y.q, ws.kin);
  compute_contact_geometry(m.p, ws.kin, Y, ws.geo);
  return potential_energy(m, Y, ws);
}

template <class S>
void potential_and_margins(const Model& m, const Configuration<S>& Y, S& V, Eigen::Matrix<S, 14, 1>& g) {
  Workspace<S> ws;
  compute_finger_kinematics(m.p, Y.q, ws.kin);
  compute_contact_geometry(m.p, ws.kin, Y, ws.geo);
  V = potential_energy(m, Y, ws);
  g = margins_of(m, ws.geo);
}

Configuration<double> normalised(Configuration<double> X) {
  X.quat.normalize();
  return X;
}

// The smallest margin of the physical conditions of §4 (≤ 0: some condition fails).
double smallest_margin(const Model& m, const Configuration<double>& X) {
  Workspace<double> ws;
  compute_positions(m, X, ws);
  const Margins mg = physical_margins(m, ws.geo);
  return *std::min_element(mg.value.begin(), mg.value.end());
}

std::string first_failed_condition(const Model& m, const Configuration<double>& X) {
  Workspace<double> ws;
  compute_positions(m, X, ws);
  const Margins mg = physical_margins(m, ws.geo);
  for (int j = 0; j < kNumMargins; ++j)
    if (!(mg.value[j] > 0)) return std::string(status_name(Margins::status_of(j)));
  return "none";
}

// The natural sizes of the 14 margins (r_i, h/2, d/2, 1): the step's constraints are the
// margins divided by them.
Eigen::Matrix<double, 14, 1> margin_scales(const Parameters& p) {
  Eigen::Matrix<double, 14, 1> s;
  s << p.r1, p.r2, p.r1, p.r2, 0.5 * p.h, 0.5 * p.h, 0.5 * p.h, 0.5 * p.h, 0.5 * p.d, 0.5 * p.d, 0.5 * p.d, 0.5 * p.d,
      1.0, 1.0;
  return s;
}

// ∇V_t of every term in velocity coordinates at X: one pass of Jet<9>, equal to the bit to
// one Dual<double> pass per coordinate.
TermGradients term_gradients(const Model& m, const Configuration<double>& X) {
  using J = Jet<kNv>;
  Vec9<J> delta;
  for (int j = 0; j < kNv; ++j) {
    delta[j] = J(0.0);
    delta[j].der[j] = 1;
  }
  const Eigen::Matrix<J, kNumTerms, 1> t = potential_terms(m, retract(X, delta));
  TermGradients grad;
  for (int i = 0; i < kNumTerms; ++i)
    for (int j = 0; j < kNv; ++j) grad(j, i) = t[i].der[j];
  return grad;
}

// balance_residual (equilibrium.hpp) from the term gradients and N at X.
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

// admissible_linearisation's r and Nᵀ H N, from V(X ⊞ N ξ) to second order in ξ.
void potential_along_admissible(const Model& m, const Configuration<double>& X, const Mat95<double>& N,
                                AdmissibleLinearisation& out) {
  using J = Jet2<kNfree>;
  Vec9<J> delta;
  for (int j = 0; j < kNv; ++j) {
    delta[j] = J(0.0);
    for (int a = 0; a < kNfree; ++a) delta[j].g[a] = N(j, a);
  }
  const J V = potential_terms(m, retract(X, delta)).sum();
  for (int a = 0; a < kNfree; ++a) {
    out.r[a] = V.g[a];
    for (int b = 0; b <= a; ++b) out.NHN(a, b) = out.NHN(b, a) = V.h[J::index(a, b)];
  }
}

// admissible_linearisation's J N from its Nᵀ H N, with N and ∇V at X given.
void balance_along_admissible(const Model& m, const Configuration<double>& X, const Mat95<double>& N,
                              const Vec9<double>& gradient, AdmissibleLinearisation& out) {
  Mat5 dN;  // (∇Vᵀ ∂_b N_a)_ab
  {
    using J = Jet<kNfree>;
    Vec9<J> delta;
    for (int j = 0; j < kNv; ++j) {
      delta[j] = J(0.0);
      for (int b = 0; b < kNfree; ++b) delta[j].der[b] = N(j, b);
    }
    const Configuration<J> Y = retract(X, delta);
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

// Gauss–Legendre nodes and weights on [0, 1], 6 points (exact for degree 11).
constexpr double kGaussNodes[6] = {0.033765242898423975, 0.1693953067668677, 0.38069040695840151,
                                   0.61930959304159849, 0.83060469323313235, 0.96623475710157603};
constexpr double kGaussWeights[6] = {0.085662246189585248, 0.1803807865240693, 0.23395696728634552,
                                     0.23395696728634552, 0.1803807865240693, 0.085662246189585248};

}  // namespace

// ---- Balance residual and reactions -------------------------------------------------------

double balance_residual(const Model& m, const Configuration<double>& X) {
  return balance_residual_of(term_gradients(m, X), null_space_at(m, X));
}

AdmissibleLinearisation admissible_linearisation(const Model& m, const Configuration<double>& X) {
  AdmissibleLinearisation out;
  const Mat95<double> N = null_space_at(m, X);
  potential_along_admissible(m, X, N, out);
  balance_along_admissible(m, X, N, term_gradients(m, X).rowwise().sum(), out);
  return out;
}

Vec4<double> rolling_reactions(const Model& m, const Configuration<double>& X) {
  Workspace<double> ws;
  compute_positions(m, X, ws);
  const Eigen::Matrix<double, 9, 4> At = ws.A.transpose();
  return At.colPivHouseholderQr().solve(potential_gradient(m, X));
}

BalanceLinearisation balance_linearisation(const Model& m, const Configuration<double>& X) {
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
      const D2 V = potential_of(m, plus_configuration(Y, step));
      out.J(a, k) = V.der.der;
      if (k == 0) out.r[a] = V.val.der;
    }
  }
  return out;
}

// ---- One minimising-movement step ---------------------------------------------------------

namespace {

template <class S>
void evaluate_step(const MovementStep& st, const Eigen::Matrix<S, 5, 1>& eta, S& f, Eigen::Matrix<S, 14, 1>& g) {
  const Vec9<S> delta = st.B.cast<S>() * eta;
  S V;
  potential_and_margins(*st.model, retract(st.X, delta), V, g);
  f = (V - st.V0) / st.energy_scale + 0.5 * eta.squaredNorm();
  for (int j = 0; j < 14; ++j) g[j] = g[j] / st.margin_scale[j];
}

}  // namespace

Configuration<double> MovementStep::configuration(const Vec& eta) const {
  return normalised(retract(X, Vec9<double>(B * eta)));
}

double MovementStep::objective(const Vec& eta) const {
  // V(X ⊞ Bη) − V(X) as ∫₀¹ d/ds V(X ⊞ s Bη) ds (Gauss–Legendre): the difference of two
  // values of V would lose the step's energy to rounding once steps are small.
  const Vec9<double> delta = B * eta;
  double dV = 0;
  for (int i = 0; i < 6; ++i) {
    Vec9<D1> d;
    for (int j = 0; j < kNv; ++j) d[j] = D1(kGaussNodes[i] * delta[j], delta[j]);
    dV += kGaussWeights[i] * potential_of(*model, retract(X, d)).der;
  }
  return dV / energy_scale + 0.5 * eta.squaredNorm();
}

MovementStep::Con MovementStep::constraints(const Vec& eta) const {
  double f;
  Con g;
  evaluate_step(*this, eta, f, g);
  return g;
}

void MovementStep::first_derivatives(const Vec& eta, Vec& grad, Eigen::Matrix<double, 14, 5>& jac) const {
  for (int j = 0; j < n; ++j) {
    Eigen::Matrix<D1, 5, 1> e = eta.cast<D1>();
    e[j].der = 1;
    D1 f;
    Eigen::Matrix<D1, 14, 1> g;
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
      Eigen::Matrix<D2, 14, 1> g;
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
  MovementStep st;
  st.model = &m;
  st.X = normalised(X);
  st.tau = tau;
  const Mat95<double> N = null_space_at(m, st.X);
  Eigen::Matrix<double, 9, 9> G = damping_metric(m, st.X);
  G.diagonal() += opt.mass_shift * mass_diagonal_at(m, st.X);
  const Eigen::Matrix<double, 5, 5> Gr = N.transpose() * G * N;
  const Eigen::LLT<Eigen::Matrix<double, 5, 5>> llt(Gr);
  if (llt.info() != Eigen::Success) throw std::runtime_error("equilibrium: the metric NᵀGN is not positive definite");
  const Vec5<double> r = N.transpose() * potential_gradient(m, st.X);
  st.energy_scale = std::max(tau * r.dot(llt.solve(r)), 1e-300);
  const Eigen::Matrix<double, 5, 5> Lt = llt.matrixU();
  const Eigen::Matrix<double, 5, 5> LinvT = Lt.triangularView<Eigen::Upper>().solve(Eigen::Matrix<double, 5, 5>::Identity());
  st.W = std::sqrt(tau * st.energy_scale) * LinvT;
  st.B = N * st.W;
  st.V0 = potential_at(m, st.X);
  st.margin_scale = margin_scales(m.p);
  return st;
}

// ---- Polish and the movement --------------------------------------------------------------

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Newton on N(X)ᵀ∇V(X) = 0: admissible steps δ = −N (J N)⁻¹ r while they converge, then
// minimum-norm steps δ = −J⁺ r until the residual stops falling. Returns the steps taken.
int polish(const Model& m, Configuration<double>& X, double& residual, const EquilibriumOptions& opt,
           std::string& note) {
  residual = balance_residual(m, X);
  int it = 0;
  bool admissible = true;
  while (it < opt.polish_max_iterations && residual > opt.polish_tolerance) {
    const BalanceLinearisation lin = balance_linearisation(m, X);
    Vec9<double> delta;
    if (admissible) {
      const Mat95<double> N = null_space_at(m, X);
      const Eigen::Matrix<double, 5, 5> JN = lin.J * N;
      delta = N * JN.partialPivLu().solve(Vec5<double>(-lin.r));
    } else {
      delta = lin.J.completeOrthogonalDecomposition().solve(Vec5<double>(-lin.r));
    }
    const Configuration<double> Xn = normalised(retract(X, delta));
    const bool physical = smallest_margin(m, Xn) > 0;
    const double rn = physical ? balance_residual(m, Xn) : std::numeric_limits<double>::infinity();
    if (!(rn < residual)) {
      if (admissible) {  // rounding (or no convergence) reached: finish with minimum-norm steps
        admissible = false;
        continue;
      }
      if (!physical) note = "polish step left the physical region (" + first_failed_condition(m, Xn) + ")";
      break;  // rounding reached: keep the best point
    }
    ++it;
    X = Xn;
    residual = rn;
  }
  return it;
}

// The polish from X and the status. FAILURE: why the movement could not go on (none when
// it could).
Equilibrium finish(const Model& m, Configuration<double> X, Equilibrium e, const EquilibriumOptions& opt,
                   std::chrono::steady_clock::time_point t0, bool steps_ok, EquilibriumFailure failure) {
  std::string note;
  e.polish_iterations = polish(m, X, e.balance_residual, opt, note);
  e.X = normalised(X);
  e.lambda = rolling_reactions(m, e.X);
  const bool physical = smallest_margin(m, e.X) > 0;
  e.converged = steps_ok && e.balance_residual <= opt.converged_tolerance && physical;
  if (e.converged) {
    e.status = EquilibriumStatus::converged;
    e.failure = EquilibriumFailure::none;
  } else if (failure != EquilibriumFailure::none || !physical) {
    e.status = EquilibriumStatus::failed;
    e.failure = failure != EquilibriumFailure::none ? failure : EquilibriumFailure::rest_point_not_physical;
  } else {
    e.status = EquilibriumStatus::not_converged;
    e.failure = EquilibriumFailure::none;
  }
  char buf[160];
  std::snprintf(buf, sizeof buf, "balance residual %.3g after %d Newton steps", e.balance_residual,
                e.polish_iterations);
  e.message += (e.message.empty() ? "" : "; ") + std::string(buf);
  if (!note.empty()) e.message += "; " + note;
  if (!physical) e.message += "; the rest point is not physical (" + first_failed_condition(m, e.X) + ")";
  if (!e.converged && e.balance_residual > opt.converged_tolerance) e.message += "; not converged";
  e.wall_seconds = seconds_since(t0);
  return e;
}

// A computation that could not start, or an exception inside: the status says which.
Equilibrium failed_at(const Configuration<double>& X, Equilibrium e, EquilibriumFailure failure,
                      const std::string& message, std::chrono::steady_clock::time_point t0) {
  e.status = EquilibriumStatus::failed;
  e.failure = failure;
  e.converged = false;
  e.X = X;
  e.balance_residual = std::numeric_limits<double>::quiet_NaN();
  e.message += (e.message.empty() ? "" : "; ") + message;
  e.wall_seconds = seconds_since(t0);
  return e;
}

// An interior step solution refined by at most two Newton steps on ∇f(η) = 0 with the
// exact Hessian, while |∇f| > tol and the steps reduce it. Returns the final |∇f|.
double refine_interior(const MovementStep& st, MovementStep::Vec& eta, double tol) {
  MovementStep::Vec grad;
  Eigen::Matrix<double, 14, 5> jac;
  st.first_derivatives(eta, grad, jac);
  double norm = grad.norm();
  for (int i = 0; i < 2 && norm > tol; ++i) {
    const Eigen::Matrix<double, 5, 5> H = st.lagrangian_hessian(eta, 1.0, MovementStep::Con::Zero());
    const Eigen::LLT<Eigen::Matrix<double, 5, 5>> llt(H);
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

// The largest τ' ≤ st.tau that keeps the step well-posed, from the step's linearisation at
// η = 0. In the whitened coordinates the step objective's Hessian there is I + τ K and the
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

// Scaled size of δ: radians for angles, metres / length_scale for positions.
double scaled_size(const Vec9<double>& delta, double length_scale) {
  return std::max({delta.head<3>().cwiseAbs().maxCoeff(), delta.segment<3>(3).cwiseAbs().maxCoeff() / length_scale,
                   delta.tail<3>().cwiseAbs().maxCoeff()});
}

// ---- The Newton steps (StepSolve::newton) ---------------------------------------------------

// A point X_k of the movement with what every step from it needs, whatever τ: computed once
// per X_k, kept through the retries.
struct MovementPoint {
  Configuration<double> X;                      // quaternion normalised
  Mat95<double> N = Mat95<double>::Zero();      // N(X)
  Vec9<double> gradient = Vec9<double>::Zero(); // ∇V(X)
  double residual = 0;                          // balance_residual(m, X)
  // From prepare_point:
  bool prepared = false;
  bool metric_ok = false;
  // NᵀGN = L Lᵀ. Built factorised (of I): a default LLT leaves its info unset, and copying
  // the point would read it.
  Eigen::LLT<Mat5> metric{Mat5(Mat5::Identity())};
  Vec5<double> r = Vec5<double>::Zero();        // Nᵀ∇V
  double e = 0;                                 // rᵀ(NᵀGN)⁻¹r: E_k = τ e
  Mat5 LinvT = Mat5::Zero();                    // L⁻ᵀ
  AdmissibleLinearisation lin;                  // Nᵀ H N, and J N once have_JN
  bool have_JN = false;                         // J N is needed only by the contraction limit
};

MovementPoint make_point(const Model& m, const Configuration<double>& X) {
  MovementPoint pt;
  pt.X = normalised(X);
  pt.N = null_space_at(m, pt.X);
  const TermGradients grad = term_gradients(m, pt.X);
  pt.residual = balance_residual_of(grad, pt.N);
  pt.gradient = grad.rowwise().sum();
  return pt;
}

void prepare_point(const Model& m, MovementPoint& pt, const EquilibriumOptions& opt) {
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
  potential_along_admissible(m, pt.X, pt.N, pt.lin);
}

// The whitening of one step (equilibrium.hpp): ξ = W η, δ = B η.
struct StepScaling {
  double energy = 1;                       // E_k [J]
  Mat5 W = Mat5::Zero();
  Mat95<double> B = Mat95<double>::Zero();
  Mat5 H0 = Mat5::Identity();              // ∇²f at η = 0: I + Wᵀ(NᵀHN)W/E_k
};

StepScaling scaling(const MovementPoint& pt, double tau) {
  StepScaling sc;
  sc.energy = std::max(tau * pt.e, 1e-300);
  sc.W = std::sqrt(tau * sc.energy) * pt.LinvT;
  sc.B = pt.N * sc.W;
  sc.H0 = Mat5::Identity() + sc.W.transpose() * pt.lin.NHN * sc.W / sc.energy;
  return sc;
}

// limit_tau from the point's Nᵀ H N and J N: λ_min(I + tK) = 1 + t λ_min(K) for t > 0.
double limit_tau_at(const Model& m, MovementPoint& pt, double tau, const EquilibriumOptions& opt, bool contraction) {
  const StepScaling sc = scaling(pt, tau);
  const Mat5 K = (sc.H0 - Mat5::Identity()) / tau;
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

// ∇f(η) and the scaled margins at X ⊞ Bη: one Jet<5> pass through V and the margins.
void step_gradient(const Model& m, const MovementPoint& pt, const StepScaling& sc,
                   const Eigen::Matrix<double, 14, 1>& margin_scale, const Vec5<double>& eta, Vec5<double>& grad,
                   Eigen::Matrix<double, 14, 1>& margins) {
  using J = Jet<kNfree>;
  const Vec9<double> d0 = sc.B * eta;
  Vec9<J> delta;
  for (int j = 0; j < kNv; ++j) {
    delta[j] = J(d0[j]);
    for (int a = 0; a < kNfree; ++a) delta[j].der[a] = sc.B(j, a);
  }
  const Configuration<J> Y = retract(pt.X, delta);
  FingerKinematics<J> k;
  ContactGeometry<J> c;
  compute_finger_kinematics(m.p, Y.q, k);
  compute_contact_geometry(m.p, k, Y, c);
  const J V = potential_terms(m, Y, k, c).sum();
  for (int a = 0; a < kNfree; ++a) grad[a] = V.der[a] / sc.energy + eta[a];
  const Eigen::Matrix<J, 14, 1> g = contact_margins(m.p, c);
  for (int j = 0; j < 14; ++j) margins[j] = g[j].val / margin_scale[j];
}

// ∇²f(η): one Jet2<5> pass through V.
Mat5 step_hessian(const Model& m, const MovementPoint& pt, const StepScaling& sc, const Vec5<double>& eta) {
  using J = Jet2<kNfree>;
  const Vec9<double> d0 = sc.B * eta;
  Vec9<J> delta;
  for (int j = 0; j < kNv; ++j) {
    delta[j] = J(d0[j]);
    for (int a = 0; a < kNfree; ++a) delta[j].g[a] = sc.B(j, a);
  }
  const J V = potential_terms(m, retract(pt.X, delta)).sum();
  Mat5 H;
  for (int a = 0; a < kNfree; ++a)
    for (int b = 0; b <= a; ++b) H(a, b) = H(b, a) = V.h[J::index(a, b)] / sc.energy;
  return H + Mat5::Identity();
}

struct NewtonSolution {
  Vec5<double> eta = Vec5<double>::Zero();
  double grad_norm = std::numeric_limits<double>::infinity();
  int evaluations = 0;  // gradient passes
  int hessians = 0;     // Hessian passes after the one at η = 0
  bool ok = false;      // converged, with every scaled margin ≥ newton_margin
};

// Newton on ∇f(η) = 0 from η = 0 with the exact Hessian at η = 0, refreshed where |∇f| falls by
// less than newton_refresh in an iteration (or not at all), until |∇f| ≤ subproblem_tolerance
// (where the reference's refine_interior stops) or it stops falling with a fresh Hessian (its
// rounding floor).
NewtonSolution newton_step(const Model& m, const MovementPoint& pt, const StepScaling& sc,
                           const EquilibriumOptions& opt) {
  NewtonSolution out;
  const Eigen::Matrix<double, 14, 1> margin_scale = margin_scales(m.p);
  const double stop = opt.subproblem_tolerance;
  Vec5<double> eta = Vec5<double>::Zero();
  Vec5<double> grad = sc.W.transpose() * pt.r / sc.energy;  // ∇f(0) = Bᵀ∇V/E
  Eigen::Matrix<double, 14, 1> margins;
  bool have_margins = false;
  double norm = grad.norm();
  Eigen::LLT<Mat5> llt(sc.H0);
  bool fresh = true;  // llt factors the Hessian at η
  while (llt.info() == Eigen::Success && norm > stop && out.evaluations < opt.newton_max_iterations) {
    const Vec5<double> trial = eta - llt.solve(grad);
    Vec5<double> g2;
    Eigen::Matrix<double, 14, 1> m2;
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

// The same step as make_movement_step, from the point's quantities, for the solver.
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

// ---- The movement ---------------------------------------------------------------------------

// One step's sub-problem solution and whether it is taken.
struct StepOutcome {
  Vec5<double> eta = Vec5<double>::Zero();
  bool accepted = false;
  double grad_norm = 0;  // |∇f(η)| of an interior solution
  int iterations = 0;
  std::string message;
};

// The solver's solution, checked: interior ones must be stationary (refined by Newton).
StepOutcome solve_by_solver(const Model& m, const MovementStep& st, StepSolver& solver, const EquilibriumOptions& opt) {
  StepOutcome out;
  StepSolution sol = solver.solve(st);
  out.iterations = sol.iterations;
  out.message = sol.message;
  bool accepted = sol.eta.allFinite() && smallest_margin(m, st.configuration(sol.eta)) > 0;
  if (accepted) {
    if ((st.constraints(sol.eta).array() > 1e-8).all()) {  // interior: the solution must be stationary
      out.grad_norm = refine_interior(st, sol.eta, opt.subproblem_tolerance);
      accepted = out.grad_norm <= opt.subproblem_accept && smallest_margin(m, st.configuration(sol.eta)) > 0;
    } else {
      accepted = sol.ok;
    }
  }
  out.eta = sol.eta;
  out.accepted = accepted;
  return out;
}

struct Movement {
  Configuration<double> X;
  int steps = 0;
  int newton_steps = 0, solver_steps = 0;
  int solver_iterations = 0;
  double flow_time = 0;
  double max_step_gradient = 0;
  bool ok = true;    // every step solved
  bool done = false; // reached the hand-over
  EquilibriumFailure failure = EquilibriumFailure::none;
  std::string message;
};

// The minimising movement from X0 with the given step target (equilibrium.hpp).
Movement run_movement(const Model& m, const Configuration<double>& X0, const EquilibriumOptions& opt,
                      double step_target, StepSolver& solver) {
  const bool by_newton = opt.step_solve == StepSolve::newton;
  Movement mv;
  Configuration<double> X = normalised(X0);
  double tau = opt.tau_initial * step_target / opt.step_target;  // τ_0 scales with the target
  MovementPoint pt;
  double res;
  if (by_newton) {
    pt = make_point(m, X);
    res = pt.residual;
  } else {
    res = balance_residual(m, X);
  }
  double res_checkpoint = res;
  int retries = 0;
  auto reject = [&](const std::string& why, double factor) {
    if (opt.trace) std::fprintf(stderr, "step %4d  tau %.3e  rejected: %s\n", mv.steps + 1, tau, why.c_str());
    tau *= factor;
    return ++retries <= 30;
  };
  auto fail = [&](EquilibriumFailure f, const std::string& message) {
    mv.ok = false;
    mv.failure = f;
    mv.message = message;
  };
  while (mv.steps < opt.max_steps) {
    StepOutcome out;
    Configuration<double> base;  // X_k as the step sees it
    Mat95<double> B;
    double E = 0;
    bool newton = false;
    if (by_newton) {
      if (!pt.prepared) prepare_point(m, pt, opt);
      if (!pt.metric_ok) {
        fail(EquilibriumFailure::metric_not_positive_definite,
             "step " + std::to_string(mv.steps + 1) + ": the metric NᵀGN is not positive definite");
        break;
      }
      tau = std::min(tau, limit_tau_at(m, pt, tau, opt, res < opt.contraction_onset));
      const StepScaling sc = scaling(pt, tau);
      base = pt.X;
      B = sc.B;
      E = sc.energy;
      const NewtonSolution nw = newton_step(m, pt, sc, opt);
      if (nw.ok) {
        newton = true;
        out.eta = nw.eta;
        out.accepted = true;
        out.grad_norm = nw.grad_norm;
        out.iterations = nw.evaluations;
        char buf[80];
        std::snprintf(buf, sizeof buf, "Newton, %d gradients, %d Hessians", nw.evaluations, nw.hessians + 1);
        out.message = buf;
      } else {
        out = solve_by_solver(m, movement_step_at(m, pt, tau, sc), solver, opt);
      }
    } else {
      MovementStep st;
      try {
        st = make_movement_step(m, X, tau, opt);
        const double t = limit_tau(m, st, opt, res < opt.contraction_onset);
        if (t < tau) {
          tau = t;
          st = make_movement_step(m, X, tau, opt);
        }
      } catch (const std::runtime_error&) {  // make_movement_step's one error
        fail(EquilibriumFailure::metric_not_positive_definite,
             "step " + std::to_string(mv.steps + 1) + ": the metric NᵀGN is not positive definite");
        break;
      }
      base = st.X;
      B = st.B;
      E = st.energy_scale;
      out = solve_by_solver(m, st, solver, opt);
    }
    mv.solver_iterations += out.iterations;
    if (!out.accepted) {
      if (!reject("sub-problem not solved (" + out.message + ")", 0.25)) {
        fail(EquilibriumFailure::step_not_solved, "step " + std::to_string(mv.steps + 1) + " failed: " + out.message);
        break;
      }
      continue;
    }
    const Vec9<double> delta = B * out.eta;
    const double s = scaled_size(delta, opt.length_scale);
    if (s > opt.step_reject * step_target) {
      if (!reject("step " + std::to_string(s) + " too long", std::max(0.1, step_target / s))) {
        fail(EquilibriumFailure::step_too_long, "step " + std::to_string(mv.steps + 1) + " stays too long");
        break;
      }
      continue;
    }
    retries = 0;
    ++mv.steps;
    ++(newton ? mv.newton_steps : mv.solver_steps);
    mv.max_step_gradient = std::max(mv.max_step_gradient, out.grad_norm);
    mv.flow_time += tau;
    X = normalised(retract(base, delta));
    if (by_newton) {
      pt = make_point(m, X);
      res = pt.residual;
    } else {
      res = balance_residual(m, X);
    }
    if (opt.trace)
      std::fprintf(stderr, "step %4d  tau %.3e  s %.3e  E %.3e  balance %.3e  |grad f| %.2e  solver it %d  %s\n",
                   mv.steps, tau, s, E, res, out.grad_norm, out.iterations, out.message.c_str());
    if (res < opt.handoff_tolerance || s < opt.step_tolerance) {
      mv.done = true;
      break;
    }
    // A slow approach (a nearly neutral mode): hand over once the residual has not halved
    // over stall_steps steps.
    if (mv.steps % opt.stall_steps == 0) {
      if (res < 0.1 && res > 0.5 * res_checkpoint) {
        mv.done = true;
        mv.message = "slow approach handed over at balance residual " + std::to_string(res);
        break;
      }
      res_checkpoint = res;
    }
    const double factor = s > 0 ? step_target / s : opt.tau_growth;
    tau = std::min(opt.tau_max, tau * std::clamp(factor, 0.5, opt.tau_growth));
  }
  mv.X = X;
  return mv;
}

std::string steps_summary(const Movement& mv, const EquilibriumOptions& opt) {
  if (opt.step_solve == StepSolve::solver) return "";
  return std::to_string(mv.newton_steps) + " by Newton, " + std::to_string(mv.solver_steps) + " by " +
         std::string(solver_name(opt.solver)) + "; ";
}

// The solver, made at its first step: runs whose steps Newton solves never start Ipopt (nor
// take its process-wide lock).
class SolverOnFirstUse : public StepSolver {
 public:
  explicit SolverOnFirstUse(const EquilibriumOptions& opt) : opt_(opt) {}
  StepSolution solve(const MovementStep& step) override {
    if (!solver_) solver_ = make_step_solver(opt_);
    return solver_->solve(step);
  }

 private:
  const EquilibriumOptions& opt_;
  std::unique_ptr<StepSolver> solver_;
};

Equilibrium find(const Model& m, const Configuration<double>& start, const EquilibriumOptions& opt,
                 std::chrono::steady_clock::time_point t0) {
  Equilibrium e;
  e.solver = std::string(solver_name(opt.solver));
  e.iterations = 0;
  if (!(smallest_margin(m, start) > 0))
    return failed_at(start, e, EquilibriumFailure::starting_point_not_physical,
                     "the starting point is not physical (" + first_failed_condition(m, start) + ")", t0);
  SolverOnFirstUse solver(opt);
  const Movement coarse = run_movement(m, start, opt, opt.step_target, solver);
  e.iterations = coarse.steps;
  e.newton_steps = coarse.newton_steps;
  e.solver_steps = coarse.solver_steps;
  e.subproblem_iterations = coarse.solver_iterations;
  e.flow_time = coarse.flow_time;
  e.max_step_gradient = coarse.max_step_gradient;
  bool ok = coarse.ok && coarse.done;
  char buf[240];
  std::snprintf(buf, sizeof buf, "%s %d movement steps (%sflow time %.4g s, %d sub-problem iterations)",
                coarse.done ? "converged in" : (coarse.ok ? "stopped after" : "failed after"), coarse.steps,
                steps_summary(coarse, opt).c_str(), coarse.flow_time, coarse.solver_iterations);
  e.message = buf + (coarse.message.empty() ? "" : "; " + coarse.message);
  if (!opt.extrapolate || !ok) return finish(m, coarse.X, e, opt, t0, ok, coarse.failure);

  // Richardson: the movement's rest point is first-order accurate in the step target, so
  // 2 X(s/2) − X(s), taken between the polished rest points in local coordinates, cancels
  // the leading error; the polish then puts the result back on the family.
  const Movement fine = run_movement(m, start, opt, 0.5 * opt.step_target, solver);
  e.iterations += fine.steps;
  e.newton_steps += fine.newton_steps;
  e.solver_steps += fine.solver_steps;
  e.subproblem_iterations += fine.solver_iterations;
  e.max_step_gradient = std::max(e.max_step_gradient, fine.max_step_gradient);
  e.flow_time = fine.flow_time;
  ok = ok && fine.ok && fine.done;
  std::snprintf(buf, sizeof buf, "; %s %d steps at half the step target", fine.done ? "converged in" : "stopped after",
                fine.steps);
  e.message += buf + (fine.message.empty() ? "" : "; " + fine.message);
  if (!ok) return finish(m, fine.X, e, opt, t0, ok, fine.failure);
  std::string note;
  Configuration<double> Xc = coarse.X, Xf = fine.X;
  double rc, rf;
  polish(m, Xc, rc, opt, note);
  polish(m, Xf, rf, opt, note);
  const Vec9<double> correction = local_difference(Xc, Xf);
  e.extrapolation_correction = scaled_size(correction, opt.length_scale);
  Configuration<double> Xr = normalised(retract(Xf, correction));
  if (!(smallest_margin(m, Xr) > 0)) {
    e.message += "; extrapolated point not physical, kept the fine movement's";
    Xr = Xf;
  }
  return finish(m, Xr, e, opt, t0, ok, EquilibriumFailure::none);
}

Equilibrium internal_error(const Configuration<double>& X, const std::string& solver, const char* what,
                           std::chrono::steady_clock::time_point t0) {
  Equilibrium e;
  e.solver = solver;
  return failed_at(X, e, EquilibriumFailure::internal_error, std::string("internal error: ") + what, t0);
}

}  // namespace

Equilibrium polish_equilibrium(const Model& m, const Configuration<double>& X,
                               const EquilibriumOptions& opt) noexcept {
  const auto t0 = std::chrono::steady_clock::now();
  try {
    Equilibrium e;
    e.iterations = 0;
    e.solver = "polish";
    if (!(smallest_margin(m, X) > 0))
      return failed_at(X, e, EquilibriumFailure::starting_point_not_physical,
                       "the configuration to polish is not physical (" + first_failed_condition(m, X) + ")", t0);
    return finish(m, normalised(X), e, opt, t0, true, EquilibriumFailure::none);
  } catch (const std::exception& ex) {
    return internal_error(X, "polish", ex.what(), t0);
  } catch (...) {
    return internal_error(X, "polish", "unknown exception", t0);
  }
}

Equilibrium find_equilibrium(const Model& m, const Configuration<double>& start,
                             const EquilibriumOptions& opt) noexcept {
  const auto t0 = std::chrono::steady_clock::now();
  try {
    return find(m, start, opt, t0);
  } catch (const std::exception& ex) {
    return internal_error(start, std::string(solver_name(opt.solver)), ex.what(), t0);
  } catch (...) {
    return internal_error(start, std::string(solver_name(opt.solver)), "unknown exception", t0);
  }
}

}  // namespace softpinch::analysis
