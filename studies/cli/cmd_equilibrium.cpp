// softpinch equilibrium: the rest point the closed loop reaches from the scenario's initial
// pose (MODEL.md §12), the paper's convergence claims there, and how far it lies from the
// end of a long simulation.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "softpinch/analysis/equilibrium.hpp"
#include "softpinch/observables.hpp"
#include "softpinch/pose.hpp"
#include "softpinch/simulator.hpp"
#include "softpinch/studies/exit_codes.hpp"
#include "softpinch/studies/initial_state.hpp"
#include "softpinch/studies/input_text.hpp"
#include "softpinch/studies/interrupt.hpp"
#include "softpinch/studies/json_output.hpp"
#include "softpinch/studies/output_file.hpp"
#include "softpinch/studies/progress.hpp"

namespace softpinch::cli {

namespace {

struct EquilibriumArgs {
  ScenarioArgs scenario;
  std::string solver = "ipopt";
  std::string from_simulation, compare_simulation, out;
  LimitArgs limits;
  bool quiet = false;
};

// A run without samples of its own still calls its sink this often (in simulated time,
// as a share of the run), to poll for an interrupt and show progress. Samples come from
// the dense output, so they do not change the steps.
constexpr double kPollsPerRun = 1000;

// Tolerances of the paper's claims (Eq. 35–55): the claim "holds" at X_d when |value| is
// at most this.
constexpr double kCompressionTolerance = 1e-3;  // relative to Δx_di
constexpr double kFaceOffsetTolerance = 1e-5;   // [m], for Y1 − Y2 and Z1 − Z2
constexpr double kMassTolerance = 1e-3;         // relative to M
// ΔP + W "decreases monotonically" when no sample exceeds the previous one by more than
// this (energies are ~0.03 J; rounding is ~1e-17 J).
constexpr double kMonotoneTolerance = 1e-13;    // [J]

// The scenario with the simulation settings of a T-second run (errors name the option).
// SAMPLES: the run's samples are used (--compare-simulation); otherwise they only poll.
studies::Scenario with_end_time(const studies::Scenario& s, const std::string& option, const std::string& T,
                                bool samples, const studies::RunLimits& limits) {
  const std::string shown_option = option + " " + studies::shown(T);
  const std::optional<double> t = studies::parse_number(T);
  if (!(t && std::isfinite(*t) && *t > 0))
    throw studies::ScenarioError(option + " '" + studies::shown(T) + "': allowed is a finite number of seconds > 0");
  studies::Scenario r = s;
  r.sim.t_end = *t;
  if (!samples) r.sim.dt_out = *t / kPollsPerRun;
  else if (r.sim.dt_out <= 0 || r.sim.dt_out > *t) r.sim.dt_out = std::min(0.002, *t);
  try {
    studies::validate_scenario(r);
  } catch (const studies::ScenarioError& e) {
    throw studies::ScenarioError(shown_option + ": " + e.what());
  }
  studies::RunInputs shown_as = studies::run_inputs_as_settings(r.sim);
  shown_as.t_end = shown_option;
  studies::check_run_limits(r.sim, shown_as, false, limits);
  return r;
}

Observables at_rest(const Model& m, const Configuration<double>& X) {
  Workspace<double> ws;
  return observe(m, make_state(X, Vec5<double>(Vec5<double>::Zero())), ws);
}

// The simulation ended before its end: the run's own checks failed (exit 3), or the
// grasp failed (exit 1: no rest point was reached this way).
struct RunNotHeld : std::runtime_error {
  RunNotHeld(const std::string& what, bool integration_failed)
      : std::runtime_error(what), integration_failed(integration_failed) {}
  bool integration_failed;
};

// A simulation that must hold to its end; progress and interrupts are seen in its sink.
SimulationResult run_held(const studies::InitialState& init, const studies::Scenario& s, const std::string& option,
                          bool quiet, const SampleSink& sink = {}) {
  studies::Progress progress("equilibrium " + option + " t =", s.sim.t_end, "s",
                             studies::Progress::style_for(quiet));
  const SimulationResult r = simulate(init.model, init.y0, s.sim, [&](double t, const StateVector<double>& y) {
    studies::throw_if_interrupted();
    if (sink) sink(t, y);
    progress.update(t);
  });
  progress.finish();
  if (r.status != Status::held) {
    char buf[200];
    std::snprintf(buf, sizeof buf, "%s %.6g: the simulation ended with %s at t = %.6g s", option.c_str(), s.sim.t_end,
                  std::string(status_name(r.status)).c_str(), r.t_end);
    std::string what = buf;
    if (r.failed_check != Check::none)
      what += " (" + std::string(check_name(r.failed_check)) +
              (r.failure_message.empty() ? "" : ": " + r.failure_message) + ")";
    throw RunNotHeld(what + "; nothing written", r.status == Status::integration_failed);
  }
  return r;
}

struct Comparison {
  double t_end = 0;
  analysis::Equilibrium polished;  // the simulation's end state, polished
  double joint_angle = 0, position = 0, rotation = 0;
  int samples = 0;
  bool paper_monotone = true, energy_monotone = true;
  double paper_max_rise = 0, energy_max_rise = 0;  // largest increase between samples [J]
  double paper_max_rise_at = 0;                     // [s]
  double paper_first = 0, paper_last = 0;
};

nlohmann::json claim(double value, double tolerance, const char* unit) {
  return {{"value", value}, {"tolerance", tolerance}, {"unit", unit}, {"holds", std::abs(value) <= tolerance}};
}

int run_equilibrium(const EquilibriumArgs& a) {
  // SIGINT and SIGTERM end the command with 130, keeping the earlier outputs.
  studies::install_interrupt_handlers();
  // Every input is checked before anything is written.
  const studies::Scenario s = resolve_scenario(a.scenario);
  analysis::EquilibriumOptions opt;
  opt.solver = analysis::parse_solver(a.solver);
  const studies::RunLimits limits = resolve_limits(a.limits);
  std::optional<studies::Scenario> s_from, s_cmp;
  if (!a.from_simulation.empty()) s_from = with_end_time(s, "--from-simulation", a.from_simulation, false, limits);
  if (!a.compare_simulation.empty())
    s_cmp = with_end_time(s, "--compare-simulation", a.compare_simulation, true, limits);
  const studies::InitialState init = studies::initial_state(s);
  const Pose& pose = init.pose;
  const Model& model = init.model;
  const std::filesystem::path dir = output_directory(a.out, s);
  studies::ensure_writable_directory(dir);

  // The computation stages nothing: an interrupt outside the simulations' sinks, which
  // poll, ends the process at once.
  std::optional<Comparison> cmp;
  if (s_cmp) {
    Comparison c;
    Workspace<double> ws;
    double prev_p = 0, prev_e = 0;
    const SimulationResult r = run_held(init, *s_cmp, "--compare-simulation", a.quiet,
                                        [&](double t, const StateVector<double>& y) {
                                          const Observables o = observe(model, y, ws);
                                          if (c.samples == 0) c.paper_first = o.paper_potential;
                                          if (c.samples > 0) {
                                            if (o.paper_potential - prev_p > c.paper_max_rise) {
                                              c.paper_max_rise = o.paper_potential - prev_p;
                                              c.paper_max_rise_at = t;
                                            }
                                            c.energy_max_rise = std::max(c.energy_max_rise, o.energy - prev_e);
                                          }
                                          prev_p = o.paper_potential;
                                          prev_e = o.energy;
                                          c.paper_last = o.paper_potential;
                                          ++c.samples;
                                        });
    c.t_end = r.t_end;
    c.paper_monotone = c.paper_max_rise <= kMonotoneTolerance;
    c.energy_monotone = c.energy_max_rise <= kMonotoneTolerance;
    const studies::EndAtOnceOnInterrupt end_at_once;
    c.polished = analysis::polish_equilibrium(model, configuration_of(r.final_state), opt);
    cmp = c;
  }
  analysis::Equilibrium eq;
  std::string starting_point;  // what X_d was computed from
  if (s_from) {
    const SimulationResult r = run_held(init, *s_from, "--from-simulation", a.quiet);
    const studies::EndAtOnceOnInterrupt end_at_once;
    eq = analysis::polish_equilibrium(model, configuration_of(r.final_state), opt);
    char buf[120];
    std::snprintf(buf, sizeof buf, "end of a %.6g s simulation, polished", r.t_end);
    starting_point = buf;
  } else {
    const studies::EndAtOnceOnInterrupt end_at_once;
    eq = analysis::find_equilibrium(model, pose.X, opt);
    starting_point = "initial pose (minimising movement)";
  }
  // A starting point outside the physical region is bad input: nothing is written.
  if (eq.failure == analysis::EquilibriumFailure::starting_point_not_physical)
    throw studies::ScenarioError("equilibrium: " + eq.message);
  if (cmp) {
    const Vec9<double> d = analysis::local_difference(eq.X, cmp->polished.X);
    cmp->joint_angle = d.head<3>().cwiseAbs().maxCoeff();
    cmp->position = d.segment<3>(3).cwiseAbs().maxCoeff();
    cmp->rotation = d.tail<3>().norm();
  }

  const Observables o = at_rest(model, eq.X);
  const DesiredCompression& dxd = model.dxd;
  Workspace<double> ws;
  compute_positions(model, eq.X, ws);
  nlohmann::json j = studies::state_json(o);
  j["scenario"] = s.name;
  j["scenario_file"] = s.source.string();
  j["overrides"] = s.overrides;
  j["starting_point"] = starting_point;
  j["balance_residual"] = eq.balance_residual;
  j["lambda"] = {eq.lambda[0], eq.lambda[1], eq.lambda[2], eq.lambda[3]};
  j["dx_minus_dxd"] = {o.dx1 - dxd.dx1, o.dx2 - dxd.dx2};
  j["desired_compression"] = {dxd.dx1, dxd.dx2};
  j["Y"] = {o.Y1, o.Y2};
  j["Z"] = {o.Z1, o.Z2};
  j["M_hat_minus_M"] = o.M_hat - s.params.M;
  j["N_hat"] = {o.N_hat1, o.N_hat2, o.N_hat02};
  j["normal_forces"] = {o.f1, o.f2};
  j["V"] = o.potential;
  j["paper_dP_W"] = o.paper_potential;
  j["rim_angle_deg"] = {o.rim_angle1_deg, o.rim_angle2_deg};
  j["iterations"] = eq.iterations;
  j["polish_iterations"] = eq.polish_iterations;
  j["solver"] = eq.solver;
  j["wall_seconds"] = eq.wall_seconds;
  j["converged"] = eq.converged;
  j["status"] = std::string(analysis::equilibrium_status_name(eq.status));
  j["failure"] = std::string(analysis::equilibrium_failure_name(eq.failure));
  j["message"] = eq.message;
  j["movement"] = {{"step_solve", opt.step_solve == analysis::StepSolve::newton ? "newton" : "solver"},
                   {"newton_steps", eq.newton_steps},
                   {"solver_steps", eq.solver_steps},
                   {"subproblem_iterations", eq.subproblem_iterations},
                   {"flow_time", eq.flow_time},
                   {"max_step_gradient", eq.max_step_gradient},
                   {"extrapolation_correction", eq.extrapolation_correction},
                   {"step_target", opt.step_target},
                   {"length_scale", opt.length_scale},
                   {"handoff_tolerance", opt.handoff_tolerance},
                   {"mass_shift", opt.mass_shift},
                   {"extrapolate", opt.extrapolate}};
  nlohmann::json claims;
  claims["dx1_to_dxd1"] = claim(o.dx1 - dxd.dx1, kCompressionTolerance * dxd.dx1, "m");
  claims["dx2_to_dxd2"] = claim(o.dx2 - dxd.dx2, kCompressionTolerance * dxd.dx2, "m");
  claims["Y1_minus_Y2_to_0"] = claim(o.Y1 - o.Y2, kFaceOffsetTolerance, "m");
  claims["Z1_minus_Z2_to_0"] = claim(o.Z1 - o.Z2, kFaceOffsetTolerance, "m");
  claims["M_hat_to_M"] = claim(o.M_hat - s.params.M, kMassTolerance * s.params.M, "kg");
  if (cmp) {
    claims["paper_dP_W_decreases"] = {{"holds", cmp->paper_monotone},
                                      {"max_rise_J", cmp->paper_max_rise},
                                      {"max_rise_at_s", cmp->paper_max_rise_at},
                                      {"tolerance_J", kMonotoneTolerance},
                                      {"first_J", cmp->paper_first},
                                      {"last_J", cmp->paper_last},
                                      {"samples", cmp->samples},
                                      {"sample_spacing_s", s_cmp->sim.dt_out}};
    claims["energy_E_decreases"] = {{"holds", cmp->energy_monotone}, {"max_rise_J", cmp->energy_max_rise}};
  }
  j["paper_claims"] = claims;
  if (cmp) {
    j["distance_to_simulation"] = {{"t_end", cmp->t_end},
                                   {"joint_angle_rad", cmp->joint_angle},
                                   {"position_m", cmp->position},
                                   {"rotation_rad", cmp->rotation},
                                   {"simulation_balance_residual", cmp->polished.balance_residual},
                                   {"simulation_polish_iterations", cmp->polished.polish_iterations}};
  }
  j["parameters"] = studies::parameters_json(s);

  studies::OutputSet outputs;
  const std::vector<std::string> non_finite = studies::write_json(outputs.add(dir / "equilibrium.json"), j);
  studies::throw_if_interrupted();
  outputs.commit();

  // The analysis's message ends with "; not converged"; here it comes first.
  std::string message = eq.message;
  if (const std::string tail = "; not converged"; message.ends_with(tail)) message.resize(message.size() - tail.size());
  if (!eq.converged) {
    std::fprintf(stderr, "softpinch: not converged: the equilibrium (%s%s); equilibrium.json says converged = false\n",
                 eq.status == analysis::EquilibriumStatus::failed
                     ? ("failed: " + std::string(analysis::equilibrium_failure_name(eq.failure)) + "; ").c_str()
                     : "",
                 message.c_str());
    std::fflush(stderr);
  }
  std::printf("softpinch equilibrium  %s  (%s)\n", s.name.c_str(), s.source.string().c_str());
  for (const auto& ov : s.overrides) std::printf("  --set %s\n", ov.c_str());
  std::printf("  started from  %s; solver %s, %.3g s\n", starting_point.c_str(), eq.solver.c_str(), eq.wall_seconds);
  std::string status = eq.converged ? "converged" : "not converged";
  if (eq.status == analysis::EquilibriumStatus::failed)
    status += " (failed: " + std::string(analysis::equilibrium_failure_name(eq.failure)) + ")";
  std::printf("  status        %s: %s\n", status.c_str(), message.c_str());
  std::printf("  X_d           q = (%.9f, %.9f, %.9f) rad\n", o.q[0], o.q[1], o.q[2]);
  std::printf("                x = (%.9g, %.9g, %.9g) m, quaternion = (%.9f, %.9f, %.9f, %.9f)\n", o.x[0], o.x[1],
              o.x[2], o.quat[0], o.quat[1], o.quat[2], o.quat[3]);
  std::printf("  balance       residual %.3g, lambda = (%.6g, %.6g, %.6g, %.6g) N\n", eq.balance_residual, eq.lambda[0],
              eq.lambda[1], eq.lambda[2], eq.lambda[3]);
  auto verdict = [](const nlohmann::json& c) { return c["holds"].get<bool>() ? "holds" : "fails"; };
  std::printf("  paper claims  dx - dx_d = (%.4g, %.4g) m [%s, %s]; Y1 - Y2 = %.4g m [%s]; Z1 - Z2 = %.4g m [%s]\n",
              o.dx1 - dxd.dx1, o.dx2 - dxd.dx2, verdict(claims["dx1_to_dxd1"]), verdict(claims["dx2_to_dxd2"]),
              o.Y1 - o.Y2, verdict(claims["Y1_minus_Y2_to_0"]), o.Z1 - o.Z2, verdict(claims["Z1_minus_Z2_to_0"]));
  std::printf("                M_hat - M = %.4g kg [%s]", o.M_hat - s.params.M, verdict(claims["M_hat_to_M"]));
  if (cmp)
    std::printf("; dP + W decreases along the run [%s: largest rise %.3g J at t = %.4g s; E: %s]",
                cmp->paper_monotone ? "holds" : "fails", cmp->paper_max_rise, cmp->paper_max_rise_at,
                cmp->energy_monotone ? "holds" : "fails");
  std::printf("\n  energy        V = %.9g J, paper dP + W = %.9g J; rim angles %.3f, %.3f deg\n", o.potential,
              o.paper_potential, o.rim_angle1_deg, o.rim_angle2_deg);
  if (cmp)
    std::printf("  vs simulation end of %.6g s (polished, residual %.3g): joint angles %.3g rad, position %.3g m, "
                "rotation %.3g rad\n",
                cmp->t_end, cmp->polished.balance_residual, cmp->joint_angle, cmp->position, cmp->rotation);
  std::printf("  wrote         %s\n", (dir / "equilibrium.json").string().c_str());
  if (!non_finite.empty()) {
    std::fprintf(stderr, "softpinch: not converged: non-finite numbers in equilibrium.json (%s%s), written as "
                 "nan/inf and listed under non_finite\n", non_finite.front().c_str(), non_finite.size() > 1 ? ", ..." : "");
    return studies::kExitNotConverged;
  }
  return eq.converged ? studies::kExitDone : studies::kExitNotConverged;
}

// A simulation that did not hold: exit 3 when its own checks failed, else 1 (no rest
// point was reached that way).
int run_equilibrium_command(const EquilibriumArgs& a) {
  try {
    return run_equilibrium(a);
  } catch (const RunNotHeld& e) {
    std::fprintf(stderr, "softpinch: %s: %s\n", e.integration_failed ? "integration failed" : "not converged",
                 e.what());
    return e.integration_failed ? studies::kExitIntegrationFailed : studies::kExitNotConverged;
  }
}

}  // namespace

Command add_equilibrium_command(CLI::App& app) {
  auto args = std::make_shared<EquilibriumArgs>();
  CLI::App* sub = app.add_subcommand(
      "equilibrium",
      "the rest point the closed loop reaches from the initial pose (MODEL.md section 12), the paper's claims "
      "there, and its distance from the end of a simulation; writes DIR/equilibrium.json");
  add_scenario_args(sub, args->scenario);
  sub->add_option("--solver", args->solver, "solver of the minimising-movement steps")
      ->check(CLI::IsMember({"ipopt", "nlopt"}))
      ->capture_default_str();
  sub->add_option("--from-simulation", args->from_simulation,
                  "instead of the minimising movement, polish the end state of a T-second simulation")
      ->type_name("T");
  sub->add_option("--compare-simulation", args->compare_simulation,
                  "compare with the polished end of a T-second simulation, and check the paper's dP + W along it")
      ->type_name("T");
  add_out_option(sub, args->out);
  sub->add_flag("--quiet", args->quiet, "no progress on stderr");
  add_limit_options(sub, args->limits, false);
  return {sub, [args] { return run_equilibrium_command(*args); }};
}

}  // namespace softpinch::cli
