// Equilibria: the driver of the minimising movement and the Newton polish (equilibrium.hpp,
// MODEL.md §12). The balance lives in balance.cpp, one step of the movement in
// movement_step.cpp, the sub-problem solvers in equilibrium_ipopt.cpp and equilibrium_nlopt.cpp.
#include "softpinch/enum_names.hpp"
#include "softpinch/analysis/equilibrium.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include <Eigen/QR>

#include "softpinch/analysis/equilibrium_internal.hpp"
#include "softpinch/stop_request.hpp"
#include "softpinch/stopwatch.hpp"

namespace softpinch::analysis {

constexpr Named<EquilibriumSolver> kEquilibriumSolverNames[] = {
    {EquilibriumSolver::ipopt, "ipopt"}, {EquilibriumSolver::nlopt, "nlopt"}};

std::string_view solver_name(EquilibriumSolver s) { return name_in(kEquilibriumSolverNames, s); }

EquilibriumSolver parse_solver(std::string_view name) {
  if (name == "ipopt") return EquilibriumSolver::ipopt;
  if (name == "nlopt") return EquilibriumSolver::nlopt;
  throw std::invalid_argument("unknown equilibrium solver '" + std::string(name) + "' (allowed: ipopt, nlopt)");
}

constexpr Named<EquilibriumStatus> kEquilibriumStatusNames[] = {
    {EquilibriumStatus::converged, "converged"}, {EquilibriumStatus::not_converged, "not_converged"},
    {EquilibriumStatus::failed, "failed"}};

std::string_view equilibrium_status_name(EquilibriumStatus s) { return name_in(kEquilibriumStatusNames, s); }

constexpr Named<EquilibriumFailure> kEquilibriumFailureNames[] = {
    {EquilibriumFailure::none, "none"},
    {EquilibriumFailure::starting_point_not_physical, "starting_point_not_physical"},
    {EquilibriumFailure::metric_not_positive_definite, "metric_not_positive_definite"},
    {EquilibriumFailure::step_not_solved, "step_not_solved"}, {EquilibriumFailure::step_too_long, "step_too_long"},
    {EquilibriumFailure::rest_point_not_physical, "rest_point_not_physical"},
    {EquilibriumFailure::internal_error, "internal_error"}, {EquilibriumFailure::interrupted, "interrupted"}};

std::string_view equilibrium_failure_name(EquilibriumFailure f) { return name_in(kEquilibriumFailureNames, f); }

namespace {

using namespace detail;  // NOLINT(google-build-using-namespace): the equilibrium's own private pieces

// ---- Polish and the movement --------------------------------------------------------------

// Newton on N(X)ᵀ∇V(X) = 0: admissible steps δ = −N (J N)⁻¹ r while they converge, then
// minimum-norm steps δ = −J⁺ r until the residual stops falling. Returns the steps taken.
int polish(const Model& m, Configuration<double>& X, double& residual, const EquilibriumOptions& opt,
           std::string& note) {
  residual = balance_residual(m, X);
  int it = 0;
  bool admissible = true;
  while (it < opt.polish_max_iterations && residual > opt.polish_tolerance) {
    throw_if_stop_requested();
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
  std::vector<std::string> trace;  // with opt.trace, one line a step or rejected try
};

// The trace's lines (EquilibriumOptions::trace).
std::string trace_rejected(int step, double tau, const std::string& why) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "step %4d  tau %.3e  rejected: ", step, tau);
  return buf + why;
}

std::string trace_step(int step, double tau, double s, double energy, double residual, const StepOutcome& out) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "step %4d  tau %.3e  s %.3e  E %.3e  balance %.3e  |grad f| %.2e  solver it %d  ", step,
                tau, s, energy, residual, out.grad_norm, out.iterations);
  return buf + out.message;
}

// One try of a step from X_k at τ: the sub-problem's outcome and how δ = B η is read.
struct StepTry {
  bool metric_ok = true;       // false: NᵀGN is not positive definite at X_k
  StepOutcome out;
  Configuration<double> base;  // X_k as the step sees it
  Mat95<double> B = Mat95<double>::Zero();
  double energy = 0;           // E_k
  bool newton = false;         // solved by Newton
};

// StepSolve::newton: the τ limits and Newton from the point's quantities; the solver gets
// the step where Newton's solution is not taken. TAU comes back limited.
StepTry try_by_newton(const Model& m, MovementPoint& pt, double& tau, bool contraction, const EquilibriumOptions& opt,
                      StepSolver& solver) {
  StepTry tr;
  if (!pt.prepared) prepare_point(m, pt, opt);
  if (!pt.metric_ok) {
    tr.metric_ok = false;
    return tr;
  }
  tau = std::min(tau, limit_tau_at(m, pt, tau, opt, contraction));
  const StepScaling sc = scaling(pt, tau);
  tr.base = pt.X;
  tr.B = sc.B;
  tr.energy = sc.energy;
  const NewtonSolution nw = newton_step(m, pt, sc, opt);
  if (nw.ok) {
    tr.newton = true;
    tr.out.eta = nw.eta;
    tr.out.accepted = true;
    tr.out.grad_norm = nw.grad_norm;
    tr.out.iterations = nw.evaluations;
    char buf[80];
    std::snprintf(buf, sizeof buf, "Newton, %d gradients, %d Hessians", nw.evaluations, nw.hessians + 1);
    tr.out.message = buf;
  } else {
    tr.out = solve_by_solver(m, movement_step_at(m, pt, tau, sc), solver, opt);
  }
  return tr;
}

// StepSolve::solver: the step problem and its τ limits recomputed from X (the reference).
// TAU comes back limited.
StepTry try_by_solver(const Model& m, const Configuration<double>& X, double& tau, bool contraction,
                      const EquilibriumOptions& opt, StepSolver& solver) {
  StepTry tr;
  MovementStep st;
  try {
    st = make_movement_step(m, X, tau, opt);
    const double t = limit_tau(m, st, opt, contraction);
    if (t < tau) {
      tau = t;
      st = make_movement_step(m, X, tau, opt);
    }
  } catch (const std::runtime_error&) {  // make_movement_step's one error
    tr.metric_ok = false;
    return tr;
  }
  tr.base = st.X;
  tr.B = st.B;
  tr.energy = st.energy_scale;
  tr.out = solve_by_solver(m, st, solver, opt);
  return tr;
}

// The minimising movement from X0 with the given step target (equilibrium.hpp).
Movement run_movement(const Model& m, const Configuration<double>& X0, const EquilibriumOptions& opt,
                      double step_target, StepSolver& solver) {
  const bool by_newton = opt.step_solve == StepSolve::newton;
  Movement mv;
  Configuration<double> X = normalised(X0);
  double tau = opt.tau_initial * step_target / opt.step_target;  // τ_0 scales with the target
  MovementPoint pt;
  double res;
  auto arrive = [&] {  // at X: its point (Newton) and its balance residual
    if (by_newton) {
      pt = make_point(m, X);
      res = pt.residual;
    } else {
      res = balance_residual(m, X);
    }
  };
  arrive();
  double res_checkpoint = res;
  int retries = 0;
  auto reject = [&](const std::string& why, double factor) {
    if (opt.trace) mv.trace.push_back(trace_rejected(mv.steps + 1, tau, why));
    tau *= factor;
    return ++retries <= 30;
  };
  auto fail = [&](EquilibriumFailure f, const std::string& message) {
    mv.ok = false;
    mv.failure = f;
    mv.message = message;
  };
  while (mv.steps < opt.max_steps) {
    throw_if_stop_requested();
    const bool contraction = res < opt.contraction_onset;
    const StepTry tr = by_newton ? try_by_newton(m, pt, tau, contraction, opt, solver)
                                 : try_by_solver(m, X, tau, contraction, opt, solver);
    if (!tr.metric_ok) {
      fail(EquilibriumFailure::metric_not_positive_definite,
           "step " + std::to_string(mv.steps + 1) + ": the metric NᵀGN is not positive definite");
      break;
    }
    const StepOutcome& out = tr.out;
    mv.solver_iterations += out.iterations;
    if (!out.accepted) {
      if (!reject("sub-problem not solved (" + out.message + ")", 0.25)) {
        fail(EquilibriumFailure::step_not_solved, "step " + std::to_string(mv.steps + 1) + " failed: " + out.message);
        break;
      }
      continue;
    }
    const Vec9<double> delta = tr.B * out.eta;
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
    ++(tr.newton ? mv.newton_steps : mv.solver_steps);
    mv.max_step_gradient = std::max(mv.max_step_gradient, out.grad_norm);
    mv.flow_time += tau;
    X = normalised(retract(tr.base, delta));
    arrive();
    if (opt.trace) mv.trace.push_back(trace_step(mv.steps, tau, s, tr.energy, res, out));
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
  e.trace = coarse.trace;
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
  e.trace.insert(e.trace.end(), fine.trace.begin(), fine.trace.end());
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

Equilibrium interrupted_at(const Configuration<double>& X, const std::string& solver,
                           std::chrono::steady_clock::time_point t0) {
  Equilibrium e;
  e.solver = solver;
  return failed_at(X, e, EquilibriumFailure::interrupted, "interrupted (a stop was requested)", t0);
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
  } catch (const Interrupted&) {
    return interrupted_at(X, "polish", t0);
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
  } catch (const Interrupted&) {
    return interrupted_at(start, std::string(solver_name(opt.solver)), t0);
  } catch (const std::exception& ex) {
    return internal_error(start, std::string(solver_name(opt.solver)), ex.what(), t0);
  } catch (...) {
    return internal_error(start, std::string(solver_name(opt.solver)), "unknown exception", t0);
  }
}

}  // namespace softpinch::analysis