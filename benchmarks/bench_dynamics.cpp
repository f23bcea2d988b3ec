// The hot path: one right-hand side (forward dynamics with the rolling multipliers), one
// Dormand–Prince step, and a whole 6 s run of the paper's scenario at rtol 1e-8.
#include <benchmark/benchmark.h>

#include "paper_fixture.hpp"

namespace {

using namespace softpinch;

// 0.3 s into the run every velocity and force is non-zero.
const StateVector<double>& moving_state() {
  static const StateVector<double> y = bench::paper_fixture().state_at(0.3);
  return y;
}

void BM_RightHandSide(benchmark::State& state) {
  const bench::PaperFixture& f = bench::paper_fixture();
  Workspace<double> ws;
  StateVector<double> ydot;
  StateVector<double> y = moving_state();
  for (auto _ : state) {
    benchmark::DoNotOptimize(y);
    closed_loop_rhs(f.model, y, ws, ydot);
    benchmark::DoNotOptimize(ydot);
  }
}
BENCHMARK(BM_RightHandSide);

// MuJoCo-style: restore a saved state, then time a batch of accepted steps.
void BM_Dopri5Step(benchmark::State& state) {
  const bench::PaperFixture& f = bench::paper_fixture();
  Workspace<double> ws;
  StepControl ctl;
  constexpr int kBatch = 100;
  DormandPrince5<kNy, ClosedLoopOde, NormaliseQuaternion> stepper(ClosedLoopOde{&f.model, &ws}, {}, ctl);
  for (auto _ : state) {
    state.PauseTiming();
    stepper.reset(0.3, moving_state());
    state.ResumeTiming();
    for (int i = 0; i < kBatch; ++i) stepper.step(1e9);
    benchmark::DoNotOptimize(stepper.y());
  }
  state.SetItemsProcessed(state.iterations() * kBatch);
  state.counters["step"] = benchmark::Counter(static_cast<double>(state.iterations() * kBatch),
                                              benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_Dopri5Step);

void BM_PaperSimulation6s(benchmark::State& state) {
  const bench::PaperFixture& f = bench::paper_fixture();
  SimulationOptions opt;
  opt.t_end = 6.0;
  opt.dt_out = 0;
  opt.control.rtol = 1e-8;
  long steps = 0;
  for (auto _ : state) {
    const SimulationResult r = simulate(f.model, f.y0, opt);
    steps = r.steps;
    benchmark::DoNotOptimize(r.final_state);
  }
  state.counters["steps"] = static_cast<double>(steps);
  state.SetLabel("rtol 1e-8, t_end 6 s");
}
BENCHMARK(BM_PaperSimulation6s)->Unit(benchmark::kMillisecond);

}  // namespace
