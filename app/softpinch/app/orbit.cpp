#include "softpinch/app/orbit.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>

#include "softpinch/analysis/chart.hpp"
#include "softpinch/analysis/equilibrium.hpp"
#include "softpinch/analysis/section_return.hpp"
#include "softpinch/app/orbit_files.hpp"
#include "softpinch/app/stability.hpp"
#include "softpinch/io/initial_state.hpp"
#include "softpinch/io/input_text.hpp"
#include "softpinch/io/interrupt.hpp"
#include "softpinch/io/output_folder.hpp"

namespace softpinch::app {

namespace fs = std::filesystem;
using analysis::OrbitSolve;

namespace {

double number_option(const char* option, const std::string& text, double lo, double hi, bool lo_open,
                     const char* allowed) {
  const std::optional<double> v = io::parse_number(text);
  if (!v || !std::isfinite(*v) || *v > hi || (lo_open ? !(*v > lo) : !(*v >= lo)))
    throw io::ScenarioError(std::string(option) + " " + io::shown(text) + ": allowed is " + allowed);
  return *v;
}

// The velocities v (9) of a simulate run's final state in the summary.json PATH (already read
// as a configuration by read_configuration), or nullopt when the file holds none.
std::optional<Vec9<double>> final_velocity(const fs::path& path) {
  std::ifstream in(path);
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (!j.is_object() || !j.contains("final") || !j["final"].is_object() || !j["final"].contains("v")) return std::nullopt;
  const nlohmann::json& v = j["final"]["v"];
  if (!v.is_array() || v.size() != 9) return std::nullopt;
  Vec9<double> out;
  for (int i = 0; i < 9; ++i) {
    if (!v[i].is_number()) return std::nullopt;
    out[i] = v[i].get<double>();
  }
  return out;
}

// The state of a run's final configuration and velocities: ν from v = N(X) ν, refused when v
// is not admissible there (the file is not a final state of this scenario).
StateVector<double> run_state(const Model& m, const std::string& at) {
  const Configuration<double> X = read_configuration(at);
  const Vec9<double> v = *final_velocity(at);
  const Mat95<double> N = analysis::null_space_at(m, X);
  const Vec5<double> nu = N.colPivHouseholderQr().solve(v);
  if (!((N * nu - v).cwiseAbs().maxCoeff() <= 1e-9 * std::max(1.0, v.cwiseAbs().maxCoeff())))
    throw io::ScenarioError("--at " + io::shown(at) + ": its final velocities are not rolling-admissible for this "
                            "scenario's model (another scenario's run?)");
  StateVector<double> y = make_state(X, nu, 0.0);
  y.segment<4>(StateIndex::quat).normalize();
  return y;
}

// The state the solve starts from, on Σ, and where it came from in words.
std::pair<StateVector<double>, std::string> start_state(const OrbitInputs& in, const Model& m,
                                                        const io::InitialState& init) {
  StateVector<double> y = init.y0;
  std::string from = "the scenario's initial state";
  if (in.amplitude) {
    analysis::EquilibriumOptions eo;
    const analysis::Equilibrium eq = in.at.empty() ? analysis::find_equilibrium(m, init.pose.X, eo)
                                                   : analysis::polish_equilibrium(m, read_configuration(in.at), eo);
    io::throw_if_interrupted();
    if (!eq.converged)
      throw io::ScenarioError((in.at.empty() ? std::string("equilibrium") : "--at " + io::shown(in.at)) +
                              ": no equilibrium to start from: " + eq.message);
    const std::optional<StateVector<double>> s = analysis::spin_mode_start(m, eq.X, *in.amplitude);
    if (!s)
      throw io::ScenarioError("--amplitude " + io::format_number(*in.amplitude) +
                              ": the equilibrium has no oscillatory spin mode to swing along");
    y = *s;
    from = "a swing of " + io::format_number(*in.amplitude) + " rad along the spin mode of " +
           (in.at.empty() ? std::string("the scenario's X_d") : in.at);
  } else if (!in.at.empty()) {
    y = run_state(m, in.at);
    from = "the final state of the run " + in.at;
  } else if (in.from_simulation > 0) {
    SimulationOptions sim = in.scenario.sim;
    sim.t_end = in.from_simulation;
    sim.dt_out = 0;
    const SimulationResult run = simulate(m, init.y0, sim);
    io::throw_if_interrupted();
    if (run.status != Status::held)
      throw io::ScenarioError("--from-simulation " + io::format_number(in.from_simulation) +
                              ": the run ended " + std::string(status_name(run.status)) + " at t = " +
                              io::format_number(run.t_end) + " s");
    y = run.final_state;
    from = "the scenario's run at t = " + io::format_number(in.from_simulation) + " s";
  }
  const analysis::SectionReturn land = analysis::land_on_section(m, y, analysis::ReturnOptions{});
  io::throw_if_interrupted();
  if (land.status != analysis::ReturnStatus::returned)
    throw io::ScenarioError("orbit: " + from + " reaches no turning point of the spin within 20 s (" +
                            std::string(analysis::return_status_name(land.status)) + ")");
  return {land.y, from + ", at its next turning point"};
}

double multiplier_difference(const OrbitSolve<StateVector<double>>& a, const OrbitSolve<StateVector<double>>& b) {
  double worst = 0;
  for (size_t i = 0; i < std::min(a.multipliers.size(), b.multipliers.size()); ++i)
    worst = std::max(worst, std::abs(a.multipliers[i].value - b.multipliers[i].value));
  return worst;
}

// An orbit closes only where its drift per period is within that drift's own error: a return
// that closes to a loose --tolerance but still moves its pins (the energy it dissipates every
// period) is no orbit, and is reported as the drift it is.
void refuse_a_drifting_closure(const analysis::ClosedLoopOrbitProblem& problem, OrbitReport& rep) {
  constexpr double kDriftOverError = 100;
  const Eigen::VectorXd pins = problem.pins(rep.solve.point);
  for (int i = 0; i < rep.solve.pin_change.size(); ++i) {
    const double floor = 1e-13 * (1 + std::abs(pins[i]));
    if (std::abs(rep.solve.pin_change[i]) > kDriftOverError * rep.pin_change_error[i] + floor) {
      rep.solve.status = analysis::OrbitStatus::drifts;
      rep.solve.message = "the return closes to the tolerance, but its pins still move by more than their error "
                          "every period: no orbit (a tighter --tolerance shows the drift)";
      return;
    }
  }
}

// The point's member, its spin mode, the swing and the energy above the member.
void describe_point(const Model& m, OrbitReport& rep) {
  const Configuration<double> X = configuration_of(rep.solve.point);
  rep.energy = analysis::state_energy(m, rep.solve.point);
  rep.member = analysis::period_member(m, rep.solve.point);
  if (!rep.member.found) return;
  rep.member_spin = analysis::member_spin(m, rep.member.X);
  rep.energy_above = rep.energy - analysis::potential_at(m, rep.member.X);
  rep.swing = std::abs(analysis::spin_angle_of(X) - analysis::spin_angle_of(rep.member.X));
}

OrbitReport run_orbit(const OrbitInputs& in) {
  const auto wall0 = std::chrono::steady_clock::now();
  const io::InitialState init = io::initial_state(in.scenario);
  const Model& m = init.model;
  OrbitReport rep;
  rep.model = m;
  const auto [y0, from] = start_state(in, m, init);
  rep.start = from;
  analysis::OrbitOptions opt;
  opt.tolerance = in.tolerance;
  analysis::VariationalControl coarse;
  const analysis::ClosedLoopOrbitProblem problem(m, coarse);
  rep.solve = analysis::solve_orbit(problem, y0, opt);
  io::throw_if_interrupted();
  if (rep.solve.status != analysis::OrbitStatus::failed) {
    analysis::VariationalControl fine = coarse;
    fine.rtol /= 100;
    fine.atol /= 100;
    const analysis::ClosedLoopOrbitProblem finer(m, fine);
    const OrbitSolve<StateVector<double>> check = analysis::solve_orbit(finer, rep.solve.point, opt);
    io::throw_if_interrupted();
    if (check.status == rep.solve.status) {
      rep.period_error = std::abs(check.period - rep.solve.period);
      rep.pin_change_error = (check.pin_change - rep.solve.pin_change).cwiseAbs();
      rep.multiplier_error = multiplier_difference(check, rep.solve);
      if (rep.solve.status == analysis::OrbitStatus::closed) refuse_a_drifting_closure(problem, rep);
    } else {
      rep.solve.message = "the check at 100 times tighter tolerances ended " +
                          std::string(analysis::orbit_status_name(check.status)) + ": no error estimate";
      if (check.status == analysis::OrbitStatus::drifts) rep.solve.status = analysis::OrbitStatus::drifts;
    }
    describe_point(m, rep);
    analysis::ReturnOptions ro;
    ro.rtol = coarse.rtol;
    ro.atol = coarse.atol;
    analysis::next_return(m, rep.solve.point, ro,
                          [&](double t, const StateVector<double>& y) { rep.period.emplace_back(t, y); });
    io::throw_if_interrupted();
  }
  rep.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  rep.summary = orbit_json(in, rep);
  return rep;
}

}  // namespace

OrbitInputs orbit_inputs(const OrbitRequest& r) {
  OrbitInputs in;
  io::Scenario s = io::load_scenario(r.scenario);
  for (const auto& set : r.sets) io::apply_setting(s, set);
  io::validate_scenario(s);
  if (!r.from_simulation.empty())
    in.from_simulation = number_option("--from-simulation", r.from_simulation, 0, 1e6, false,
                                       "a number from 0 to 1e6 [s]");
  if (!r.amplitude.empty())
    in.amplitude = number_option("--amplitude", r.amplitude, 0, 1.5, true, "a number in (0, 1.5] [rad]");
  if ((in.amplitude || !r.at.empty()) && in.from_simulation > 0)
    throw io::ScenarioError("--from-simulation " + io::shown(r.from_simulation) +
                            ": allowed is one start, --from-simulation, --at or --amplitude");
  if (!r.tolerance.empty())
    in.tolerance = number_option("--tolerance", r.tolerance, 0, 1e-3, true, "a number in (0, 1e-3]");
  if (!r.at.empty()) {
    read_configuration(r.at);  // a bad file is refused before any work
    if (!in.amplitude && !final_velocity(r.at))
      throw io::ScenarioError("--at " + io::shown(r.at) + ": without --amplitude it needs a run's summary.json (its "
                              "final state with its velocities v); an equilibrium needs --amplitude A");
  }
  in.at = r.at;
  if (in.from_simulation > 0) {
    SimulationOptions sim = s.sim;
    sim.t_end = in.from_simulation;
    sim.dt_out = 0;
    io::RunInputs shown_as = io::run_inputs_as_settings(sim);
    shown_as.t_end = "--from-simulation " + io::shown(r.from_simulation);
    io::check_run_cost(s, sim, shown_as, false, r.limits);
  }
  in.scenario = std::move(s);
  return in;
}

OrbitReport orbit_run(const OrbitRequest& request) { return run_orbit(orbit_inputs(request)); }

OrbitReport orbit_into(const OrbitRequest& request, const fs::path& dir) {
  return orbit_into(orbit_inputs(request), request, dir);  // every input checked before the folder is claimed
}

OrbitReport orbit_into(const OrbitInputs& in, const OrbitRequest& request, const fs::path& dir) {
  const io::OutputFolder folder(dir);
  OrbitReport rep = run_orbit(in);
  rep.dir = dir;
  write_orbit_files(rep, dir, request.plot);
  return rep;
}

}  // namespace softpinch::app
