// How long an explicit method's steps can be at a state before its stability, not its
// accuracy, holds them: the method's stability boundary on the negative real axis over
// ρ(J), the spectral radius of the exact state Jacobian (docs/model-notes.md, "Integration
// and events"). The refusal of a runaway cost (io/run_limits.hpp) and method = "auto"'s
// switch back from RODAS4 (stiffness_switching.hpp) read it.
#pragma once

#include <Eigen/Eigenvalues>

#include "softpinch/closed_loop.hpp"

namespace softpinch {

enum class Method;         // simulator.hpp, which includes this header
struct SimulationOptions;  // simulator.hpp

inline constexpr double kDopri5StabilityBoundary = 3.25;

// Where the method's stability region meets the negative real axis, in units of h·|λ|:
// dopri5 3.25 and dop853 6.1 (the values of Hairer's codes' stiffness tests), rk4 2.785;
// +inf for rodas4 and auto, whose steps stability does not bound.
double stability_boundary(Method method);

template <int N>
double spectral_radius(const Eigen::Matrix<double, N, N>& J) {
  Eigen::EigenSolver<Eigen::Matrix<double, N, N>> es(J, false);
  return es.eigenvalues().cwiseAbs().maxCoeff();
}

// stability_boundary(method) / ρ(J(y)); +inf where ρ vanishes or the method is implicit.
double stable_step(const Model& m, Method method, const StateVector<double>& y);

// The integration steps a run of sim from y0 needs at the least: t_end over the smaller of
// h_max and the stable step at y0 (rk4: t_end/dt). An estimate where J changes along the
// run; on the closed loop the stiff spin mode's rate c_φ/I hardly does.
double minimum_steps(const Model& m, const SimulationOptions& sim, const StateVector<double>& y0);

}  // namespace softpinch
