// Equilibria: the pieces of one minimising-movement step (exact derivatives, one Ipopt and
// one SLSQP solve), the Newton polish, and whole find_equilibrium runs for the paper's pose
// and the centred one (`paper` and `centred`), each with the Newton steps (StepSolve::newton,
// the default) and with the reference (StepSolve::solver: every step by the solver), so one
// run measures both: BM_FindEquilibrium{Paper,Centred}/{ipopt,nlopt}/{newton,reference}.
#include <string>

#include <benchmark/benchmark.h>

#include "softpinch/analysis/equilibrium.hpp"
#include "softpinch/pose.hpp"
#include "softpinch/simulator.hpp"

namespace {

using namespace softpinch;
using namespace softpinch::analysis;

// `centred` is `paper` with the contacts centred on the faces: (Z1 + Z2)/2 = 0.
PoseSpec centred_pose() {
  PoseSpec spec;
  spec.mean_Z = 0;
  return spec;
}

struct Fixture {
  Parameters p;
  Pose pose = build_initial_pose(p, PoseSpec{});
  Pose centred = build_initial_pose(p, centred_pose());
  Model centred_model{p, centred.X.q};
  Model model{p, pose.X.q};
  MovementStep step = make_movement_step(model, pose.X, 2e-3, EquilibriumOptions{});
  Configuration<double> rest = [this] {
    SimulationOptions o;
    o.t_end = 30;
    o.dt_out = 0;
    return polish_equilibrium(model, configuration_of(simulate(model, make_state(pose.X, Vec5<double>(Vec5<double>::Zero())), o).final_state)).X;
  }();
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

void BM_BalanceResidual(benchmark::State& state) {
  const Fixture& f = fixture();
  for (auto _ : state) benchmark::DoNotOptimize(balance_residual(f.model, f.rest));
}
BENCHMARK(BM_BalanceResidual)->Unit(benchmark::kMicrosecond);

void BM_BalanceLinearisation(benchmark::State& state) {
  const Fixture& f = fixture();
  for (auto _ : state) benchmark::DoNotOptimize(balance_linearisation(f.model, f.rest).J);
}
BENCHMARK(BM_BalanceLinearisation)->Unit(benchmark::kMicrosecond);

void BM_AdmissibleLinearisation(benchmark::State& state) {
  const Fixture& f = fixture();
  for (auto _ : state) benchmark::DoNotOptimize(admissible_linearisation(f.model, f.rest).JN);
}
BENCHMARK(BM_AdmissibleLinearisation)->Unit(benchmark::kMicrosecond);

void BM_StepFirstDerivatives(benchmark::State& state) {
  const Fixture& f = fixture();
  MovementStep::Vec eta = MovementStep::Vec::Constant(0.3), g;
  Eigen::Matrix<double, 14, 5> J;
  for (auto _ : state) {
    f.step.first_derivatives(eta, g, J);
    benchmark::DoNotOptimize(g);
  }
}
BENCHMARK(BM_StepFirstDerivatives)->Unit(benchmark::kMicrosecond);

void BM_StepLagrangianHessian(benchmark::State& state) {
  const Fixture& f = fixture();
  const MovementStep::Vec eta = MovementStep::Vec::Constant(0.3);
  const MovementStep::Con mu = MovementStep::Con::Constant(0.1);
  for (auto _ : state) benchmark::DoNotOptimize(f.step.lagrangian_hessian(eta, 1.0, mu));
}
BENCHMARK(BM_StepLagrangianHessian)->Unit(benchmark::kMicrosecond);

void step_solve(benchmark::State& state, EquilibriumSolver s) {
  const Fixture& f = fixture();
  EquilibriumOptions opt;
  opt.solver = s;
  auto solver = make_step_solver(opt);
  for (auto _ : state) benchmark::DoNotOptimize(solver->solve(f.step).eta);
}
void BM_StepSolveIpopt(benchmark::State& state) { step_solve(state, EquilibriumSolver::ipopt); }
void BM_StepSolveNlopt(benchmark::State& state) { step_solve(state, EquilibriumSolver::nlopt); }
BENCHMARK(BM_StepSolveIpopt)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_StepSolveNlopt)->Unit(benchmark::kMicrosecond);

void BM_PolishFromKick(benchmark::State& state) {
  const Fixture& f = fixture();
  Vec9<double> kick;
  kick << 1e-4, -2e-4, 1e-4, 1e-6, -1e-6, 2e-6, 1e-4, -1e-4, 2e-4;
  const Configuration<double> X = retract(f.rest, kick);
  for (auto _ : state) benchmark::DoNotOptimize(polish_equilibrium(f.model, X).X);
}
BENCHMARK(BM_PolishFromKick)->Unit(benchmark::kMillisecond);

void find(benchmark::State& state, bool centred, EquilibriumSolver s, StepSolve how) {
  const Fixture& f = fixture();
  const Model& model = centred ? f.centred_model : f.model;
  const Configuration<double>& start = centred ? f.centred.X : f.pose.X;
  EquilibriumOptions opt;
  opt.solver = s;
  opt.step_solve = how;
  for (auto _ : state) {
    const Equilibrium e = find_equilibrium(model, start, opt);
    if (!e.converged) state.SkipWithError(e.message.c_str());
    state.counters["steps"] = e.iterations;
    state.counters["newton_steps"] = e.newton_steps;
    state.counters["solver_steps"] = e.solver_steps;
    benchmark::DoNotOptimize(e.X);
  }
}

// The reference with Ipopt on `paper` takes seconds: one iteration per repetition.
[[maybe_unused]] const int registered = [] {
  for (bool centred : {false, true})
    for (EquilibriumSolver s : {EquilibriumSolver::ipopt, EquilibriumSolver::nlopt})
      for (StepSolve how : {StepSolve::newton, StepSolve::solver}) {
        const std::string name = std::string("BM_FindEquilibrium") + (centred ? "Centred/" : "Paper/") +
                                 std::string(solver_name(s)) + (how == StepSolve::newton ? "/newton" : "/reference");
        auto* b = benchmark::RegisterBenchmark(name.c_str(), find, centred, s, how)->Unit(benchmark::kMillisecond);
        if (!centred && s == EquilibriumSolver::ipopt && how == StepSolve::solver) b->Iterations(1);
      }
  return 0;
}();

}  // namespace
