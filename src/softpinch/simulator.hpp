// Simulation of the closed loop from an initial state, with the grasp-failure events of
// MODEL.md §4 located in time and named.
#pragma once

#include <functional>
#include <string_view>

#include "softpinch/closed_loop.hpp"
#include "softpinch/integrator.hpp"

namespace softpinch {

// How a run ended: held to its end, or the first physical condition of §4 that failed.
enum class Status { held, contact_lost, tip_crushed, off_face, past_rim, integration_failed };
std::string_view status_name(Status s);

enum class Method { dopri5, rk4 };

struct SimulationOptions {
  double t_end = 6.0;       // [s]
  double dt_out = 0.002;    // sample spacing for the sink; 0 for no samples [s]
  Method method = Method::dopri5;
  StepControl control;      // dopri5
  double dt_fixed = 1e-4;   // rk4 step [s]
  double event_time_tol = 1e-12;  // events are located to this many seconds
};

struct SimulationResult {
  Status status = Status::held;
  double t_end = 0;            // time reached (the event time when one stopped the run)
  long steps = 0, rejected_steps = 0, rhs_evaluations = 0;
  double wall_seconds = 0;
  double energy_initial = 0, energy_final = 0;
  double dissipated = 0;               // ∫ D dt
  double energy_identity_error = 0;    // |E(t_end) − E(0) + ∫ D dt|
  double max_energy_increase = 0;      // largest rise of E above its running minimum
  double max_constraint_residual = 0;  // max |A v|_∞ over accepted steps
  double max_rim_angle_deg = 0;        // largest contact angle from a link axis
  StateVector<double> final_state;
};

// Receives states at t = 0, dt_out, 2 dt_out, ... and at the final time.
using SampleSink = std::function<void(double t, const StateVector<double>& y)>;

SimulationResult simulate(const Model& m, const StateVector<double>& y0, const SimulationOptions& opt,
                          const SampleSink& sink = {});

// The margins of the physical conditions of §4 at a configuration (contact_margins of
// contact.hpp), and the status each one's failure means.
struct Margins {
  std::array<double, kNumMargins> value;
  static Status status_of(int index);
};
Margins physical_margins(const Model& m, const ContactGeometry<double>& c);

}  // namespace softpinch
