// The hot path: one right-hand side (forward dynamics with the rolling multipliers), the
// exact state Jacobian, one step of each adaptive method (Dormand–Prince 5 and 8, RODAS4,
// ROS34PW2 while its step changes and while it is held at h_max),
// a whole 6 s run of the paper's scenario at rtol 1e-8, 10 s runs of the shipped settings
// with each method, and 10 s runs over the decades of the spin viscosity (steps,
// right-hand sides and the final state's error against a tight reference as counters).
#include <benchmark/benchmark.h>

#include <cmath>
#include <string>

#include "paper_fixture.hpp"

namespace {

using namespace softpinch;

// 0.3 s into the run every velocity and force is non-zero.
const StateVector<double>& moving_state() {
  static const StateVector<double> y = bench::paper_fixture().state_at(0.3);
  return y;
}

// Times EVALUATE(model, y, ws, out) at the moving state: a workspace WS and a result OUT
// made once, y and OUT kept from being optimised away.
template <class WS, class Out, class Evaluate>
void time_at_moving_state(benchmark::State& state, Evaluate&& evaluate) {
  const bench::PaperFixture& f = bench::paper_fixture();
  WS ws;
  Out out;
  StateVector<double> y = moving_state();
  for (auto _ : state) {
    benchmark::DoNotOptimize(y);
    evaluate(f.model, y, ws, out);
    benchmark::DoNotOptimize(out);
  }
}

void BM_RightHandSide(benchmark::State& state) {
  time_at_moving_state<Workspace<double>, StateVector<double>>(state, [](auto&... a) { closed_loop_rhs(a...); });
}
BENCHMARK(BM_RightHandSide);

// The exact state Jacobian the stiff method takes at each step: one Jet<15> pass.
void BM_StateJacobian(benchmark::State& state) {
  time_at_moving_state<JacobianWorkspace, StateMatrix>(
      state, [](auto&... a) { closed_loop_state_jacobian(a...); });
}
BENCHMARK(BM_StateJacobian);

// The same Jacobian as it was taken before, one Dual<double> pass per column (the same bits):
// what the Jet pass saves.
void BM_StateJacobianDualPasses(benchmark::State& state) {
  time_at_moving_state<Workspace<Dual<double>>, StateMatrix>(
      state, [](const Model& m, const StateVector<double>& y, Workspace<Dual<double>>& ws, StateMatrix& J) {
        StateVector<Dual<double>> yd, fd;
        for (int i = 0; i < kNy; ++i) yd[i] = Dual<double>(y[i], 0.0);
        for (int j = 0; j < StateIndex::dissipated; ++j) {
          yd[j].der = 1;
          closed_loop_rhs(m, yd, ws, fd);
          for (int i = 0; i < kNy; ++i) J(i, j) = fd[i].der;
          yd[j].der = 0;
        }
        J.col(StateIndex::dissipated).setZero();
      });
}
BENCHMARK(BM_StateJacobianDualPasses);

// MuJoCo-style: restore a saved state (the moving state 0.3 s in, or Y0 at T0), then time a
// batch of accepted steps of STEPPER.
template <class Stepper>
void accepted_steps(benchmark::State& state, Stepper& stepper, double t0 = 0.3,
                    const StateVector<double>& y0 = moving_state()) {
  constexpr int kBatch = 100;
  for (auto _ : state) {
    state.PauseTiming();
    stepper.reset(t0, y0);
    state.ResumeTiming();
    for (int i = 0; i < kBatch; ++i) stepper.step(1e9);
    benchmark::DoNotOptimize(stepper.y());
  }
  state.SetItemsProcessed(state.iterations() * kBatch);
  state.counters["step"] = benchmark::Counter(static_cast<double>(state.iterations() * kBatch),
                                              benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

template <template <int, class, class> class Stepper>
void explicit_steps(benchmark::State& state) {
  const bench::PaperFixture& f = bench::paper_fixture();
  Workspace<double> ws;
  Stepper<kNy, ClosedLoopOde, NormaliseQuaternion> stepper(ClosedLoopOde{&f.model, &ws}, {}, StepControl{});
  accepted_steps(state, stepper);
}

void BM_Dopri5Step(benchmark::State& state) { explicit_steps<DormandPrince5>(state); }
BENCHMARK(BM_Dopri5Step);

void BM_Dop853Step(benchmark::State& state) { explicit_steps<DormandPrince853>(state); }
BENCHMARK(BM_Dop853Step);

// A stiff method STEPPER of the closed loop, with its exact Jacobian, made with CTL.
template <template <int, class, class, class> class Stepper>
struct ClosedLoopStiff {
  Workspace<double> ws;
  JacobianWorkspace dual_ws;
  Stepper<kNy, ClosedLoopOde, ClosedLoopJacobian, NormaliseQuaternion> stepper;
  ClosedLoopStiff(const Model& m, const StepControl& ctl)
      : stepper(ClosedLoopOde{&m, &ws}, ClosedLoopJacobian{&m, &dual_ws}, {}, ctl) {}
};

void BM_Rodas4Step(benchmark::State& state) {
  ClosedLoopStiff<Rodas4> s(bench::paper_fixture().model, StepControl{});
  accepted_steps(state, s.stepper);
}
BENCHMARK(BM_Rodas4Step);

// ROS34PW2 from the moving state: its step changes every step, so each refactors E (and
// every 50th takes a Jacobian).
void BM_Ros34pw2Step(benchmark::State& state) {
  ClosedLoopStiff<Ros34pw2> s(bench::paper_fixture().model, StepControl{});
  accepted_steps(state, s.stepper);
}
BENCHMARK(BM_Ros34pw2Step);

// ROS34PW2 where method = auto runs it: the paper's slow motion 6 s in, every step at
// h_max = 10 ms, one E and its inverse for all of them and a Jacobian every 50.
void BM_Ros34pw2StepAtHMax(benchmark::State& state) {
  const bench::PaperFixture& f = bench::paper_fixture();
  static const StateVector<double> y6 = f.state_at(6.0);
  StepControl ctl;
  ctl.h_initial = ctl.h_max;
  ClosedLoopStiff<Ros34pw2> s(f.model, ctl);
  accepted_steps(state, s.stepper, 6.0, y6);
  state.counters["jacobians_per_100"] =
      static_cast<double>(s.stepper.jacobians()) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_Ros34pw2StepAtHMax);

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

// 10 s from the paper's pose (rtol 1e-8, atol 1e-10, no samples) with one method: the
// damped paper run, the centred contacts, c_φ = 0 (undamped spin) and the stiffest shipped
// tips (k1 = k2 = 1e6, stiffness_damping_map's upper end).
struct TenSecondCase {
  const char* name;
  Parameters p;
  PoseSpec spec;
};
TenSecondCase ten_second_case(int i) {
  TenSecondCase c{"paper", Parameters{}, PoseSpec{}};
  if (i == 1) { c.name = "centred"; c.spec.mean_Z = 0; }
  if (i == 2) { c.name = "undamped"; c.p.c_phi = 0; }
  if (i == 3) { c.name = "k=1e6"; c.p.k1 = c.p.k2 = 1e6; }
  return c;
}

// The reference is dop853 at rtol 1e-13 (h_max 1 ms); where the spin viscosity makes that
// cost some 1e9 steps (c_φ > 1), rodas4 at rtol 1e-12 with the same h_max.
void ten_seconds(benchmark::State& state, const TenSecondCase& c, Method method, int rtol_exponent) {
  const Pose pose = build_initial_pose(c.p, c.spec);
  const Model model(c.p, pose.X.q);
  const StateVector<double> y0 = make_state(pose.X, Vec5<double>(Vec5<double>::Zero()));
  SimulationOptions ref;
  ref.t_end = 10.0;
  ref.dt_out = 0;
  const bool stiff = c.p.c_phi > 1;
  ref.method = stiff ? Method::rodas4 : Method::dop853;
  ref.control.rtol = stiff ? 1e-12 : 1e-13;
  ref.control.atol = 1e-15;
  ref.control.h_max = 1e-3;
  const StateVector<double> y_ref = simulate(model, y0, ref).final_state;
  SimulationOptions opt;
  opt.t_end = 10.0;
  opt.dt_out = 0;
  opt.method = method;
  opt.control.rtol = std::stod("1e-" + std::to_string(rtol_exponent));  // the literal's double
  SimulationResult r;
  for (auto _ : state) {
    r = simulate(model, y0, opt);
    benchmark::DoNotOptimize(r.final_state);
  }
  state.counters["steps"] = static_cast<double>(r.steps);
  state.counters["rejected"] = static_cast<double>(r.rejected_steps);
  state.counters["rhs"] = static_cast<double>(r.rhs_evaluations);
  // The error of the final state, component by component relative to max(|y_ref,i|, 1e-3 |y_ref|_∞).
  const double floor = 1e-3 * y_ref.cwiseAbs().maxCoeff();
  state.counters["error"] =
      ((r.final_state - y_ref).cwiseAbs().array() / y_ref.cwiseAbs().cwiseMax(floor).array()).maxCoeff();
  const std::string tolerance = rtol_exponent == 8 ? "" : ", rtol 1e-" + std::to_string(rtol_exponent);
  state.SetLabel(std::string(c.name) + ", " + std::string(method_name(opt.method)) + tolerance + ", " +
                 std::string(status_name(r.status)));
}

// Arguments: case, method (0 dopri5, 1 dop853, 2 auto); rtol 1e-8, the scenarios' default.
void BM_TenSeconds(benchmark::State& state) {
  constexpr Method kMethods[] = {Method::dopri5, Method::dop853, Method::automatic};
  ten_seconds(state, ten_second_case(static_cast<int>(state.range(0))), kMethods[state.range(1)], 8);
}
BENCHMARK(BM_TenSeconds)->ArgsProduct({{0, 1, 2, 3}, {0, 1, 2}})->Unit(benchmark::kMillisecond);

// dop853 at looser tolerances (arguments: case, −log10 rtol), to set its cost beside
// dopri5's at rtol 1e-8 for the same accuracy: at one rtol the two methods' errors differ
// by orders of magnitude (the error counter of each).
void BM_TenSecondsDop853AtRtol(benchmark::State& state) {
  ten_seconds(state, ten_second_case(static_cast<int>(state.range(0))), Method::dop853,
              static_cast<int>(state.range(1)));
}
BENCHMARK(BM_TenSecondsDop853AtRtol)->ArgsProduct({{0, 2}, {6, 7}})->Unit(benchmark::kMillisecond);

// The paper's 10 s run over the decades of the spin viscosity (arguments: log10 c_φ [N m s],
// method 0 dopri5, 1 rodas4, 2 auto, 3 ros34pw2; rtol 1e-8). dopri5 is stability-limited
// from c_φ ≈ 1e-1 on, and left out above 10 (c_φ = 1e3 would take minutes per run).
void BM_SpinViscosityDecades(benchmark::State& state) {
  TenSecondCase c = ten_second_case(0);
  c.p.c_phi = std::pow(10.0, static_cast<double>(state.range(0)));
  c.name = "paper";
  constexpr Method kMethods[] = {Method::dopri5, Method::rodas4, Method::automatic, Method::ros34pw2};
  ten_seconds(state, c, kMethods[state.range(1)], 8);
  state.counters["c_phi"] = c.p.c_phi;
}
BENCHMARK(BM_SpinViscosityDecades)
    ->Args({-3, 0})->Args({-2, 0})->Args({-1, 0})->Args({0, 0})->Args({1, 0})
    ->Args({-3, 1})->Args({-2, 1})->Args({-1, 1})->Args({0, 1})->Args({1, 1})->Args({3, 1})->Args({5, 1})
    ->Args({-3, 2})->Args({-2, 2})->Args({-1, 2})->Args({0, 2})->Args({1, 2})->Args({3, 2})->Args({5, 2})
    ->Args({-3, 3})->Args({-1, 3})->Args({1, 3})->Args({5, 3})
    ->Unit(benchmark::kMillisecond);

}  // namespace
