// Global sensitivity analysis: the Sobol' estimators with their bootstrap and the Morris
// measures, at the size docs/sensitivity.md quotes (10^5 base rows, 10 inputs, 5 outputs,
// B = 1000 resamples), on one thread; the bootstrap is the cost.
#include <cmath>
#include <vector>

#include <benchmark/benchmark.h>

#include "softpinch/studies/sampling.hpp"
#include "softpinch/studies/sensitivity_design.hpp"
#include "softpinch/studies/sensitivity_indices.hpp"

namespace {

using namespace softpinch::studies;

constexpr int kInputs = 10, kOutputs = 5;

// Five smooth, different outputs of ten inputs, on the design's own Sobol' rows.
std::vector<SobolOutputValues> sobol_outputs(std::int64_t N) {
  std::vector<SobolOutputValues> out(kOutputs);
  for (auto& o : out) {
    o.f_A.resize(static_cast<size_t>(N));
    o.f_B.resize(static_cast<size_t>(N));
    o.f_AB.resize(static_cast<size_t>(N * kInputs));
  }
  std::vector<double> u(kInputs);
  for (std::int64_t i = 0; i < sobol_run_count(N, kInputs); ++i) {
    sobol_run_coordinates(1, i, kInputs, u);
    const SobolRun run = sobol_run(i, kInputs);
    for (int o = 0; o < kOutputs; ++o) {
      double f = 0;
      for (int k = 0; k < kInputs; ++k) f += std::sin((o + 1) * u[static_cast<size_t>(k)]) / (1 + k + o);
      f += u[0] * u[static_cast<size_t>(o + 1)];
      SobolOutputValues& v = out[static_cast<size_t>(o)];
      if (run.block == kSobolBlockA) v.f_A[static_cast<size_t>(run.base)] = f;
      else if (run.block == kSobolBlockB) v.f_B[static_cast<size_t>(run.base)] = f;
      else v.f_AB[static_cast<size_t>((run.block - 2) * N + run.base)] = f;
    }
  }
  return out;
}

void BM_SobolIndicesWithBootstrap(benchmark::State& state) {
  const std::int64_t N = state.range(0), B = state.range(1);
  const std::vector<SobolOutputValues> outputs = sobol_outputs(N);
  for (auto _ : state) benchmark::DoNotOptimize(sobol_indices(outputs, kInputs, {B, 0.95, 7, 1}));
  state.SetLabel(std::to_string(N) + " base rows, 10 inputs, 5 outputs, B = " + std::to_string(B) + ", 1 thread");
}
BENCHMARK(BM_SobolIndicesWithBootstrap)->Args({100000, 0})->Args({100000, 1000})->Unit(benchmark::kMillisecond);

void BM_MorrisIndicesWithBootstrap(benchmark::State& state) {
  const std::int64_t r = state.range(0);
  std::vector<double> f, u(kInputs);
  for (std::int64_t i = 0; i < morris_run_count(r, kInputs); ++i) {
    morris_run_coordinates(1, 4, i, kInputs, u);
    double y = 0;
    for (int k = 0; k < kInputs; ++k) y += std::sin(u[static_cast<size_t>(k)]) / (1 + k);
    f.push_back(y);
  }
  const std::vector<double> ee = morris_elementary_effects(1, 4, kInputs, r, f);
  for (auto _ : state)
    for (int o = 0; o < kOutputs; ++o) benchmark::DoNotOptimize(morris_indices(ee, kInputs, {1000, 0.95, 7, 1}));
  state.SetLabel(std::to_string(r) + " trajectories, 10 inputs, 5 outputs, B = 1000");
}
BENCHMARK(BM_MorrisIndicesWithBootstrap)->Arg(1000)->Unit(benchmark::kMillisecond);

}  // namespace
