// The flow to a section together with its variational equations: the state and the
// derivative of the flow with respect to the start, at the return (docs/spin_fate.md,
// "Periodic orbits and the return map's drift").
//
// y' = f(y) and Φ' = J(y) Φ, Φ(0) = Φ0, are one system of N + N·K equations for
// Dormand–Prince 8(5,3), whose error control covers Φ as well as y (Hairer, Nørsett & Wanner,
// I, §II.6: the variational equations integrated with the solution, so that Φ(T) is accurate
// to the same tolerance). The section is the coordinate S at 0: the return is its upward
// crossing after a downward one, located in the seventh-order dense output by Brent's method.
#pragma once

#include <string>

#include <Eigen/Core>

#include "softpinch/bracketed_root.hpp"
#include "softpinch/dop853.hpp"
#include "softpinch/stop_request.hpp"

namespace softpinch::analysis {

struct VariationalControl {
  double rtol = 1e-10, atol = 1e-12;  // dop853's tolerances, on y and Φ
  double h_max = 0.01;                // largest step
  double max_time = 20;               // no return within this time: a failure
  double time_tol = 1e-12;            // the crossing's location
};

template <int N, int K>
struct VariationalReturn {
  bool returned = false;
  std::string failure;                // why not, when not returned
  double period = 0;                  // the time of the return
  Eigen::Matrix<double, N, 1> y = Eigen::Matrix<double, N, 1>::Zero();  // the return, y[S] = 0 exactly
  Eigen::Matrix<double, N, K> phi = Eigen::Matrix<double, N, K>::Zero();  // Φ(T), at fixed T
  long steps = 0, evaluations = 0;
};

// From Y0 (y0[S] = 0) with Φ(0) = PHI0. FIELD(y, f) and JACOBIAN(y, J) evaluate f and ∂f/∂y;
// PROJECT(y) maps an accepted y back onto its manifold (Φ is left as integrated); CHECK(y)
// returns a non-empty reason when the motion has left where it may go (then no return).
// Throws Interrupted when a stop is requested (polled every step).
template <int N, int K, class Field, class Jacobian, class Project, class Check>
VariationalReturn<N, K> variational_return(Field field, Jacobian jacobian, Project project, Check check,
                                           const Eigen::Matrix<double, N, 1>& y0,
                                           const Eigen::Matrix<double, N, K>& phi0, int s,
                                           const VariationalControl& control) {
  constexpr int M = N + N * K;
  using VecN = Eigen::Matrix<double, N, 1>;
  using VecM = Eigen::Matrix<double, M, 1>;
  using MatNK = Eigen::Matrix<double, N, K>;
  auto rhs = [field, jacobian](double, const VecM& z, VecM& dz) {
    const VecN y = z.template head<N>();
    VecN f;
    Eigen::Matrix<double, N, N> J;
    field(y, f);
    jacobian(y, J);
    dz.template head<N>() = f;
    Eigen::Map<MatNK>(dz.data() + N) = J * Eigen::Map<const MatNK>(z.data() + N);
  };
  auto project_state = [project](VecM& z) {
    VecN y = z.template head<N>();
    project(y);
    z.template head<N>() = y;
  };
  StepControl ctl;
  ctl.rtol = control.rtol;
  ctl.atol = control.atol;
  ctl.h_max = control.h_max;
  DormandPrince853<M, decltype(rhs), decltype(project_state)> stepper(rhs, project_state, ctl);
  VecM z0;
  z0.template head<N>() = y0;
  Eigen::Map<MatNK>(z0.data() + N) = phi0;
  stepper.reset(0.0, z0);

  VariationalReturn<N, K> out;
  out.y = y0;
  out.phi = phi0;
  bool down = false;
  while (!out.returned) {
    throw_if_stop_requested();
    if (stepper.t() >= control.max_time) {
      out.failure = "no return within " + std::to_string(control.max_time) + " s";
      break;
    }
    const double g_prev = stepper.y()[s];
    if (!stepper.step(control.max_time)) {
      out.failure = "the step size underflowed";
      break;
    }
    const std::string why = check(VecN(stepper.y().template head<N>()));
    if (!why.empty()) {
      out.failure = why;
      break;
    }
    const double g = stepper.y()[s];
    if (!down) {
      down = g_prev > 0 && g <= 0;
      continue;
    }
    if (!(g_prev <= 0 && g > 0)) continue;
    // −y[S] is positive before the crossing.
    auto minus_g = [&](double t) { return -stepper.interpolate(t)[s]; };
    const double tc = g_prev == 0 ? stepper.t_prev()
                                  : root_past(minus_g, stepper.t_prev(), stepper.t(), -g_prev, -g, control.time_tol);
    const VecM zc = tc == stepper.t() ? stepper.y() : stepper.interpolate(tc);
    out.y = zc.template head<N>();
    out.y[s] = 0;
    project(out.y);
    out.phi = Eigen::Map<const MatNK>(zc.data() + N);
    out.period = tc;
    out.returned = true;
  }
  out.steps = stepper.accepted();
  out.evaluations = stepper.evaluations();
  return out;
}

}  // namespace softpinch::analysis
