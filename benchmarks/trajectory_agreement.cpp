// How far a change moves the simulated trajectories, and how that compares with the
// integrators' own error (reports/performance.md, "How far the trajectories moved").
//
//   trajectory_agreement record FILE      10 s of six cases with dopri5 and dop853, sampled
//                                         every 0.01 s, into FILE (raw doubles)
//   trajectory_agreement reference FILE   the same cases by dop853 at rtol 1e-13, atol 1e-15,
//                                         h_max 1 ms: the reference
//   trajectory_agreement compare A B      per case and method, the largest difference of a
//                                         state component over the samples, relative to that
//                                         component's largest magnitude in A
//
// Build it at two commits, record with each (and the reference once), then compare. A
// benchmark program, not a test: run it by hand.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "softpinch/pose.hpp"
#include "softpinch/simulator.hpp"

namespace {

using namespace softpinch;

struct Case {
  const char* name;
  double c_phi, k, mean_Z, spin_rate;
};

// The paper, its centred contacts, no spin damping, the stiffest shipped tips, and two
// spun starts.
constexpr Case kCases[] = {{"paper", 1e-3, 3e5, -5e-3, 0},       {"centred", 1e-3, 3e5, 0, 0},
                           {"c_phi=0", 0, 3e5, -5e-3, 0},        {"k=1e6", 1e-3, 1e6, -5e-3, 0},
                           {"spun 20 rad/s", 1e-3, 3e5, -5e-3, 20}, {"c_phi=0, spun 10 rad/s", 0, 3e5, -5e-3, 10}};
constexpr Method kMethods[] = {Method::dopri5, Method::dop853};
constexpr int kRuns = 2 * (sizeof kCases / sizeof kCases[0]);

std::vector<double> run(const Case& c, Method method, bool reference) {
  Parameters p;
  p.c_phi = c.c_phi;
  p.k1 = p.k2 = c.k;
  PoseSpec ps;
  ps.mean_Z = c.mean_Z;
  const Pose pose = build_initial_pose(p, ps);
  const Model model{p, pose.X.q};
  VelocitySpec vs;
  vs.spin_rate = c.spin_rate;
  const StateVector<double> y0 = make_state(pose.X, initial_free_velocity(p, pose.X, vs));
  SimulationOptions opt;
  opt.t_end = 10;
  opt.dt_out = 0.01;
  opt.method = method;
  if (reference) {
    opt.method = Method::dop853;
    opt.control.rtol = 1e-13;
    opt.control.atol = 1e-15;
    opt.control.h_max = 1e-3;
  }
  std::vector<double> samples;
  const SimulationResult r = simulate(model, y0, opt, [&](double, const StateVector<double>& y) {
    samples.insert(samples.end(), y.data(), y.data() + kNy);
  });
  std::fprintf(stderr, "%-24s %-7s %-8s steps %ld, right-hand sides %ld\n", c.name,
               std::string(method_name(method)).c_str(), std::string(status_name(r.status)).c_str(), r.steps,
               r.rhs_evaluations);
  return samples;
}

int record(const char* path, bool reference) {
  std::ofstream out(path, std::ios::binary);
  for (Method m : kMethods)
    for (const Case& c : kCases) {
      const std::vector<double> s = run(c, m, reference);
      const long n = static_cast<long>(s.size());
      out.write(reinterpret_cast<const char*>(&n), sizeof n);
      out.write(reinterpret_cast<const char*>(s.data()), static_cast<std::streamsize>(n * sizeof(double)));
    }
  return out ? 0 : 2;
}

std::vector<double> read_run(std::ifstream& in) {
  long n = 0;
  in.read(reinterpret_cast<char*>(&n), sizeof n);
  std::vector<double> s(in ? static_cast<size_t>(n) : 0);
  in.read(reinterpret_cast<char*>(s.data()), static_cast<std::streamsize>(s.size() * sizeof(double)));
  return s;
}

int compare(const char* path_a, const char* path_b) {
  std::ifstream a(path_a, std::ios::binary), b(path_b, std::ios::binary);
  if (!a || !b) {
    std::fprintf(stderr, "trajectory_agreement: cannot read %s or %s\n", path_a, path_b);
    return 2;
  }
  std::printf("%-24s %-7s %-12s %-9s %-7s %s\n", "case", "method", "difference", "component", "t [s]",
              "values that differ");
  for (int run = 0; run < kRuns; ++run) {
    const std::vector<double> A = read_run(a), B = read_run(b);
    const Case& c = kCases[run % (kRuns / 2)];
    const char* method = run < kRuns / 2 ? "dopri5" : "dop853";
    if (A.empty() || A.size() != B.size()) {
      std::printf("%-24s %-7s the runs have different lengths (%zu, %zu values)\n", c.name, method, A.size(), B.size());
      continue;
    }
    double scale[kNy] = {};
    for (size_t j = 0; j < A.size(); ++j) scale[j % kNy] = std::max(scale[j % kNy], std::abs(A[j]));
    double worst = 0;
    size_t at = 0, differ = 0;
    for (size_t j = 0; j < A.size(); ++j) {
      differ += A[j] != B[j];
      const double d = std::abs(A[j] - B[j]) / (scale[j % kNy] > 0 ? scale[j % kNy] : 1.0);
      if (d > worst) { worst = d; at = j; }
    }
    std::printf("%-24s %-7s %-12.2e %-9zu %-7.2f %zu of %zu\n", c.name, method, worst, at % kNy,
                0.01 * static_cast<double>(at / kNy), differ, A.size());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::strcmp(argv[1], "record") == 0) return record(argv[2], false);
  if (argc == 3 && std::strcmp(argv[1], "reference") == 0) return record(argv[2], true);
  if (argc == 4 && std::strcmp(argv[1], "compare") == 0) return compare(argv[2], argv[3]);
  std::fprintf(stderr,
               "usage: trajectory_agreement record FILE | reference FILE | compare A B\n"
               "  the largest difference of each state component over 10 s, relative to its largest magnitude in A\n");
  return 2;
}
