// The minimising-movement sub-problem with NLopt's SLSQP (LD_SLSQP): the same objective,
// constraints and exact first derivatives as the Ipopt solver, an independent algorithm
// (sequential quadratic programming with a BFGS Hessian).
#include <nlopt.hpp>

#include <vector>

#include "softpinch/analysis/equilibrium.hpp"

namespace softpinch::analysis {

namespace {

struct Callback {
  const MovementStep* st = nullptr;
  MovementStep::Vec eta = MovementStep::Vec::Zero();
  MovementStep::Vec grad = MovementStep::Vec::Zero();
  Eigen::Matrix<double, kNumMargins, 5> jac = Eigen::Matrix<double, kNumMargins, 5>::Zero();
  bool have = false;
  int evaluations = 0;

  void update(const double* x) {
    const MovementStep::Vec e = Eigen::Map<const MovementStep::Vec>(x);
    if (have && e == eta) return;
    st->first_derivatives(e, grad, jac);
    eta = e;
    have = true;
  }
};

double objective(unsigned n, const double* x, double* grad, void* data) {
  auto* cb = static_cast<Callback*>(data);
  ++cb->evaluations;
  if (grad) {
    cb->update(x);
    for (unsigned i = 0; i < n; ++i) grad[i] = cb->grad[i];
  }
  return cb->st->objective(Eigen::Map<const MovementStep::Vec>(x));
}

// NLopt's form c(x) ≤ 0: c = −(scaled margins).
void constraints(unsigned m, double* result, unsigned n, const double* x, double* grad, void* data) {
  auto* cb = static_cast<Callback*>(data);
  const MovementStep::Con g = cb->st->constraints(Eigen::Map<const MovementStep::Vec>(x));
  for (unsigned j = 0; j < m; ++j) result[j] = -g[j];
  if (grad) {
    cb->update(x);
    for (unsigned j = 0; j < m; ++j)
      for (unsigned i = 0; i < n; ++i) grad[j * n + i] = -cb->jac(j, i);
  }
}

class NloptStepSolver : public StepSolver {
 public:
  explicit NloptStepSolver(const EquilibriumOptions& opt) : opt_(opt) {}

  StepSolution solve(const MovementStep& step) override {
    StepSolution out;
    Callback cb{&step};
    nlopt::opt o(nlopt::LD_SLSQP, MovementStep::n);
    o.set_min_objective(objective, &cb);
    o.add_inequality_mconstraint(constraints, &cb, std::vector<double>(MovementStep::m, 0.0));
    o.set_xtol_rel(opt_.subproblem_tolerance);
    o.set_xtol_abs(std::vector<double>(MovementStep::n, opt_.subproblem_tolerance));
    o.set_ftol_abs(1e-3 * opt_.subproblem_tolerance * opt_.subproblem_tolerance);
    o.set_maxeval(5 * opt_.subproblem_max_iterations);
    std::vector<double> x(MovementStep::n, 0.0);
    double f = 0;
    nlopt::result res = nlopt::FAILURE;
    try {
      res = o.optimize(x, f);
      out.ok = res > 0;
      out.message = "NLopt result " + std::to_string(static_cast<int>(res));
    } catch (const nlopt::roundoff_limited&) {
      // The best point found is in x; find_equilibrium checks its gradient.
      out.ok = true;
      out.message = "NLopt roundoff-limited";
    } catch (const std::exception& e) {
      out.ok = false;
      out.message = std::string("NLopt: ") + e.what();
    }
    out.eta = Eigen::Map<const MovementStep::Vec>(x.data());
    out.iterations = cb.evaluations;
    if (res == nlopt::MAXEVAL_REACHED) out.ok = false;
    return out;
  }

 private:
  EquilibriumOptions opt_;
};

}  // namespace

std::unique_ptr<StepSolver> make_nlopt_step_solver(const EquilibriumOptions& opt) {
  return std::make_unique<NloptStepSolver>(opt);
}

}  // namespace softpinch::analysis
