// A stop request (stop_request.hpp) ends every long computation promptly and says so: the
// simulator throws Interrupted, the equilibrium searches end with failure interrupted, the
// continuation with BranchEnd::interrupted, the Hopf location and the Hopf curve early.
#include <chrono>
#include <thread>

#include <gtest/gtest.h>

#include "softpinch/analysis/continuation.hpp"
#include "softpinch/analysis/equilibrium.hpp"
#include "softpinch/analysis/equilibrium_branch.hpp"
#include "softpinch/analysis/hopf.hpp"
#include "softpinch/stop_request.hpp"
#include "test_support.hpp"

namespace softpinch::analysis {
namespace {

using Clock = std::chrono::steady_clock;

// Each test leaves no request behind for the next.
class StopRequest : public ::testing::Test {
 protected:
  void SetUp() override { clear_stop_request(); }
  void TearDown() override { clear_stop_request(); }
};

// Requested from another thread in the middle of a 10^4 s run: it ends within 0.5 s of the
// request (the run alone would take tens of seconds).
TEST_F(StopRequest, EndsASimulationWithinASecondFromAnotherThread) {
  const test::Scenario sc;
  SimulationOptions opt;
  opt.t_end = 1e4;
  opt.dt_out = 0;
  Clock::time_point requested;
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    requested = Clock::now();
    request_stop(2);
  });
  EXPECT_THROW(simulate(sc.model, sc.y0, opt), Interrupted);
  const Clock::time_point ended = Clock::now();
  stopper.join();  // `requested` is read only after the thread that wrote it has ended
  EXPECT_LT(std::chrono::duration<double>(ended - requested).count(), 0.5);
  EXPECT_EQ(stop_reason(), 2);
}

TEST_F(StopRequest, EndsTheEquilibriumSearchesWithFailureInterrupted) {
  const test::Scenario sc;
  request_stop(15);
  for (const EquilibriumSolver solver : {EquilibriumSolver::ipopt, EquilibriumSolver::nlopt}) {
    EquilibriumOptions opt;
    opt.solver = solver;
    const Equilibrium e = find_equilibrium(sc.model, sc.pose.X, opt);
    EXPECT_FALSE(e.converged);
    EXPECT_EQ(e.failure, EquilibriumFailure::interrupted) << e.message;
    EXPECT_EQ(equilibrium_failure_name(e.failure), "interrupted");
  }
  const Equilibrium p = polish_equilibrium(sc.model, sc.pose.X);
  EXPECT_EQ(p.failure, EquilibriumFailure::interrupted) << p.message;
  // Without the request the same calls converge (the request is what ended them).
  clear_stop_request();
  EXPECT_TRUE(find_equilibrium(sc.model, sc.pose.X).converged);
}

TEST_F(StopRequest, EndsTheContinuationAndTheHopfCurve) {
  const test::Scenario sc;
  const Equilibrium eq = find_equilibrium(sc.model, sc.pose.X);
  ASSERT_TRUE(eq.converged);
  const EquilibriumBranchProblem problem(sc.model, parse_branch_parameter("k"));
  const double k0 = parameter_value(sc.model, problem.parameter());
  request_stop(2);
  const auto branch = continue_branch(problem, eq.X, k0, 2 * k0);
  EXPECT_EQ(branch.end, BranchEnd::interrupted) << branch.end_detail;
  EXPECT_TRUE(damping_hopf_curve({{k0, sc.model, eq.X}}).empty());
  // The location ends on the request itself, not on some other failure.
  const DampingHopf h = locate_damping_hopf(sc.model, eq.X);
  EXPECT_EQ(h.status, HopfStatus::failed) << h.message;
  EXPECT_EQ(h.message, "failed: interrupted");
  // Without the request the same calls finish (the request is what ended them).
  clear_stop_request();
  EXPECT_EQ(locate_damping_hopf(sc.model, eq.X).status, HopfStatus::located);
  EXPECT_EQ(damping_hopf_curve({{k0, sc.model, eq.X}}).size(), 1u);
}

}  // namespace
}  // namespace softpinch::analysis
