// softpinch simulate: one closed-loop run, its trajectory, summary and picture.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

#include "commands.hpp"
#include "softpinch/observables.hpp"
#include "softpinch/pose.hpp"
#include "softpinch/simulator.hpp"
#include "softpinch/studies/exit_codes.hpp"
#include "softpinch/studies/initial_state.hpp"
#include "softpinch/studies/input_text.hpp"
#include "softpinch/studies/interrupt.hpp"
#include "softpinch/studies/json_output.hpp"
#include "softpinch/studies/output_file.hpp"
#include "softpinch/studies/plot.hpp"
#include "softpinch/studies/progress.hpp"
#include "softpinch/studies/trajectory_csv.hpp"
#include "softpinch/studies/view.hpp"

namespace softpinch::cli {

namespace {

struct SimulateArgs {
  ScenarioArgs scenario;
  std::string t_end, dt_out, out;
  LimitArgs limits;
  bool no_plot = false, quiet = false, view = false;
};

void print_summary(const studies::Scenario& s, const SimulationResult& r, const Observables& f,
                   const DesiredCompression& dxd, const std::filesystem::path& dir, const studies::PlotResult* plot) {
  std::printf("softpinch simulate  %s  (%s)\n", s.name.c_str(), s.source.string().c_str());
  for (const auto& o : s.overrides) std::printf("  --set %s\n", o.c_str());
  std::printf("  status        %s at t = %.6g s  (%ld steps, %ld rejected, %ld rhs, %.3g ms)\n",
              std::string(status_name(r.status)).c_str(), r.t_end, r.steps, r.rejected_steps, r.rhs_evaluations,
              1e3 * r.wall_seconds);
  if (r.failed_check != Check::none)
    std::printf("  failed check  %s: %s\n", std::string(check_name(r.failed_check)).c_str(),
                r.failure_message.c_str());
  std::printf("  energy        E(0) = %.9g J, E(end) = %.9g J, dissipated %.9g J\n", r.energy_initial, r.energy_final,
              r.dissipated);
  std::printf("  checks        |E(end) - E(0) + int D| = %.3g J, max rise of E %.3g J, max |A v| = %.3g m/s\n",
              r.energy_identity_error, r.max_energy_increase, r.max_constraint_residual);
  std::printf("  rim           largest contact angle from a link axis %.3f deg (rim at 90)\n", r.max_rim_angle_deg);
  std::printf("  final         dx = (%.6g, %.6g) m vs dx_d = (%.6g, %.6g) m\n", f.dx1, f.dx2, dxd.dx1, dxd.dx2);
  std::printf("                Y1 - Y2 = %.6g m, Z1 - Z2 = %.6g m, M_hat = %.6g kg (M = %.6g)\n", f.Y1 - f.Y2,
              f.Z1 - f.Z2, f.M_hat, s.params.M);
  std::printf("                spin rate %.6g rad/s, E = %.9g J, paper dP + W = %.9g J\n", f.spin_rate, f.energy,
              f.paper_potential);
  std::printf("  wrote         %s, %s", (dir / "trajectory.csv").string().c_str(), (dir / "summary.json").string().c_str());
  if (plot && plot->drawn) std::printf(", %s", plot->image.string().c_str());
  std::printf("\n");
  if (plot && !plot->drawn) std::printf("  picture       not drawn: %s\n", plot->message.c_str());
}

// Why the run is integration_failed (exit 3), or "": a failed check of the run, or a
// non-finite number in its outputs (written as nan/inf, listed in summary.json).
std::string failure_line(const SimulationResult& r, const studies::TrajectoryWriter& trajectory,
                         const std::vector<std::string>& summary_non_finite) {
  std::string line;
  if (r.status == Status::integration_failed) {
    char buf[80];
    std::snprintf(buf, sizeof buf, "integration failed at t = %.6g s", r.t_end);
    line = buf;
    if (r.failed_check != Check::none)
      line += ": " + std::string(check_name(r.failed_check)) +
              (r.failure_message.empty() ? "" : " (" + r.failure_message + ")");
  }
  std::string where;
  if (trajectory.non_finite_rows() > 0) {
    std::string columns;
    for (const auto& c : trajectory.non_finite_columns()) columns += (columns.empty() ? "" : ", ") + c;
    char buf[64];
    std::snprintf(buf, sizeof buf, " from t = %.6g s", trajectory.first_non_finite_t());
    where = "trajectory.csv (" + studies::shown(columns) + buf + ")";
  }
  if (!summary_non_finite.empty())
    where += (where.empty() ? "" : " and ") + std::string("summary.json (") + summary_non_finite.front() +
             (summary_non_finite.size() > 1 ? ", ..." : "") + ")";
  if (!where.empty())
    line += (line.empty() ? "integration failed: " : "; ") + std::string("non-finite numbers in ") + where +
            ", written as nan/inf and listed in summary.json";
  return line;
}

// The scenario with the options applied, checked; every error names what the user wrote.
studies::Scenario checked_scenario(const SimulateArgs& a) {
  studies::Scenario s = studies::load_scenario(a.scenario.scenario);
  for (const auto& set : a.scenario.sets) studies::apply_setting(s, set);
  auto apply_option = [&](const char* option, const char* name, const std::string& value) {
    try {
      studies::apply_setting(s, std::string(name) + "=" + value);
    } catch (const studies::ScenarioError&) {
      throw studies::ScenarioError(std::string(option) + " " + studies::shown(value) +
                                   ": allowed is a finite number > 0");
    }
  };
  if (!a.t_end.empty()) apply_option("--t-end", "t_end", a.t_end);
  if (!a.dt_out.empty()) apply_option("--dt-out", "dt_out", a.dt_out);
  if (!(s.sim.dt_out > 0))
    throw studies::ScenarioError((a.dt_out.empty() ? std::string("dt_out = 0") : "--dt-out " + studies::shown(a.dt_out)) +
                                 ": allowed is a number > 0 for simulate (the trajectory needs samples)");
  // A --t-end shorter than the sample spacing the user did not set is --t-end's error.
  if (!a.t_end.empty() && a.dt_out.empty() && s.sim.dt_out > s.sim.t_end)
    throw studies::ScenarioError("--t-end " + studies::shown(a.t_end) + ": allowed is t_end >= dt_out = " +
                                 studies::format_number(s.sim.dt_out) + " s (the sample spacing; --dt-out sets it)");
  if (!a.t_end.empty() && s.sim.method == Method::rk4 && s.sim.dt_fixed > s.sim.t_end)
    throw studies::ScenarioError("--t-end " + studies::shown(a.t_end) + ": allowed is t_end >= dt = " +
                                 studies::format_number(s.sim.dt_fixed) + " s (the rk4 step)");
  studies::validate_scenario(s);
  studies::RunInputs shown_as = studies::run_inputs_as_settings(s.sim);
  if (!a.t_end.empty()) shown_as.t_end = "--t-end " + studies::shown(a.t_end);
  if (!a.dt_out.empty()) shown_as.dt_out = "--dt-out " + studies::shown(a.dt_out);
  studies::check_run_limits(s.sim, shown_as, true, resolve_limits(a.limits));
  return s;
}

}  // namespace

int simulate_into(const studies::Scenario& s, const std::filesystem::path& dir, const SimulateOutputs& a) {
  // SIGINT and SIGTERM end the command with 130, keeping the earlier outputs.
  studies::install_interrupt_handlers();
  if (a.view && !studies::viewer_available()) throw studies::ViewError(studies::viewer_missing_reason());
  const studies::InitialState init = studies::initial_state(s);
  const Model& model = init.model;
  studies::ensure_writable_directory(dir);

  // Every output is staged and renamed at the end, together, or not at all.
  studies::OutputSet outputs;
  studies::AtomicFile& trajectory_file = outputs.add(dir / "trajectory.csv");
  studies::TrajectoryWriter trajectory(trajectory_file);
  Workspace<double> ws;
  studies::Progress progress("simulate " + s.name + " t =", s.sim.t_end, "s", studies::Progress::style_for(a.quiet));
  const SimulationResult r = simulate(model, init.y0, s.sim, [&](double t, const StateVector<double>& y) {
    studies::throw_if_interrupted();
    trajectory.write(t, observe(model, y, ws));
    progress.update(t);
  });
  progress.finish();
  studies::throw_if_interrupted();

  const Observables fin = observe(model, r.final_state, ws);
  nlohmann::json summary = studies::summary_json(s, r, fin, init.pose, model.dxd);
  nlohmann::json traj_flags = {{"rows", trajectory.non_finite_rows()},
                               {"columns", trajectory.non_finite_columns()}};
  if (trajectory.non_finite_rows() > 0) traj_flags["first_t"] = trajectory.first_non_finite_t();
  summary["trajectory_non_finite"] = traj_flags;
  const std::vector<std::string> non_finite = studies::write_json(outputs.add(dir / "summary.json"), summary);

  std::optional<studies::PlotResult> plot;
  if (a.no_plot) {
    studies::retire_picture(outputs, dir / "transients.gp", dir / "transients.png");
  } else {
    plot = studies::plot_transients(outputs, trajectory_file, dir, model.dxd.dx1, model.dxd.dx2, s.params.M,
                                    "softpinch simulate " + s.name + ": " + std::string(status_name(r.status)));
  }
  studies::throw_if_interrupted();
  outputs.commit();

  print_summary(s, r, fin, model.dxd, dir, plot ? &*plot : nullptr);
  if (a.view) {
    const studies::ViewResult v = studies::write_view(dir);
    std::printf("  view          %s\n", v.file.string().c_str());
  }
  const std::string failure = failure_line(r, trajectory, non_finite);
  if (!failure.empty()) {
    std::fprintf(stderr, "softpinch: %s\n", failure.c_str());
    return studies::kExitIntegrationFailed;
  }
  return studies::kExitDone;
}

namespace {

int run_simulate(const SimulateArgs& a) {
  // Everything that can reject the input runs before anything is written.
  const studies::Scenario s = checked_scenario(a);
  return simulate_into(s, output_directory(a.out, s), {a.no_plot, a.quiet, a.view});
}

}  // namespace

Command add_simulate_command(CLI::App& app) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* sub = app.add_subcommand(
      "simulate", "simulate the closed loop; writes DIR/trajectory.csv, DIR/summary.json and DIR/transients.png");
  add_scenario_args(sub, args->scenario);
  sub->add_option("--t-end", args->t_end, "end time T [s] (default 6, or the scenario's t_end)")->type_name("T");
  sub->add_option("--dt-out", args->dt_out, "trajectory sample spacing S [s] (default 0.002)")->type_name("S");
  add_out_option(sub, args->out);
  sub->add_flag("--no-plot", args->no_plot, "do not draw transients.png");
  sub->add_flag("--quiet", args->quiet, "no progress on stderr");
  sub->add_flag("--view", args->view, "also write DIR/view.html, the run in 3-D (as softpinch view DIR)");
  add_limit_options(sub, args->limits, true);
  return {sub, [args] { return run_simulate(*args); }};
}

}  // namespace softpinch::cli
