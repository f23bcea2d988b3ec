// Simulation of the closed loop from an initial state, with the grasp-failure events of
// MODEL.md §4 located in time and named, and the run's own checks of its accuracy
// (docs/model-notes.md, "A run's own checks") applied at every accepted step.
#pragma once

#include <algorithm>
#include <array>
#include <functional>
#include <string>
#include <string_view>

#include "softpinch/closed_loop.hpp"
#include "softpinch/integrator.hpp"
#include "softpinch/stiffness_switching.hpp"

namespace softpinch {

// How a run ended: held to its end, the first physical condition of §4 that failed, or
// integration_failed when one of the run's own checks failed (SimulationResult::failed_check).
enum class Status { held, contact_lost, tip_crushed, off_face, past_rim, integration_failed };
std::string_view status_name(Status s);

// The run's own checks. A failed check ends the run as integration_failed: its results
// describe the numerics, not the grasp.
enum class Check {
  none,                 // no check failed (held, or a grasp failure of §4)
  step_size_underflow,  // an adaptive method could not meet its tolerance with a step ≥ h_min
  non_finite_state,     // a NaN or infinity in the state or in its energy or |A v|
  energy_identity,      // |E(t) − E(0) + ∫D dt| > energy tolerance
  energy_increase,      // E(t) − min_{s≤t} E(s) > energy tolerance
  constraint_residual,  // |A v|_i > constraint tolerance · Σ_j |A_ij v_j| for a rolling row i
};
std::string_view check_name(Check c);

// dopri5: Dormand–Prince 5(4); dop853: Dormand–Prince 8(5,3); rk4: classical RK4, fixed step;
// rodas4: the L-stable Rosenbrock method 4(3) with the exact Jacobian, for stiff runs (a
// large spin viscosity); ros34pw2: the L-stable Rosenbrock-W method 3(2) that reuses its
// Jacobian and factorisation over steps; automatic ("auto"): dopri5 while the run is not stiff, rodas4 while
// it is (stiffness_switching.hpp). docs/model-notes.md, "Integration and events".
enum class Method { dopri5, rk4, dop853, rodas4, ros34pw2, automatic };
std::string_view method_name(Method m);

struct SimulationOptions {
  double t_end = 6.0;       // [s]
  double dt_out = 0.002;    // sample spacing for the sink; 0 for no samples [s]
  Method method = Method::automatic;  // dopri5 to the bit where the run is not stiff
  StepControl control;      // the adaptive methods: dopri5, dop853, rodas4, auto
  double dt_fixed = 1e-4;   // rk4 step [s]
  double event_time_tol = 1e-12;  // events are located to this many seconds
  // Tolerances of the run's own checks; 0 picks the default of check_tolerances (below),
  // +inf turns the check off (a non-finite state always fails).
  double energy_tolerance = 0;      // [J] on the energy identity and on a rise of E
  double constraint_tolerance = 0;  // relative to the size of the terms of A v
};

struct SimulationResult {
  Status status = Status::held;
  Check failed_check = Check::none;  // which check ended an integration_failed run; none otherwise
  std::string failure_message;       // that check's value against its tolerance; empty unless it failed
  double t_end = 0;            // time reached: the event time, or where a failed check was caught
  long steps = 0, rejected_steps = 0, rhs_evaluations = 0;
  double wall_seconds = 0;
  double energy_initial = 0, energy_final = 0;
  double dissipated = 0;               // ∫ D dt over the run
  double energy_identity_error = 0;    // |E(t_end) − E(0) + ∫ D dt|
  // Maxima over every state the run checked up to t_end: t = 0, each accepted step, and the
  // event state or the state where a check failed.
  double max_energy_identity_error = 0;  // largest |E(t) − E(0) + ∫ D dt|
  double max_energy_increase = 0;        // largest rise of E above its running minimum
  double max_constraint_residual = 0;    // max |A v|_∞ [m/s]
  double max_rim_angle_deg = 0;          // largest contact angle from a link axis
  double energy_tolerance = 0;           // the energy tolerance at t_end [J]
  double constraint_tolerance = 0;       // the constraint tolerance (relative)
  // method = auto: the steps rodas4 and ros34pw2 took, the number of switches and the first
  // of them (the rest of the steps are dopri5's). A run of rodas4 or ros34pw2 alone counts
  // its steps here too.
  long stiff_steps = 0, ros34pw2_steps = 0;
  int method_switches = 0;
  std::array<MethodSwitch, kRecordedSwitches> recorded_switches{};
  StateVector<double> final_state = StateVector<double>::Zero();  // the state at t_end
};

// Receives states at t = 0, dt_out, 2 dt_out, ... and at the final time (the end of a held
// run, the event state). The samples of an integration_failed run stop at the last state
// that passed the checks: the state where a check failed is only in final_state.
using SampleSink = std::function<void(double t, const StateVector<double>& y)>;

// Throws std::invalid_argument for invalid options, and Interrupted when a stop is requested
// (stop_request.hpp; polled every step). A non-finite initial state is the status
// integration_failed (non_finite_state) at t = 0.
SimulationResult simulate(const Model& m, const StateVector<double>& y0, const SimulationOptions& opt,
                          const SampleSink& sink = {});

// The tolerances of the run's own checks for a run of opt from y0 (docs/model-notes.md,
// "A run's own checks"). The energy tolerance at time t is
//   S · min(1e-2, max(1e-11, 100 a (1 + t / 1 s)))
// with S the sum of the magnitudes of the terms of E at y0 and a the integrator's relative
// accuracy: rtol + atol/(l1 + l2) for the adaptive methods, 1e-3 (ω h)⁴ for rk4 (ω the fastest contact
// rate, √(2 k_i Δx_i / m) over the tips and the object; h = dt). The constraint tolerance
// is 1e-10: |A v|_i ≤ 1e-10 Σ_j |A_ij v_j|. Options that are not 0 replace a default (and
// an energy_tolerance given is the same at every t).
struct CheckTolerances {
  double energy = 0;         // at t = 0 [J]
  double energy_growth = 0;  // relative growth per second [1/s]
  double energy_cap = 0;     // largest energy tolerance [J]
  double constraint = 0;     // relative
  double energy_at(double t) const { return std::min(energy_cap, energy * (1 + energy_growth * t)); }
};
CheckTolerances check_tolerances(const Model& m, const StateVector<double>& y0, const SimulationOptions& opt);

// The checks of one state, as the simulator applies them (exposed for the tests).
struct StateCheck {
  bool finite = true;              // the state, E and |A v| are finite
  double energy = 0;               // E [J]
  double dissipated = 0;           // ∫ D dt since t = 0 [J]
  double constraint_residual = 0;  // |A v|_∞ [m/s]
  double constraint_ratio = 0;     // max_i |A v|_i / Σ_j |A_ij v_j| (0 when A v = 0)
};
// The first failed check of a state, in the order non_finite_state, energy_identity,
// energy_increase (only when check_increase), constraint_residual; none when all pass.
// energy_min is the running minimum of E before this state.
Check first_failed_check(const StateCheck& s, double energy_initial, double energy_min, double energy_tolerance,
                         double constraint_tolerance, bool check_increase);

// The margins of the physical conditions of §4 at a configuration (contact_margins of
// contact.hpp), and the status each one's failure means.
struct Margins {
  std::array<double, kNumMargins> value{};
  static Status status_of(int index);
};
Margins physical_margins(const Model& m, const ContactGeometry<double>& c);

}  // namespace softpinch
