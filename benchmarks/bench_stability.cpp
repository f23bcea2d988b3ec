// Linearisation at an equilibrium: the 14-state Jacobian exactly (dual numbers) and by
// central differences, and the eigen-decomposition.
#include <benchmark/benchmark.h>

#include <Eigen/Eigenvalues>

#include "softpinch/analysis/stability.hpp"
#include "paper_fixture.hpp"

namespace {

using namespace softpinch;

// The end of a 30 s run: at rest to about 1e-11.
struct RestFixture {
  const Model& model = bench::paper_fixture().model;
  Configuration<double> X = configuration_of(bench::paper_fixture().state_at(30.0));
};

const RestFixture& fixture() {
  static const RestFixture f;
  return f;
}

void BM_JacobianExact(benchmark::State& state) {
  const RestFixture& f = fixture();
  for (auto _ : state) benchmark::DoNotOptimize(analysis::closed_loop_jacobian(f.model, f.X));
}
BENCHMARK(BM_JacobianExact)->Unit(benchmark::kMicrosecond);

void BM_JacobianFiniteDifference(benchmark::State& state) {
  const RestFixture& f = fixture();
  for (auto _ : state) benchmark::DoNotOptimize(analysis::closed_loop_jacobian_fd(f.model, f.X));
}
BENCHMARK(BM_JacobianFiniteDifference)->Unit(benchmark::kMicrosecond);

void BM_Eigendecomposition(benchmark::State& state) {
  const RestFixture& f = fixture();
  const analysis::Matrix14 J = analysis::closed_loop_jacobian(f.model, f.X);
  for (auto _ : state) {
    Eigen::EigenSolver<analysis::Matrix14> es(J, true);
    benchmark::DoNotOptimize(es.eigenvalues());
  }
}
BENCHMARK(BM_Eigendecomposition)->Unit(benchmark::kMicrosecond);

void BM_AnalyseStability(benchmark::State& state) {
  const RestFixture& f = fixture();
  for (auto _ : state) benchmark::DoNotOptimize(analysis::analyse_stability(f.model, f.X).spin);
}
BENCHMARK(BM_AnalyseStability)->Unit(benchmark::kMicrosecond);

}  // namespace
