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

std::unique_ptr<StepSolver> make_step_solver(const EquilibriumOptions& opt) {
  return opt.solver == EquilibriumSolver::nlopt ? make_nlopt_step_solver(opt) : make_ipopt_step_solver(opt);
}

namespace {

using D1 = Dual<double>;
using D2 = Dual<Dual<double>>;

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

// Gauss–Legendre nodes and weights on [0, 1], 6 points (exact for degree 11).
constexpr double kGaussNodes[6] = {0.033765242898423975, 0.1693953067668677, 0.38069040695840151,
                                   0.61930959304159849, 0.83060469323313235, 0.96623475710157603};
constexpr double kGaussWeights[6] = {0.085662246189585248, 0.1803807865240693, 0.23395696728634552,
                                     0.23395696728634552, 0.1803807865240693, 0.085662246189585248};

}  // namespace

// ---- Balance residual and reactions -------------------------------------------------------

double balance_residual(const Model& m, const Configuration<double>& X) {
  Eigen::Matrix<double, kNv, kNumTerms> grad;  // ∇V_t, columns
  for (int j = 0; j < kNv; ++j) {
    Vec9<D1> delta = Vec9<D1>::Zero();
    delta[j].der = 1;
    const auto t = potential_terms(m, retract(X, delta));
    for (int i = 0; i < kNumTerms; ++i) grad(j, i) = t[i].der;
  }
  const Mat95<double> N = null_space_at(m, X);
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
  const Parameters& p = m.p;
  st.margin_scale << p.r1, p.r2, p.r1, p.r2, 0.5 * p.h, 0.5 * p.h, 0.5 * p.h, 0.5 * p.h, 0.5 * p.d, 0.5 * p.d,
      0.5 * p.d, 0.5 * p.d, 1.0, 1.0;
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

Equilibrium finish(const Model& m, Configuration<double> X, Equilibrium e, const EquilibriumOptions& opt,
                   std::chrono::steady_clock::time_point t0, bool steps_ok) {
  std::string note;
  e.polish_iterations = polish(m, X, e.balance_residual, opt, note);
  e.X = normalised(X);
  e.lambda = rolling_reactions(m, e.X);
  e.converged = steps_ok && e.balance_residual <= opt.converged_tolerance && smallest_margin(m, e.X) > 0;
  char buf[160];
  std::snprintf(buf, sizeof buf, "balance residual %.3g after %d Newton steps", e.balance_residual,
                e.polish_iterations);
  e.message += (e.message.empty() ? "" : "; ") + std::string(buf);
  if (!note.empty()) e.message += "; " + note;
  if (!e.converged && e.balance_residual > opt.converged_tolerance) e.message += "; not converged";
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
double limit_tau(const Model& m, const MovementStep& st, const EquilibriumOptions& opt, bool contraction) {
  using Mat5 = Eigen::Matrix<double, 5, 5>;
  const double tau = st.tau;
  const Mat5 H0 = st.lagrangian_hessian(MovementStep::Vec::Zero(), 1.0, MovementStep::Con::Zero());
  const Mat5 K = (H0 - Mat5::Identity()) / tau;
  const BalanceLinearisation lin = balance_linearisation(m, st.X);
  const Mat5 A = st.W.transpose() * lin.J * st.B / (tau * st.energy_scale);
  auto convex = [&](double t) {
    return Eigen::SelfAdjointEigenSolver<Mat5>(Mat5(Mat5::Identity() + t * K)).eigenvalues().minCoeff() >=
           opt.min_curvature;
  };
  auto contracting = [&](double t) {
    const Mat5 M = Mat5::Identity() - t * A * (Mat5::Identity() + t * K).inverse();
    const Eigen::Matrix<std::complex<double>, 5, 1> mu = Eigen::EigenSolver<Mat5>(M, false).eigenvalues();
    for (int i = 0; i < 5; ++i)
      if (std::abs(mu[i] - 0.5) > 0.5 + 1e-9) return false;
    return true;
  };
  double t = tau;
  for (int i = 0; i < 60 && !convex(t); ++i) t *= 0.5;
  if (!contraction) return t;
  double c = t;
  for (int i = 0; i < 60 && !contracting(c); ++i) c *= 0.5;
  return contracting(c) ? c : t;
}

// Scaled size of δ: radians for angles, metres / length_scale for positions.
double scaled_size(const Vec9<double>& delta, double length_scale) {
  return std::max({delta.head<3>().cwiseAbs().maxCoeff(), delta.segment<3>(3).cwiseAbs().maxCoeff() / length_scale,
                   delta.tail<3>().cwiseAbs().maxCoeff()});
}

}  // namespace

Equilibrium polish_equilibrium(const Model& m, const Configuration<double>& X, const EquilibriumOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  Equilibrium e;
  e.iterations = 0;
  e.solver = "polish";
  if (!(smallest_margin(m, X) > 0))
    throw std::invalid_argument("equilibrium: the configuration to polish is not physical (" +
                                first_failed_condition(m, X) + ")");
  return finish(m, normalised(X), e, opt, t0, true);
}

namespace {

struct Movement {
  Configuration<double> X;
  int steps = 0;
  int solver_iterations = 0;
  double flow_time = 0;
  double max_step_gradient = 0;
  bool ok = true;    // every step solved
  bool done = false; // reached the hand-over
  std::string message;
};

// The minimising movement from X0 with the given step target (equilibrium.hpp).
Movement run_movement(const Model& m, const Configuration<double>& X0, const EquilibriumOptions& opt,
                      double step_target, StepSolver& solver) {
  Movement mv;
  Configuration<double> X = normalised(X0);
  double tau = opt.tau_initial * step_target / opt.step_target;  // τ_0 scales with the target
  double res = balance_residual(m, X);
  double res_checkpoint = res;
  int retries = 0;
  auto reject = [&](const std::string& why, double factor) {
    if (opt.trace) std::fprintf(stderr, "step %4d  tau %.3e  rejected: %s\n", mv.steps + 1, tau, why.c_str());
    tau *= factor;
    return ++retries <= 30;
  };
  while (mv.steps < opt.max_steps) {
    MovementStep st = make_movement_step(m, X, tau, opt);
    {
      const double t = limit_tau(m, st, opt, res < opt.contraction_onset);
      if (t < tau) {
        tau = t;
        st = make_movement_step(m, X, tau, opt);
      }
    }
    StepSolution sol = solver.solve(st);
    mv.solver_iterations += sol.iterations;
    bool accepted = sol.eta.allFinite() && smallest_margin(m, st.configuration(sol.eta)) > 0;
    double grad_norm = 0;
    if (accepted) {
      if ((st.constraints(sol.eta).array() > 1e-8).all()) {  // interior: the solution must be stationary
        grad_norm = refine_interior(st, sol.eta, opt.subproblem_tolerance);
        accepted = grad_norm <= opt.subproblem_accept && smallest_margin(m, st.configuration(sol.eta)) > 0;
      } else {
        accepted = sol.ok;
      }
    }
    if (!accepted) {
      if (!reject("sub-problem not solved (" + sol.message + ")", 0.25)) {
        mv.ok = false;
        mv.message = "step " + std::to_string(mv.steps + 1) + " failed: " + sol.message;
        break;
      }
      continue;
    }
    const double s = scaled_size(Vec9<double>(st.B * sol.eta), opt.length_scale);
    if (s > opt.step_reject * step_target) {
      if (!reject("step " + std::to_string(s) + " too long", std::max(0.1, step_target / s))) {
        mv.ok = false;
        mv.message = "step " + std::to_string(mv.steps + 1) + " stays too long";
        break;
      }
      continue;
    }
    retries = 0;
    ++mv.steps;
    mv.max_step_gradient = std::max(mv.max_step_gradient, grad_norm);
    mv.flow_time += tau;
    X = st.configuration(sol.eta);
    res = balance_residual(m, X);
    if (opt.trace)
      std::fprintf(stderr, "step %4d  tau %.3e  s %.3e  E %.3e  balance %.3e  |grad f| %.2e  solver it %d  %s\n",
                   mv.steps, tau, s, st.energy_scale, res, grad_norm, sol.iterations, sol.message.c_str());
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

}  // namespace

Equilibrium find_equilibrium(const Model& m, const Configuration<double>& seed, const EquilibriumOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!(smallest_margin(m, seed) > 0))
    throw std::invalid_argument("equilibrium: the seed is not physical (" + first_failed_condition(m, seed) + ")");
  Equilibrium e;
  e.solver = std::string(solver_name(opt.solver));
  e.iterations = 0;
  std::unique_ptr<StepSolver> solver = make_step_solver(opt);
  const Movement coarse = run_movement(m, seed, opt, opt.step_target, *solver);
  e.iterations = coarse.steps;
  e.subproblem_iterations = coarse.solver_iterations;
  e.flow_time = coarse.flow_time;
  e.max_step_gradient = coarse.max_step_gradient;
  bool ok = coarse.ok && coarse.done;
  char buf[240];
  std::snprintf(buf, sizeof buf, "%s %d movement steps (flow time %.4g s, %d solver iterations)",
                coarse.done ? "converged in" : (coarse.ok ? "stopped after" : "failed after"), coarse.steps,
                coarse.flow_time, coarse.solver_iterations);
  e.message = buf + (coarse.message.empty() ? "" : "; " + coarse.message);
  if (!opt.extrapolate || !ok) return finish(m, coarse.X, e, opt, t0, ok);

  // Richardson: the movement's rest point is first-order accurate in the step target, so
  // 2 X(s/2) − X(s), taken between the polished rest points in local coordinates, cancels
  // the leading error; the polish then puts the result back on the family.
  const Movement fine = run_movement(m, seed, opt, 0.5 * opt.step_target, *solver);
  e.iterations += fine.steps;
  e.subproblem_iterations += fine.solver_iterations;
  e.max_step_gradient = std::max(e.max_step_gradient, fine.max_step_gradient);
  e.flow_time = fine.flow_time;
  ok = ok && fine.ok && fine.done;
  std::snprintf(buf, sizeof buf, "; %s %d steps at half the step target", fine.done ? "converged in" : "stopped after",
                fine.steps);
  e.message += buf + (fine.message.empty() ? "" : "; " + fine.message);
  if (!ok) return finish(m, fine.X, e, opt, t0, ok);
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
  return finish(m, Xr, e, opt, t0, ok);
}

}  // namespace softpinch::analysis
