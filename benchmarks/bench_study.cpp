// Parameter studies: what one sample costs beyond its simulation (unsampled, and sampled as
// the sample samples it), and the throughput of the shipped spin_map with 1 and 2 threads
// (reports/studies.md).
#include <filesystem>
#include <utility>

#include <benchmark/benchmark.h>

#include "softpinch/io/initial_state.hpp"
#include "softpinch/studies/study_run.hpp"
#include "softpinch/studies/study_sample.hpp"

namespace {

using namespace softpinch;
using namespace softpinch::studies;
using namespace softpinch::io;

const StudyDesign& spin_map() {
  static const StudyDesign d = load_study("spin_map");
  return d;
}

// Sample 7 of spin_map: c_phi = 0 (never settles) with a spin kick, the full 10 s run.
constexpr std::int64_t kSample = 7;

// The sample's scenario and initial state, built once for the simulation benchmarks.
struct SampleRun {
  Scenario scenario;
  InitialState init;
};
SampleRun sample_run() {
  SampleInputs in;
  sample_inputs(spin_map(), kSample, in);
  Scenario s = sample_scenario(spin_map(), in);
  InitialState init = initial_state(s);
  return {std::move(s), std::move(init)};
}

// The simulation alone, exactly as the sample runs it, with no sampling at all.
void BM_SpinMapSimulationOnly(benchmark::State& state) {
  const SampleRun run = sample_run();
  SimulationOptions opt = run.scenario.sim;
  opt.dt_out = 0;
  for (auto _ : state) benchmark::DoNotOptimize(simulate(run.init.model, run.init.y0, opt).final_state);
  state.SetLabel("c_phi = " + std::to_string(run.scenario.params.c_phi) +
                 ", spin_rate0 = " + std::to_string(run.scenario.velocity.spin_rate));
}
BENCHMARK(BM_SpinMapSimulationOnly)->Unit(benchmark::kMillisecond);

// The same simulation read every spin_sample_spacing (as the sample reads it) by a sink
// that keeps nothing: what the dense output itself costs. dopri5's costs no evaluations;
// dop853's costs three for each step that holds a sample.
void BM_SpinMapSimulationSampled(benchmark::State& state) {
  const SampleRun run = sample_run();
  SimulationOptions opt = run.scenario.sim;
  opt.dt_out = spin_map().evaluate.spin_sample_spacing;
  double sum = 0;
  for (auto _ : state) {
    const SimulationResult r =
        simulate(run.init.model, run.init.y0, opt, [&](double, const StateVector<double>& y) { sum += y[0]; });
    benchmark::DoNotOptimize(r.final_state);
  }
  benchmark::DoNotOptimize(sum);
}
BENCHMARK(BM_SpinMapSimulationSampled)->Unit(benchmark::kMillisecond);

// The whole sample: inputs, scenario, pose, the sampled run, spin metrics and the CSV row.
void BM_SpinMapSample(benchmark::State& state) {
  SampleWorkspace w;
  for (auto _ : state) {
    const SampleResult r = evaluate_sample(spin_map(), kSample, w);
    benchmark::DoNotOptimize(samples_csv_row(spin_map(), r));
  }
}
BENCHMARK(BM_SpinMapSample)->Unit(benchmark::kMillisecond);

// The shipped spin_map (every sample) written to a fresh folder, with N threads.
void BM_SpinMapStudy(benchmark::State& state) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "softpinch_bench_spin_map";
  StudyRunOptions opt;
  opt.dir = dir;
  opt.threads = static_cast<int>(state.range(0));
  opt.fresh = true;
  for (auto _ : state) benchmark::DoNotOptimize(run_study(spin_map(), opt).evaluated);
  state.counters["samples_per_s"] = benchmark::Counter(static_cast<double>(state.iterations() * spin_map().sample_count()),
                                                       benchmark::Counter::kIsRate);
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_SpinMapStudy)->Arg(1)->Arg(2)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

}  // namespace
