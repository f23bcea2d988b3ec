// Debian's Ipopt 3.11 solves with the sequential MUMPS, whose global state makes two solves at
// once in one process crash. equilibrium_ipopt.cpp serialises every Ipopt call; this test
// runs Ipopt step solves from two threads at once (as a parallel study does) and checks that
// they neither crash nor differ from the same solves made one after another.
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "softpinch/analysis/chart.hpp"
#include "softpinch/analysis/equilibrium.hpp"
#include "softpinch/pose.hpp"

namespace {

using namespace softpinch;
using namespace softpinch::analysis;

// The paper scenario (Parameters{}, PoseSpec{}) at its initial pose.
struct PaperStart {
  Parameters params;
  Pose pose = build_initial_pose(params, PoseSpec{});
  Model model{params, pose.X.q};
};

struct Problem {
  PaperStart init;
  std::vector<MovementStep> steps;
};

Problem make_problem() {
  Problem p;
  EquilibriumOptions opt;
  // Steps from several configurations near the seed, of several lengths.
  for (int k = 0; k < 12; ++k) {
    Vec9<double> d;
    d << 0.01, -0.02, 0.015, 2e-4, -1e-4, 3e-4, 0.05, -0.03, 0.08;
    d *= 0.1 * (k + 1);
    p.steps.push_back(make_movement_step(p.init.model, retract(p.init.pose.X, d), 1e-3 * (1 + k % 4), opt));
  }
  return p;
}

std::vector<StepSolution> solve_all(const std::vector<MovementStep>& steps, int rounds) {
  EquilibriumOptions opt;
  opt.solver = EquilibriumSolver::ipopt;
  std::vector<StepSolution> out;
  for (int r = 0; r < rounds; ++r) {
    const auto solver = make_step_solver(opt);  // created and destroyed concurrently too
    for (const MovementStep& s : steps) out.push_back(solver->solve(s));
  }
  return out;
}

TEST(IpoptThreads, ConcurrentSolvesAreSerialisedAndEqualToSerialOnes) {
  const Problem p = make_problem();
  const std::vector<StepSolution> serial = solve_all(p.steps, 3);
  for (const StepSolution& s : serial) ASSERT_TRUE(s.ok) << s.message;

  constexpr int kThreads = 4;
  std::vector<std::vector<StepSolution>> parallel(kThreads);
  std::vector<std::thread> pool;
  for (int t = 0; t < kThreads; ++t) pool.emplace_back([&, t] { parallel[t] = solve_all(p.steps, 3); });
  for (auto& th : pool) th.join();
  for (int t = 0; t < kThreads; ++t) {
    ASSERT_EQ(parallel[t].size(), serial.size());
    for (size_t k = 0; k < serial.size(); ++k) {
      EXPECT_TRUE(parallel[t][k].ok) << parallel[t][k].message;
      EXPECT_EQ(parallel[t][k].iterations, serial[k].iterations) << t << " " << k;
      for (int j = 0; j < 5; ++j) EXPECT_EQ(parallel[t][k].eta[j], serial[k].eta[j]) << t << " " << k;
    }
  }
}

}  // namespace
