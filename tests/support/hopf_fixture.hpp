// The Hopf point of the spin mode at the paper equilibrium, and the undamped stiffness branch
// through it, shared by the Hopf tests (analysis: the point and the curve c_φ*(k); app: the
// curve's files; cli: `stability --hopf`). Each built once per test program.
#pragma once

#include <cmath>
#include <optional>
#include <vector>

#include "paper_equilibrium.hpp"
#include "softpinch/analysis/equilibrium.hpp"
#include "softpinch/analysis/hopf.hpp"
#include "softpinch/analysis/stability.hpp"

namespace softpinch::test {

using namespace softpinch::analysis;

inline const DampingHopf& paper_hopf() {
  static const DampingHopf h = locate_damping_hopf(paper().model, paper().X);
  return h;
}

// A stiffness branch through the paper equilibrium: k = 3e5 · 10^(−i/20), i = 0 ... 20 (down
// to 3e4), each point the polish of the previous one at its k.
inline const std::vector<CurveInput>& stiffness_branch() {
  static const std::vector<CurveInput> branch = [] {
    const PaperEquilibrium& e = paper();
    std::vector<CurveInput> b;
    Configuration<double> X = e.X;
    for (int i = 0; i <= 20; ++i) {
      const double k = 3e5 * std::pow(10.0, -i / 20.0);
      const Model m = e.at_stiffness(k);
      const Equilibrium eq = polish_equilibrium(m, X);
      if (!eq.converged) break;
      X = eq.X;
      b.push_back({k, m, X});
    }
    return b;
  }();
  return branch;
}

// The branch point at any k: the polish of the branch point at the largest k below it (one
// fixed start for a whole bracket, so Re λ_spin(k, 0) is one smooth function of k there).
inline std::optional<CurveInput> branch_point_at(double k) {
  const std::vector<CurveInput>& b = stiffness_branch();
  const CurveInput* from = nullptr;
  for (const CurveInput& p : b)
    if (p.parameter <= k && (!from || p.parameter > from->parameter)) from = &p;
  if (!from) return std::nullopt;
  const Model m = paper().at_stiffness(k);
  const Equilibrium eq = polish_equilibrium(m, from->X);
  if (!eq.converged) return std::nullopt;
  return CurveInput{k, m, eq.X};
}

// Re of the spin eigenvalue of the closed loop at c_φ = c, linearised directly (not through
// the affine form): analyse_stability.
inline StabilityReport direct(const Model& m, const Configuration<double>& X, double c) {
  return analyse_stability(with_spin_damping(m, c), X);
}

}  // namespace softpinch::test
