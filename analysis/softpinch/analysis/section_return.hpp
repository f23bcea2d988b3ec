// The return map of the spin section (docs/spin_fate.md, "The return map").
//
//   Σ = { y : ω_X = ν₅ = 0, ω̇_X > 0 },  the turning points of the swing about r_X.
//
// ω_X is a coordinate of the state (closed_loop.hpp), so Σ is a hyperplane of it and every
// state on it satisfies the rolling constraints exactly. next_return integrates the closed
// loop from y0 ∈ Σ with Dormand–Prince 8(5,3) until ω_X has crossed zero downwards and then
// upwards, and locates that upward crossing in the step's seventh-order dense output
// (Brent, to time_tol); the state there, with ω_X set to exactly 0 and the quaternion
// normalised, is P(y0). The physical conditions of MODEL.md §4 are checked after every step,
// and the energy identity E(P(y0)) − E(y0) + ∫D dt = 0 is reported for the period.
#pragma once

#include <string_view>

#include "softpinch/simulator.hpp"

namespace softpinch::analysis {

struct ReturnOptions {
  double rtol = 1e-10, atol = 1e-13;  // dop853's tolerances
  double h_max = 0.01;                // largest step [s]
  double max_time = 20;               // no return within this many seconds: no_return [s]
  double time_tol = 1e-12;            // the crossing's location [s]
};

enum class ReturnStatus { returned, no_return, grasp_failed, step_failed };
std::string_view return_status_name(ReturnStatus s);

struct SectionReturn {
  ReturnStatus status = ReturnStatus::step_failed;
  Status grasp = Status::held;      // the condition of §4 that failed, for grasp_failed
  double period = 0;                // time to the return [s]
  StateVector<double> y = StateVector<double>::Zero();  // P(y0), or the last state reached
  long steps = 0, rhs_evaluations = 0;
  double energy_identity_error = 0;  // |E(P) − E(y0) + ∫D dt| over the period [J]
};

// E = K + V of a state [J].
double state_energy(const Model& m, const StateVector<double>& y);

// P(y0) for y0 on Σ (its ω_X is taken as 0). SAMPLES, when given, receives y0, every accepted
// step's state, the return state and then the state at the end of the return's step (so
// that a SpinWindows fed with them closes its window at the return), at times from T0.
// Throws Interrupted when a stop is requested (polled every step).
SectionReturn next_return(const Model& m, const StateVector<double>& y0, const ReturnOptions& opt,
                          const SampleSink& samples = {}, double t0 = 0);

// The first state on Σ reached from any state Y (the same integration, without the demand of a
// downward crossing first when ω_X(Y) < 0).
SectionReturn land_on_section(const Model& m, const StateVector<double>& y, const ReturnOptions& opt);

}  // namespace softpinch::analysis
