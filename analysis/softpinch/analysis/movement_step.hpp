// One step of the minimising movement (equilibrium.hpp, MODEL.md §12) as a problem in the
// whitened coordinates η, the one representation that the Newton steps, Ipopt and NLopt
// all solve; and the interface of the sub-problem solvers.
#pragma once

#include <memory>
#include <string>

#include "softpinch/analysis/balance.hpp"

namespace softpinch::analysis {

struct EquilibriumOptions;  // equilibrium.hpp

// One minimising-movement step in the whitened coordinates η (equilibrium.hpp).
struct MovementStep {
  const Model* model = nullptr;
  Configuration<double> X;                // X_k
  double tau = 0;                         // τ_k [s]
  Eigen::Matrix<double, 5, 5> W = Eigen::Matrix<double, 5, 5>::Zero();  // ξ = W η
  Eigen::Matrix<double, 9, 5> B = Eigen::Matrix<double, 9, 5>::Zero();  // N_k W: δ = B η
  double V0 = 0;                          // V(X_k)
  double energy_scale = 1;                // E_k [J]
  Eigen::Matrix<double, kNumMargins, 1> margin_scale = Eigen::Matrix<double, kNumMargins, 1>::Ones();

  static constexpr int n = kNfree, m = kNumMargins;
  using Vec = Eigen::Matrix<double, 5, 1>;
  using Con = Eigen::Matrix<double, kNumMargins, 1>;

  Configuration<double> configuration(const Vec& eta) const;  // X_k ⊞ B η, quaternion normalised
  double objective(const Vec& eta) const;
  Con constraints(const Vec& eta) const;                      // scaled margins, ≥ 0 when physical
  // Objective gradient and constraint Jacobian (kNumMargins × 5), exact.
  void first_derivatives(const Vec& eta, Vec& grad, Eigen::Matrix<double, kNumMargins, 5>& jac) const;
  // σ ∇²f + Σ_j μ_j ∇²g_j, exact (5×5, symmetric).
  Eigen::Matrix<double, 5, 5> lagrangian_hessian(const Vec& eta, double sigma, const Con& mu) const;
};
// The step from X at τ, with every quantity computed from X (StepSolve::solver, the
// reference). The Newton path gives the solvers the same problem, assembled by the same code
// from the quantities it keeps per point; the one difference is ∇V, which here is
// potential_gradient and there the sum of the term gradients (the same ∇V computed another
// way, so not necessarily equal to the bit): keeping each keeps every number as it was. Throws
// std::runtime_error when NᵀGN is not positive definite.
MovementStep make_movement_step(const Model& m, const Configuration<double>& X, double tau,
                                const EquilibriumOptions& opt);

// Result of one sub-problem solve.
struct StepSolution {
  Eigen::Matrix<double, 5, 1> eta = Eigen::Matrix<double, 5, 1>::Zero();
  int iterations = 0;
  bool ok = false;
  std::string message;
};
// A sub-problem solver of the kind opt.solver names, reused over the steps of one run.
class StepSolver {
 public:
  virtual ~StepSolver() = default;
  virtual StepSolution solve(const MovementStep& step) = 0;
};
// Safe to use from several threads: Debian's Ipopt 3.11 (sequential MUMPS) is not, so every
// Ipopt call holds one process-wide lock and parallel solves run one at a time.
std::unique_ptr<StepSolver> make_ipopt_step_solver(const EquilibriumOptions& opt);
std::unique_ptr<StepSolver> make_nlopt_step_solver(const EquilibriumOptions& opt);
std::unique_ptr<StepSolver> make_step_solver(const EquilibriumOptions& opt);

}  // namespace softpinch::analysis
