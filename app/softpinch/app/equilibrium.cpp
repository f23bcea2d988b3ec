#include "softpinch/app/equilibrium.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>

#include "softpinch/pose.hpp"
#include "softpinch/simulator.hpp"
#include "softpinch/io/initial_state.hpp"
#include "softpinch/io/input_text.hpp"
#include "softpinch/io/interrupt.hpp"
#include "softpinch/io/json_output.hpp"
#include "softpinch/io/output_file.hpp"
#include "softpinch/io/output_folder.hpp"
#include "softpinch/io/progress.hpp"

namespace softpinch::app {

namespace {

// A run without samples of its own still calls its sink this often (in simulated time,
// as a share of the run), to poll for an interrupt and show progress. Samples come from
// the dense output, so they do not change the steps.
constexpr double kPollsPerRun = 1000;

// The scenario with the simulation settings of a T-second run (errors name the option).
// SAMPLES: the run's samples are used (--compare-simulation); otherwise they only poll.
io::Scenario with_end_time(const io::Scenario& s, const std::string& option, const std::string& T, bool samples,
                           const io::RunLimits& limits) {
  const std::string shown_option = option + " " + io::shown(T);
  const std::optional<double> t = io::parse_number(T);
  if (!(t && std::isfinite(*t) && *t > 0))
    throw io::ScenarioError(option + " '" + io::shown(T) + "': allowed is a finite number of seconds > 0");
  io::Scenario r = s;
  r.sim.t_end = *t;
  if (!samples) r.sim.dt_out = *t / kPollsPerRun;
  else if (r.sim.dt_out <= 0 || r.sim.dt_out > *t) r.sim.dt_out = std::min(0.002, *t);
  try {
    io::validate_scenario(r);
  } catch (const io::ScenarioError& e) {
    throw io::ScenarioError(shown_option + ": " + e.what());
  }
  io::RunInputs shown_as = io::run_inputs_as_settings(r.sim);
  shown_as.t_end = shown_option;
  io::check_run_cost(r, r.sim, shown_as, false, limits);
  return r;
}

// A simulation that must hold to its end; progress and interrupts are seen in its sink.
SimulationResult run_held(const io::InitialState& init, const io::Scenario& s, const std::string& option, bool quiet,
                          const SampleSink& sink = {}) {
  io::Progress progress("equilibrium " + option + " t =", s.sim.t_end, "s", io::Progress::style_for(quiet));
  const SimulationResult r = simulate(init.model, init.y0, s.sim, [&](double t, const StateVector<double>& y) {
    io::throw_if_interrupted();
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

// The polished end of a long run, and ΔP + W and E along it.
SimulationComparison compare_with_simulation(const io::InitialState& init, const io::Scenario& s_cmp,
                                             const analysis::EquilibriumOptions& opt, bool quiet) {
  SimulationComparison c;
  Workspace<double> ws;
  const SimulationResult r = run_held(init, s_cmp, "--compare-simulation", quiet,
                                      [&](double t, const StateVector<double>& y) {
                                        c.decrease.add(t, observe(init.model, y, ws));
                                      });
  c.t_end = r.t_end;
  c.sample_spacing = s_cmp.sim.dt_out;
  c.polished = analysis::polish_equilibrium(init.model, configuration_of(r.final_state), opt);
  io::throw_if_interrupted();  // the polish ended early (failure interrupted)
  return c;
}

nlohmann::json claim_json(const analysis::Claim& c) {
  return {{"value", c.value}, {"tolerance", c.tolerance}, {"unit", std::string(c.unit)}, {"holds", c.holds()}};
}

nlohmann::json claims_json(const EquilibriumReport& r) {
  nlohmann::json claims;
  claims["dx1_to_dxd1"] = claim_json(r.claims.dx1_to_dxd1);
  claims["dx2_to_dxd2"] = claim_json(r.claims.dx2_to_dxd2);
  claims["Y1_minus_Y2_to_0"] = claim_json(r.claims.Y1_minus_Y2_to_0);
  claims["Z1_minus_Z2_to_0"] = claim_json(r.claims.Z1_minus_Z2_to_0);
  claims["M_hat_to_M"] = claim_json(r.claims.M_hat_to_M);
  if (r.comparison) {
    const analysis::DecreaseAlongRun& d = r.comparison->decrease;
    claims["paper_dP_W_decreases"] = {{"holds", d.paper_decreases()},
                                      {"max_rise_J", d.paper_max_rise()},
                                      {"max_rise_at_s", d.paper_max_rise_at()},
                                      {"tolerance_J", analysis::kMonotoneTolerance},
                                      {"first_J", d.paper_first()},
                                      {"last_J", d.paper_last()},
                                      {"samples", d.samples()},
                                      {"sample_spacing_s", r.comparison->sample_spacing}};
    claims["energy_E_decreases"] = {{"holds", d.energy_decreases()}, {"max_rise_J", d.energy_max_rise()}};
  }
  return claims;
}

nlohmann::json movement_json(const analysis::Equilibrium& eq, const analysis::EquilibriumOptions& opt) {
  return {{"step_solve", opt.step_solve == analysis::StepSolve::newton ? "newton" : "solver"},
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
}

nlohmann::json equilibrium_json(const io::Scenario& s, const EquilibriumReport& r,
                                const analysis::EquilibriumOptions& opt) {
  const analysis::Equilibrium& eq = r.equilibrium;
  const Observables& o = r.at_rest;
  nlohmann::json j = io::state_json(o);
  j["scenario"] = s.name;
  j["scenario_file"] = s.source.string();
  j["overrides"] = s.overrides;
  j["starting_point"] = r.starting_point;
  j["balance_residual"] = eq.balance_residual;
  j["lambda"] = {eq.lambda[0], eq.lambda[1], eq.lambda[2], eq.lambda[3]};
  j["dx_minus_dxd"] = {o.dx1 - r.dxd.dx1, o.dx2 - r.dxd.dx2};
  j["desired_compression"] = {r.dxd.dx1, r.dxd.dx2};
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
  j["movement"] = movement_json(eq, opt);
  j["paper_claims"] = claims_json(r);
  if (r.comparison) {
    const SimulationComparison& c = *r.comparison;
    j["distance_to_simulation"] = {{"t_end", c.t_end},
                                   {"joint_angle_rad", c.joint_angle},
                                   {"position_m", c.position},
                                   {"rotation_rad", c.rotation},
                                   {"simulation_balance_residual", c.polished.balance_residual},
                                   {"simulation_polish_iterations", c.polished.polish_iterations}};
  }
  j["parameters"] = io::parameters_json(s);
  return j;
}

// The report of REQ; CLAIM_FOLDER, when given, claims the output folder after the inputs are
// checked and before the work.
EquilibriumReport compute(const EquilibriumRequest& req, const std::function<void()>& claim_folder) {
  // Every input is checked before anything is computed or written.
  const io::Scenario& s = req.scenario;
  const analysis::EquilibriumOptions& opt = req.options;
  std::optional<io::Scenario> s_from, s_cmp;
  if (!req.from_simulation.empty())
    s_from = with_end_time(s, "--from-simulation", req.from_simulation, false, req.limits);
  if (!req.compare_simulation.empty())
    s_cmp = with_end_time(s, "--compare-simulation", req.compare_simulation, true, req.limits);
  const io::InitialState init = io::initial_state(s);
  const Model& model = init.model;
  if (claim_folder) claim_folder();

  // A stop request ends a simulation or a search early; each is checked before its result
  // is used, and nothing is staged until the end.
  EquilibriumReport r;
  if (s_cmp) r.comparison = compare_with_simulation(init, *s_cmp, opt, req.quiet);
  if (s_from) {
    const SimulationResult run = run_held(init, *s_from, "--from-simulation", req.quiet);
    r.equilibrium = analysis::polish_equilibrium(model, configuration_of(run.final_state), opt);
    char buf[120];
    std::snprintf(buf, sizeof buf, "end of a %.6g s simulation, polished", run.t_end);
    r.starting_point = buf;
  } else {
    r.equilibrium = analysis::find_equilibrium(model, init.pose.X, opt);
    r.starting_point = "initial pose (minimising movement)";
  }
  io::throw_if_interrupted();  // the search ended early (failure interrupted)
  const analysis::Equilibrium& eq = r.equilibrium;
  // A starting point outside the physical region is bad input: nothing is written.
  if (eq.failure == analysis::EquilibriumFailure::starting_point_not_physical)
    throw io::ScenarioError("equilibrium: " + eq.message);
  if (r.comparison) {
    const Vec9<double> d = analysis::local_difference(eq.X, r.comparison->polished.X);
    r.comparison->joint_angle = d.head<3>().cwiseAbs().maxCoeff();
    r.comparison->position = d.segment<3>(3).cwiseAbs().maxCoeff();
    r.comparison->rotation = d.tail<3>().norm();
  }

  Workspace<double> ws;
  r.at_rest = observe(model, make_state(eq.X, Vec5<double>(Vec5<double>::Zero())), ws);
  r.dxd = model.dxd;
  r.claims = analysis::rest_point_claims(r.at_rest, r.dxd, s.params.M);
  r.json = equilibrium_json(s, r, opt);
  return r;
}

}  // namespace

EquilibriumReport compute_equilibrium(const EquilibriumRequest& req) { return compute(req, {}); }

void write_equilibrium(EquilibriumReport& r, const std::filesystem::path& dir) {
  const io::OutputFolder folder(dir);
  io::OutputSet outputs;
  r.non_finite = io::write_json(outputs.add(dir / "equilibrium.json"), r.json);
  io::throw_if_interrupted();
  outputs.commit();
  r.dir = dir;
}

EquilibriumReport equilibrium_into(const EquilibriumRequest& req, const std::filesystem::path& dir) {
  std::optional<io::OutputFolder> folder;  // held from before the work to the end
  EquilibriumReport r = compute(req, [&] { folder.emplace(dir); });
  write_equilibrium(r, dir);
  return r;
}

}  // namespace softpinch::app
