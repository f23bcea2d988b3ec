// Runs that cannot finish, or would write an absurd amount, are refused before they start.
//
// - rows: trajectory.csv gets t_end/dt_out + 2 rows (about 800 bytes each);
// - steps: rk4 takes t_end/dt steps; the adaptive methods at least t_end/h_max (their steps
//   are never longer than h_max), and an explicit one (dopri5, dop853) about t_end over its
//   stable step at the start where that is shorter (check_stable_steps).
// Each limit is raised by a flag of the command (--max-rows, --max-steps).
#pragma once

#include <string>

#include "softpinch/simulator.hpp"

namespace softpinch::io {
struct Scenario;
}

namespace softpinch::io {

struct RunLimits {
  double max_rows = 1e6;   // --max-rows: trajectory rows (about 0.8 GB)
  double max_steps = 1e8;  // --max-steps: integration steps (a few minutes)
};

inline constexpr double kBytesPerTrajectoryRow = 800;

// How the user gave each input, for the message: "--t-end 1e12" or "t_end = 1e+12".
struct RunInputs {
  std::string t_end, dt_out, dt, h_max;
};
// Every input shown as its setting (NAME = VALUE).
RunInputs run_inputs_as_settings(const SimulationOptions& sim);

// Throws ScenarioError naming the inputs, the count, the limit and the flag that raises it.
// WRITES_ROWS: the run's samples are written (simulate's trajectory.csv).
void check_run_limits(const SimulationOptions& sim, const RunInputs& inputs, bool writes_rows,
                      const RunLimits& limits);

// An explicit method's steps are held by its stability too (stable_step.hpp): from y0, a
// stiff run (a large c_φ) takes about t_end/(boundary/ρ(J)) steps. Throws ScenarioError as
// check_run_limits, naming the method, its stable step and the methods stability does not
// hold; rk4, rodas4 and auto pass (check_run_limits bounds their steps).
void check_stable_steps(const Model& m, const StateVector<double>& y0, const SimulationOptions& sim,
                        const RunInputs& inputs, const RunLimits& limits);

// Both checks for a run of sim from the initial state of scenario s (whose own sim the
// command may have changed): check_run_limits, then, for an explicit method,
// check_stable_steps at s's initial state.
void check_run_cost(const Scenario& s, const SimulationOptions& sim, const RunInputs& inputs, bool writes_rows,
                    const RunLimits& limits);

// Reads the value of a limit flag (FLAG, e.g. "--max-rows"): a finite whole number >= 1 in
// the number grammar of input_text.hpp (1e308 too: a limit is only compared). Throws
// ScenarioError.
double parse_limit(const std::string& flag, const std::string& text);

// The value of a whole-number option FLAG (--threads, --sample): the number grammar of
// input_text.hpp (`2`, `1e0`), from LO to HI. Throws ScenarioError naming the flag, the
// text and the range, as whole numbers.
long long parse_whole_option(const std::string& flag, const std::string& text, long long lo, long long hi);

}  // namespace softpinch::io
