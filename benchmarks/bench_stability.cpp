// Linearisation at an equilibrium: the 14-state Jacobian exactly (dual numbers) and by
// central differences, and the eigen-decomposition.
#include <benchmark/benchmark.h>

#include <Eigen/Eigenvalues>

#include "softpinch/analysis/stability.hpp"
#include "softpinch/pose.hpp"
#include "softpinch/simulator.hpp"

namespace {

using namespace softpinch;

struct RestFixture {
  Parameters p;
  Pose pose = build_initial_pose(p, PoseSpec{});
  Model model{p, pose.X.q};
  Configuration<double> X;  // the end of a 30 s run: at rest to about 1e-11

  RestFixture() {
    SimulationOptions opt;
    opt.t_end = 30;
    opt.dt_out = 0;
    X = configuration_of(simulate(model, make_state(pose.X, Vec5<double>(Vec5<double>::Zero())), opt).final_state);
  }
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
