// Equilibria of the closed loop (MODEL.md §12): the rest point X_d(X_s) that the
// overdamped closed loop reaches from a starting point X_s, found as a minimising movement and
// finished by a minimum-norm Newton polish of the balance N(X)ᵀ∇V(X) = 0.
//
// Minimising movement. From X_k, with N_k = N(X_k) (9×5) and the metric
//   G(X) = damping_metric(X) + ε diag(mass(X))          (ε = EquilibriumOptions::mass_shift),
// one step solves
//   ξ_k = argmin_{ξ∈R⁵} V(X_k ⊞ N_k ξ) + (1/(2τ_k)) ξᵀ N_kᵀ G N_k ξ
//   subject to the physical conditions of §4 at X_k ⊞ N_k ξ (physical_margins ≥ 0),
// then X_{k+1} = X_k ⊞ N_k ξ_k: the implicit Euler step of the gradient flow
// Nᵀ(G N ν + ∇V) = 0 in the damping metric. Its fixed points are exactly the equilibria.
// The solvers see the step in whitened coordinates η, ξ = W η with
//   W = √(τ_k E_k) L⁻ᵀ,  N_kᵀ G N_k = L Lᵀ,  E_k = τ_k r_kᵀ (N_kᵀ G N_k)⁻¹ r_k,  r_k = N_kᵀ∇V(X_k),
// and minimise f(η) = (V(X_k ⊞ N_k W η) − V(X_k))/E_k + ½|η|², in which the predicted step
// has |η| ≈ 1 and the proximal term is isotropic. E_k is the energy a step of length τ_k
// would dissipate; the constraints are the kNumMargins margins divided by their natural sizes
// (r_i, h/2, d/2, 1). Ipopt gets the exact gradient and constraint Jacobian (Dual<double>)
// and the exact Hessian of the Lagrangian (Dual<Dual<double>>); NLopt's SLSQP the same
// first derivatives.
//
// Step length. τ_k follows a displacement target: with s_k the step's largest component of
// N_k ξ_k in scaled units (radians for angles, metres divided by `length_scale` for
// positions), τ_{k+1} = min(τ_max, τ_k · clamp(step_target / s_k, 1/2, tau_growth)); steps
// longer than step_reject · step_target are retried with a shorter τ. Steps shrink as X_k
// nears the rest point, so τ grows, capped where the step would stop being well-posed
// (limits below). Each interior sub-problem solution must be stationary (|∇f| ≤
// subproblem_accept) and is refined by at most two exact-Hessian Newton steps on ∇f = 0, so
// that neither solver's stopping rule leaks into X.
//
// Solving the steps. With StepSolve::newton (the default) a step is first solved by Newton's
// method on ∇f(η) = 0 from η = 0: the exact Hessian at η = 0 (the τ limit below needs it
// anyway), a fresh exact Hessian wherever the gradient falls by less than a factor
// newton_refresh per iteration, exact gradients throughout, until |∇f| ≤ subproblem_tolerance
// (where refine_interior stops) or it stops falling (its rounding floor, which can lie above
// that near the rest point). Its solution is taken when |∇f| is then at most subproblem_accept
// and every scaled margin there is at least newton_margin: no condition of §4 is then near
// active, so the point is the sub-problem's interior KKT point, the one Ipopt and SLSQP
// converge to and refine_interior finishes, to the same tolerance. Every other
// step goes to the solver that opt.solver names, from η = 0, exactly as in the reference;
// Equilibrium::newton_steps and solver_steps count them. Why not a warm-started Ipopt on every
// step: here an Ipopt solve costs ~0.6 ms of CPU before its first iteration and ~1.5 ms per
// iteration (Debian's Ipopt 3.11 times each internal task with getrusage, ~400 calls per
// iteration), so even one iteration per step would cost ~100 times a Newton step (~20 µs)
// and `paper`'s 1197 steps seconds. What a step needs of X_k whatever τ (N_k, ∇V, the metric's
// Cholesky factor, Nᵀ H N and, once the contraction limit applies, J N of
// admissible_linearisation) is computed once per X_k, in single passes of multi-direction
// jets (src/softpinch/jet.hpp), and shared with balance_residual at X_k.
// StepSolve::solver sends every step to the solver and recomputes everything per step: the
// reference that the tests and benchmarks compare with.
//
// Hand-over and polish. The movement stops once balance_residual < handoff_tolerance (or a
// slow, nearly neutral approach stalls). Newton on r(X) = N(X)ᵀ∇V(X) = 0 (5 equations, 9
// unknowns) then finishes, with J the exact 5×9 Jacobian ∂r(X ⊞ δ)/∂δ at δ = 0: first
// steps along the admissible directions, δ = −N (J N)⁻¹ r — where the linearised flow from
// X ends, so the hand-over costs only second order in the remaining distance — then
// minimum-norm steps δ = −J⁺ r (Euclidean in radians and metres) to rounding.
//
// Accuracy. The movement's rest point is first-order accurate in the step target (it
// follows the continuous flow's path, and the family member depends on the path). With
// `extrapolate` a second movement at half the target gives X_d = polish(X(s/2) ⊞ (X(s/2) ⊟
// X(s))) (Richardson). For the paper scenario that is ~5e-6 rad from an accurately
// integrated overdamped flow, ~3e-5 rad from the end of a 30 s simulation (which itself
// lies ~3e-5 rad from the flow's end: inertia), against ~7e-5 rad without extrapolation.

#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "softpinch/analysis/balance.hpp"
#include "softpinch/analysis/chart.hpp"
#include "softpinch/analysis/movement_step.hpp"
#include "softpinch/simulator.hpp"

namespace softpinch::analysis {


enum class EquilibriumSolver { ipopt, nlopt };
// How the movement's steps are solved (see the top of this file).
enum class StepSolve {
  newton,  // Newton where no margin is near active, the solver elsewhere
  solver,  // the solver for every step, everything recomputed per step: the reference
};

// How an equilibrium computation ended.
enum class EquilibriumStatus {
  converged,      // balance_residual ≤ converged_tolerance at a physical point, every step solved
  not_converged,  // it ran to its end, but the residual stayed above converged_tolerance or the
                  // movement ran out of steps (max_steps) or stalled
  failed,         // it could not go on; EquilibriumFailure says why
};
enum class EquilibriumFailure {
  none,
  starting_point_not_physical,   // the configuration it starts from violates a condition of §4
  metric_not_positive_definite,  // NᵀGN is not positive definite at a point of the movement
  step_not_solved,               // a sub-problem stayed unsolved through 30 shorter τ
  step_too_long,                 // a step stayed longer than step_reject · step_target through 30 shorter τ
  rest_point_not_physical,       // the polished point violates a condition of §4
  internal_error,                // an exception inside (out of memory, a solver's own error)
  interrupted,                   // a stop was requested (stop_request.hpp); polled every step
};
std::string_view equilibrium_status_name(EquilibriumStatus s);    // "converged", "not_converged", "failed"
std::string_view equilibrium_failure_name(EquilibriumFailure f);  // the enumerator's name
std::string_view solver_name(EquilibriumSolver s);
// "ipopt" or "nlopt"; throws std::invalid_argument otherwise.
EquilibriumSolver parse_solver(std::string_view name);

struct EquilibriumOptions {
  EquilibriumSolver solver = EquilibriumSolver::ipopt;
  StepSolve step_solve = StepSolve::newton;
  // Metric G = damping_metric + mass_shift · diag(mass) [1/s]. Keeps G positive definite when
  // c_φ = 0; 1e-2/s adds I_XX·1e-2 ≈ 1e-7 N m s to the spin's c_φ = 1e-3.
  double mass_shift = 1e-2;
  double tau_initial = 1e-4;      // first step τ_0 [s] (scaled with the step target)
  double tau_max = 1e4;           // largest step [s]
  double tau_growth = 2.0;        // largest factor τ grows by per step
  double step_target = 4e-3;      // target scaled step s_k (radians; metres / length_scale)
  double length_scale = 0.01;     // metres per radian in the scaled step [m]
  // The movement hands over to the Newton polish once balance_residual < handoff_tolerance,
  // its steps fall below step_tolerance, or (below 0.1) the residual has not halved over
  // stall_steps steps.
  double handoff_tolerance = 3e-3;
  double step_tolerance = 1e-10;
  int stall_steps = 200;
  int max_steps = 5000;           // per movement
  // A step longer than step_reject · step_target is rejected and retried with a shorter τ.
  double step_reject = 4.0;
  // τ is capped so that the step objective's Hessian at η = 0 has no eigenvalue below this
  // (V restricted to the slice X_k ⊞ N_k ξ need not be convex; a large τ would then jump),
  // and so that the linearised step map r_k ↦ r_{k+1} has its spectrum in the disc
  // |μ − ½| ≤ ½, where implicit Euler puts the multipliers 1/(1 + τλ) of a stable linear flow.
  double min_curvature = 0.5;
  double contraction_onset = 1e-2;  // the disc condition applies once balance_residual < this
  // Richardson extrapolation: a second movement at half the step target, X_d = polish of
  // X(s/2) ⊞ (X(s/2) ⊟ X(s)). Cancels the movement's first-order error in the step target.
  bool extrapolate = true;
  // Sub-problems: the solvers' tolerance on η, which is O(1) (Ipopt tol, SLSQP xtol) ...
  double subproblem_tolerance = 1e-10;
  // ... and the acceptance test every interior solution must pass: |∇f(η)| ≤ this. Near
  // the rest point the gradient's rounding floor can lie above subproblem_tolerance; the
  // resulting error in X is this times the (then tiny) step.
  double subproblem_accept = 1e-6;
  int subproblem_max_iterations = 200;
  // Newton steps (StepSolve::newton): taken when every scaled margin at the solution is at
  // least newton_margin (margins over their natural sizes r_i, h/2, d/2, 1); the Hessian is
  // refreshed where |∇f| falls by less than newton_refresh in an iteration; at most
  // newton_max_iterations gradient evaluations.
  double newton_margin = 1e-2;
  double newton_refresh = 0.1;
  int newton_max_iterations = 40;
  // Polish: first Newton steps restricted to the admissible directions, δ = −N (J N)⁻¹ r,
  // which end where the flow from the hand-over point ends up to second order in its
  // distance from the rest point; then minimum-norm steps δ = −J⁺ r to rounding.
  int polish_max_iterations = 20;
  double polish_tolerance = 1e-14;  // stop once balance_residual is below this
  double converged_tolerance = 1e-10;  // Equilibrium::converged needs balance_residual ≤ this
  bool trace = false;               // one line per step (and per rejected try) in Equilibrium::trace
};

struct Equilibrium {
  EquilibriumStatus status = EquilibriumStatus::failed;
  EquilibriumFailure failure = EquilibriumFailure::none;  // none unless status is failed
  Configuration<double> X;   // the rest point, quaternion normalised (the starting point when failed before the movement)
  Vec4<double> lambda = Vec4<double>::Zero();  // rolling reactions at X (rolling_reactions)
  double balance_residual = 0;   // balance_residual(m, X)
  int iterations = 0;            // minimising-movement steps (both movements' when extrapolating)
  int polish_iterations = 0;     // Newton steps
  std::string solver;            // "ipopt", "nlopt", or "polish"
  double wall_seconds = 0;
  bool converged = false;        // status == EquilibriumStatus::converged
  std::string message;       // one line: how it ended
  int subproblem_iterations = 0;  // solver iterations (Newton: gradient evaluations) summed over the steps
  int newton_steps = 0;           // movement steps solved by Newton (StepSolve::newton)
  int solver_steps = 0;           // movement steps solved by the solver
  double flow_time = 0;           // Σ τ_k of the (finer) movement [s]
  double max_step_gradient = 0;   // largest |∇f(η)| of an accepted interior step solution
  double extrapolation_correction = 0;  // scaled size of X(s/2) ⊟ X(s) (an error estimate of X(s/2))
  // With opt.trace: the movements' steps, one line each, for the caller to print (the library
  // prints nothing); empty otherwise.
  std::vector<std::string> trace;
};

// Minimising movement from the starting point X_s, then the polish. Every outcome comes back
// in the status (a stop request, stop_request.hpp: failure interrupted); nothing is thrown.
Equilibrium find_equilibrium(const Model& m, const Configuration<double>& start,
                             const EquilibriumOptions& opt = {}) noexcept;

// Newton polish only (iterations = 0).
Equilibrium polish_equilibrium(const Model& m, const Configuration<double>& X,
                               const EquilibriumOptions& opt = {}) noexcept;

}  // namespace softpinch::analysis
