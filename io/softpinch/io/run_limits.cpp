#include "softpinch/io/run_limits.hpp"

#include <cmath>
#include <cstdio>

#include "softpinch/io/initial_state.hpp"
#include "softpinch/io/input_text.hpp"
#include "softpinch/io/number_format.hpp"
#include "softpinch/io/scenario.hpp"
#include "softpinch/stable_step.hpp"

namespace softpinch::io {

namespace {
std::string bytes_text(double b) {
  char buf[32];
  if (b >= 1e12) std::snprintf(buf, sizeof buf, "%.3g TB", b / 1e12);
  else if (b >= 1e9) std::snprintf(buf, sizeof buf, "%.3g GB", b / 1e9);
  else std::snprintf(buf, sizeof buf, "%.3g MB", b / 1e6);
  return buf;
}
}  // namespace

RunInputs run_inputs_as_settings(const SimulationOptions& sim) {
  return {"t_end = " + format_number(sim.t_end), "dt_out = " + format_number(sim.dt_out),
          "dt = " + format_number(sim.dt_fixed), "h_max = " + format_number(sim.control.h_max)};
}

void check_run_limits(const SimulationOptions& sim, const RunInputs& in, bool writes_rows, const RunLimits& limits) {
  if (writes_rows && sim.dt_out > 0) {
    const double rows = std::floor(sim.t_end / sim.dt_out) + 2;
    if (!(rows <= limits.max_rows))
      throw ScenarioError(in.t_end + " with " + in.dt_out + ": " + count_text(rows) + " trajectory rows (about " +
                          bytes_text(rows * kBytesPerTrajectoryRow) + "), more than the limit of " +
                          count_text(limits.max_rows) + "; raise dt_out, lower t_end, or raise the limit with --max-rows");
  }
  const bool rk4 = sim.method == Method::rk4;
  const double steps = std::ceil(sim.t_end / (rk4 ? sim.dt_fixed : sim.control.h_max));
  if (!(steps <= limits.max_steps))
    throw ScenarioError(in.t_end + " with " + (rk4 ? in.dt : in.h_max) + ": " + (rk4 ? "" : "at least ") +
                        count_text(steps) + " integration steps (" + (rk4 ? std::string("rk4, t_end/dt") : std::string(method_name(sim.method)) + ", t_end/h_max") +
                        "), more than the limit of " + count_text(limits.max_steps) +
                        "; lower t_end, or raise the limit with --max-steps");
}

void check_stable_steps(const Model& m, const StateVector<double>& y0, const SimulationOptions& sim,
                        const RunInputs& in, const RunLimits& limits) {
  if (sim.method != Method::dopri5 && sim.method != Method::dop853) return;
  const double h = stable_step(m, sim.method, y0);
  if (!(h < sim.control.h_max)) return;  // check_run_limits' t_end/h_max holds
  const double steps = std::ceil(sim.t_end / h);
  if (steps <= limits.max_steps) return;
  const std::string name(method_name(sim.method));
  throw ScenarioError(in.t_end + " with method = \"" + name + "\": about " + count_text(steps) +
                      " integration steps (its stable step " + format_number(stability_boundary(sim.method)) +
                      "/rho(J) = " + format_digits(h, 3) + " s at the start: the run is stiff), more than the limit of " +
                      count_text(limits.max_steps) +
                      "; use method = \"auto\" or \"rodas4\", lower t_end, or raise the limit with --max-steps");
}

void check_run_cost(const Scenario& s, const SimulationOptions& sim, const RunInputs& in, bool writes_rows,
                    const RunLimits& limits) {
  check_run_limits(sim, in, writes_rows, limits);
  if (sim.method != Method::dopri5 && sim.method != Method::dop853) return;
  const InitialState init = initial_state(s);
  check_stable_steps(init.model, init.y0, sim, in, limits);
}

double parse_limit(const std::string& flag, const std::string& text) {
  // A limit is a count compared with an estimate, not a loop bound: any finite whole number.
  const std::optional<double> n = parse_number(text);
  if (!n || !std::isfinite(*n) || *n < 1 || *n != std::floor(*n))
    throw ScenarioError(flag + " " + shown(text) + ": allowed is a finite whole number >= 1 (1e308 is the largest)");
  return *n;
}

long long parse_whole_option(const std::string& flag, const std::string& text, long long lo, long long hi) {
  const std::optional<long long> n = parse_count(text);
  if (!n || *n < lo || *n > hi)
    throw ScenarioError(flag + " " + shown(text) + ": allowed is a whole number from " + std::to_string(lo) + " to " +
                        std::to_string(hi));
  return *n;
}

}  // namespace softpinch::io
