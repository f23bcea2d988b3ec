// The hot path: one right-hand side (forward dynamics with the rolling multipliers), one
// Dormand–Prince step, and a whole 6 s run of the paper's scenario at rtol 1e-8.
#include <benchmark/benchmark.h>

#include "softpinch/pose.hpp"
#include "softpinch/simulator.hpp"

namespace {

using namespace softpinch;

struct PaperFixture {
  Parameters p;
  Pose pose = build_initial_pose(p, PoseSpec{});
  Model model{p, pose.X.q};
  StateVector<double> y0 = make_state(pose.X, Vec5<double>(Vec5<double>::Zero()));
  StateVector<double> moving;  // 0.3 s into the run: every velocity and force non-zero

  PaperFixture() {
    SimulationOptions opt;
    opt.t_end = 0.3;
    opt.dt_out = 0;
    moving = simulate(model, y0, opt).final_state;
  }
};

const PaperFixture& fixture() {
  static const PaperFixture f;
  return f;
}

void BM_RightHandSide(benchmark::State& state) {
  const PaperFixture& f = fixture();
  Workspace<double> ws;
  StateVector<double> ydot;
  StateVector<double> y = f.moving;
  for (auto _ : state) {
    benchmark::DoNotOptimize(y);
    closed_loop_rhs(f.model, y, ws, ydot);
    benchmark::DoNotOptimize(ydot);
  }
}
BENCHMARK(BM_RightHandSide);

struct Rhs {
  const Model* m;
  Workspace<double>* ws;
  void operator()(double, const StateVector<double>& y, StateVector<double>& dy) const { closed_loop_rhs(*m, y, *ws, dy); }
};
struct Normalise {
  void operator()(StateVector<double>& y) const { y.segment<4>(StateIndex::quat).normalize(); }
};

// MuJoCo-style: restore a saved state, then time a batch of accepted steps.
void BM_Dopri5Step(benchmark::State& state) {
  const PaperFixture& f = fixture();
  Workspace<double> ws;
  StepControl ctl;
  constexpr int kBatch = 100;
  DormandPrince5<kNy, Rhs, Normalise> stepper(Rhs{&f.model, &ws}, {}, ctl);
  for (auto _ : state) {
    state.PauseTiming();
    stepper.reset(0.3, f.moving);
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
  const PaperFixture& f = fixture();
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
