// The minimising-movement sub-problem with Ipopt: exact gradient, constraint Jacobian and
// Hessian of the Lagrangian (equilibrium.hpp).
//
// Thread safety. Debian's Ipopt 3.11 solves with the sequential MUMPS, whose Fortran state
// is global: two solves at once in one process crash. Every call into Ipopt here (creating
// the application, solving, destroying it) holds one process-wide lock, so parallel callers
// (a study's threads) are serialised rather than crashed. NLopt needs no lock.
#include <mutex>

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

#include "softpinch/stop_request.hpp"
#include "softpinch/analysis/equilibrium.hpp"

namespace softpinch::analysis {

namespace {

using Ipopt::Index;
using Ipopt::Number;

std::mutex& ipopt_mutex() {
  static std::mutex m;
  return m;
}

class StepNlp : public Ipopt::TNLP {
 public:
  StepNlp() { eta_.setZero(); }
  void set_step(const MovementStep* st) {
    st_ = st;
    have_ = false;
  }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& style) override {
    n = MovementStep::n;
    m = MovementStep::m;
    nnz_jac_g = n * m;
    nnz_h_lag = n * (n + 1) / 2;
    style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l, Number* g_u) override {
    for (Index i = 0; i < n; ++i) { x_l[i] = -2e19; x_u[i] = 2e19; }
    for (Index j = 0; j < m; ++j) { g_l[j] = 0; g_u[j] = 2e19; }
    return true;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool, Number*, Number*, Index, bool, Number*) override {
    if (init_x)
      for (Index i = 0; i < n; ++i) x[i] = 0;
    return true;
  }

  bool eval_f(Index, const Number* x, bool, Number& f) override {
    f = st_->objective(vec(x));
    return std::isfinite(f);
  }

  bool eval_grad_f(Index n, const Number* x, bool, Number* grad) override {
    update(x);
    for (Index i = 0; i < n; ++i) grad[i] = grad_[i];
    return grad_.allFinite();
  }

  bool eval_g(Index, const Number* x, bool, Index m, Number* g) override {
    const MovementStep::Con c = st_->constraints(vec(x));
    for (Index j = 0; j < m; ++j) g[j] = c[j];
    return c.allFinite();
  }

  bool eval_jac_g(Index n, const Number* x, bool, Index m, Index, Index* iRow, Index* jCol, Number* values) override {
    if (!values) {
      for (Index j = 0; j < m; ++j)
        for (Index i = 0; i < n; ++i) { iRow[j * n + i] = j; jCol[j * n + i] = i; }
      return true;
    }
    update(x);
    for (Index j = 0; j < m; ++j)
      for (Index i = 0; i < n; ++i) values[j * n + i] = jac_(j, i);
    return jac_.allFinite();
  }

  bool eval_h(Index n, const Number* x, bool, Number obj_factor, Index m, const Number* lambda, bool, Index,
              Index* iRow, Index* jCol, Number* values) override {
    if (!values) {
      Index k = 0;
      for (Index i = 0; i < n; ++i)
        for (Index j = 0; j <= i; ++j) { iRow[k] = i; jCol[k] = j; ++k; }
      return true;
    }
    MovementStep::Con mu;
    for (Index j = 0; j < m; ++j) mu[j] = lambda[j];
    const Eigen::Matrix<double, 5, 5> H = st_->lagrangian_hessian(vec(x), obj_factor, mu);
    Index k = 0;
    for (Index i = 0; i < n; ++i)
      for (Index j = 0; j <= i; ++j) values[k++] = H(i, j);
    return H.allFinite();
  }

  void finalize_solution(Ipopt::SolverReturn status, Index, const Number* x, const Number*, const Number*, Index,
                         const Number*, const Number*, Number, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    status_ = status;
    solution_ = vec(x);
  }

  // A stop request ends the solve at Ipopt's next iteration (User_Requested_Stop).
  bool intermediate_callback(Ipopt::AlgorithmMode, Index, Number, Number, Number, Number, Number, Number, Number,
                             Number, Index, const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    return !stop_requested();
  }

  MovementStep::Vec solution_ = MovementStep::Vec::Zero();
  Ipopt::SolverReturn status_ = Ipopt::INTERNAL_ERROR;

 private:
  static MovementStep::Vec vec(const Number* x) { return Eigen::Map<const MovementStep::Vec>(x); }

  // Gradient and Jacobian share one pass of dual numbers.
  void update(const Number* x) {
    const MovementStep::Vec e = vec(x);
    if (have_ && e == eta_) return;
    st_->first_derivatives(e, grad_, jac_);
    eta_ = e;
    have_ = true;
  }

  const MovementStep* st_ = nullptr;
  bool have_ = false;
  MovementStep::Vec eta_, grad_;
  Eigen::Matrix<double, kNumMargins, 5> jac_;
};

class IpoptStepSolver : public StepSolver {
 public:
  // Constructed and destroyed under ipopt_mutex() (make_ipopt_step_solver).
  explicit IpoptStepSolver(const EquilibriumOptions& opt) : app_(IpoptApplicationFactory()) {
    Ipopt::SmartPtr<Ipopt::OptionsList> o = app_->Options();
    o->SetIntegerValue("print_level", 0);
    o->SetStringValue("sb", "yes");
    o->SetStringValue("hessian_approximation", "exact");
    o->SetStringValue("nlp_scaling_method", "none");
    o->SetStringValue("mu_strategy", "adaptive");
    // η is O(1) by construction; the barrier's bias on it is of the order of μ.
    o->SetNumericValue("tol", opt.subproblem_tolerance);
    o->SetNumericValue("dual_inf_tol", opt.subproblem_tolerance);
    o->SetNumericValue("constr_viol_tol", 1e-12);
    o->SetNumericValue("compl_inf_tol", 1e-12);
    o->SetNumericValue("mu_min", 1e-16);
    o->SetIntegerValue("mumps_mem_percent", 5);
    o->SetNumericValue("acceptable_tol", opt.subproblem_accept);
    o->SetIntegerValue("acceptable_iter", 3);
    o->SetIntegerValue("max_iter", opt.subproblem_max_iterations);
    ok_ = app_->Initialize("") == Ipopt::Solve_Succeeded;
  }

  ~IpoptStepSolver() override {
    const std::lock_guard<std::mutex> lock(ipopt_mutex());
    nlp_ = nullptr;
    app_ = nullptr;
  }

  StepSolution solve(const MovementStep& step) override {
    const std::lock_guard<std::mutex> lock(ipopt_mutex());
    StepSolution out;
    if (!ok_) {
      out.message = "Ipopt did not initialise";
      return out;
    }
    // One TNLP for every step: after the first solve Ipopt re-uses its structures
    // (ReOptimizeTNLP), which saves most of a solve's set-up time.
    nlp_->set_step(&step);
    const Ipopt::SmartPtr<Ipopt::TNLP> tnlp(Ipopt::GetRawPtr(nlp_));
    const Ipopt::ApplicationReturnStatus status = first_ ? app_->OptimizeTNLP(tnlp) : app_->ReOptimizeTNLP(tnlp);
    first_ = false;
    nlp_->set_step(nullptr);
    out.eta = nlp_->solution_;
    if (Ipopt::IsValid(app_->Statistics())) out.iterations = app_->Statistics()->IterationCount();
    out.ok = status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level;
    out.message = "Ipopt status " + std::to_string(static_cast<int>(status));
    return out;
  }

 private:
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app_;
  Ipopt::SmartPtr<StepNlp> nlp_ = new StepNlp();
  bool ok_ = false;
  bool first_ = true;
};

}  // namespace

std::unique_ptr<StepSolver> make_ipopt_step_solver(const EquilibriumOptions& opt) {
  const std::lock_guard<std::mutex> lock(ipopt_mutex());
  return std::make_unique<IpoptStepSolver>(opt);
}

}  // namespace softpinch::analysis
