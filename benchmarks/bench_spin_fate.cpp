// The spin's fate (docs/spin_fate.md): one return to the spin section Σ of the undamped paper
// motion (a period of dop853 at rtol 1e-10 with the crossing located), and the envelope
// followed from the paper's pose over 1e5 s (the command `softpinch track --envelope`); one
// return with its monodromy (the variational equations) and one orbit solve from the same
// turning point (`softpinch orbit paper --set c_phi=0`, without its check at tighter tolerances).
#include <benchmark/benchmark.h>

#include "paper_fixture.hpp"
#include "softpinch/analysis/closed_loop_orbit.hpp"
#include "softpinch/analysis/section_return.hpp"
#include "softpinch/analysis/spin_envelope.hpp"

namespace {

using namespace softpinch;

struct Undamped {
  Model model;
  StateVector<double> on_section;
  Undamped() : model(with_c_phi(0)), on_section(analysis::land_on_section(model, start(), {}).y) {}
  static Model with_c_phi(double c) {
    Parameters p = bench::paper_fixture().p;
    p.c_phi = c;
    return Model(p, bench::paper_fixture().pose.X.q);
  }
  // The paper's pose at rest: its transient starts the spin (as `track paper --set c_phi=0`).
  static StateVector<double> start() { return bench::paper_fixture().y0; }
};

const Undamped& undamped() {
  static const Undamped u;
  return u;
}

void BM_SectionReturn(benchmark::State& state) {
  const Undamped& u = undamped();
  analysis::SectionReturn r;
  for (auto _ : state) {
    r = analysis::next_return(u.model, u.on_section, {});
    benchmark::DoNotOptimize(r.y);
  }
  state.counters["period_s"] = r.period;
  state.counters["steps"] = static_cast<double>(r.steps);
}
BENCHMARK(BM_SectionReturn)->Unit(benchmark::kMicrosecond);

void BM_Envelope1e5s(benchmark::State& state) {
  const Undamped& u = undamped();
  analysis::EnvelopeOptions opt;
  opt.t_end = 1e5;
  analysis::EnvelopeResult e;
  for (auto _ : state) {
    e = analysis::follow_envelope(u.model, Undamped::start(), opt, [](const analysis::TrackRow&) {});
    benchmark::DoNotOptimize(e.y_end);
  }
  state.counters["periods_integrated"] = static_cast<double>(e.periods_integrated);
  state.counters["periods_covered"] = static_cast<double>(e.periods_covered);
}
BENCHMARK(BM_Envelope1e5s)->Unit(benchmark::kMillisecond)->Iterations(1);

void BM_ReturnWithMonodromy(benchmark::State& state) {
  const Undamped& u = undamped();
  const analysis::ClosedLoopOrbitProblem problem(u.model, analysis::VariationalControl{});
  analysis::ReturnStep st;
  for (auto _ : state) {
    st = problem.step(u.on_section);
    benchmark::DoNotOptimize(st.monodromy.data());
  }
  state.counters["period_s"] = st.period;
}
BENCHMARK(BM_ReturnWithMonodromy)->Unit(benchmark::kMillisecond);

void BM_OrbitSolve(benchmark::State& state) {
  const Undamped& u = undamped();
  const analysis::ClosedLoopOrbitProblem problem(u.model, analysis::VariationalControl{});
  analysis::OrbitSolve<StateVector<double>> o;
  for (auto _ : state) {
    o = analysis::solve_orbit(problem, u.on_section, analysis::OrbitOptions{});
    benchmark::DoNotOptimize(o.period);
  }
  state.counters["newton_steps"] = o.iterations;
  state.counters["search_steps"] = o.search_iterations;
}
BENCHMARK(BM_OrbitSolve)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
