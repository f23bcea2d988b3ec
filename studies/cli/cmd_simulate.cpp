// softpinch simulate: one closed-loop run, its trajectory, summary and picture.
#include <cstdio>
#include <filesystem>
#include <memory>

#include <unistd.h>

#include "commands.hpp"
#include "softpinch/observables.hpp"
#include "softpinch/pose.hpp"
#include "softpinch/simulator.hpp"
#include "softpinch/studies/json_output.hpp"
#include "softpinch/studies/plot.hpp"
#include "softpinch/studies/trajectory_csv.hpp"

namespace softpinch::cli {

namespace {

struct SimulateArgs {
  ScenarioArgs scenario;
  std::string t_end, dt_out, out;
  bool no_plot = false;
};

void print_summary(const studies::Scenario& s, const SimulationResult& r, const Observables& f,
                   const DesiredCompression& dxd, const std::filesystem::path& dir, const studies::PlotResult* plot) {
  std::printf("softpinch simulate  %s  (%s)\n", s.name.c_str(), s.source.string().c_str());
  for (const auto& o : s.overrides) std::printf("  --set %s\n", o.c_str());
  std::printf("  status        %s at t = %.6g s  (%ld steps, %ld rejected, %ld rhs, %.3g ms)\n",
              std::string(status_name(r.status)).c_str(), r.t_end, r.steps, r.rejected_steps, r.rhs_evaluations,
              1e3 * r.wall_seconds);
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

int run_simulate(const SimulateArgs& a) {
  studies::Scenario s = studies::load_scenario(a.scenario.scenario);
  for (const auto& set : a.scenario.sets) studies::apply_setting(s, set);
  // The options' own names in their errors.
  auto apply_option = [&](const char* option, const char* name, const std::string& value) {
    try {
      studies::apply_setting(s, std::string(name) + "=" + value);
    } catch (const studies::ScenarioError&) {
      throw studies::ScenarioError(std::string(option) + " " + value + ": allowed is a finite number > 0");
    }
  };
  if (!a.t_end.empty()) apply_option("--t-end", "t_end", a.t_end);
  if (!a.dt_out.empty()) apply_option("--dt-out", "dt_out", a.dt_out);
  if (!(s.sim.dt_out > 0))
    throw studies::ScenarioError((a.dt_out.empty() ? std::string("dt_out = 0") : "--dt-out " + a.dt_out) +
                                 ": allowed is a number > 0 for simulate (the trajectory needs samples)");
  studies::validate_scenario(s);
  // Everything that can reject the input runs before anything is written.
  const Pose pose = build_initial_pose(s.params, studies::resolved_pose(s));
  const Model model(s.params, pose.X.q);
  const StateVector<double> y0 = make_state(pose.X, Vec5<double>(Vec5<double>::Zero()));

  const std::filesystem::path dir = output_directory(a.out, s);
  std::filesystem::create_directories(dir);
  studies::TrajectoryWriter traj(dir / "trajectory.csv");
  Workspace<double> ws;
  // Progress on a terminal, every tenth of the run.
  const bool show_progress = isatty(fileno(stderr));
  int next_tenth = 1;
  const SimulationResult r = simulate(model, y0, s.sim, [&](double t, const StateVector<double>& y) {
    traj.write(t, observe(model, y, ws));
    if (show_progress && t >= 0.1 * next_tenth * s.sim.t_end) {
      std::fprintf(stderr, "\r  simulating  t = %.4g / %.4g s", t, s.sim.t_end);
      while (t >= 0.1 * next_tenth * s.sim.t_end) ++next_tenth;
    }
  });
  if (show_progress) std::fprintf(stderr, "\r%50s\r", "");
  traj.finish();
  const Observables fin = observe(model, r.final_state, ws);
  studies::write_json_file(dir / "summary.json", studies::summary_json(s, r, fin, pose, model.dxd));
  std::unique_ptr<studies::PlotResult> plot;
  if (!a.no_plot) {
    plot = std::make_unique<studies::PlotResult>(studies::plot_transients(
        dir / "trajectory.csv", dir, model.dxd.dx1, model.dxd.dx2, s.params.M,
        "softpinch simulate " + s.name + ": " + std::string(status_name(r.status))));
  }
  print_summary(s, r, fin, model.dxd, dir, plot.get());
  return 0;
}

}  // namespace

Command add_simulate_command(CLI::App& app) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* sub = app.add_subcommand(
      "simulate", "simulate the closed loop; writes DIR/trajectory.csv, DIR/summary.json and DIR/transients.png");
  add_scenario_args(sub, args->scenario);
  sub->add_option("--t-end", args->t_end, "end time T [s] (default 6, or the scenario's t_end)")->type_name("T");
  sub->add_option("--dt-out", args->dt_out, "trajectory sample spacing S [s] (default 0.002)")->type_name("S");
  sub->add_option("--out", args->out, "output folder (default out/SCENARIO)")->type_name("DIR");
  sub->add_flag("--no-plot", args->no_plot, "do not draw transients.png");
  return {sub, [args] { return run_simulate(*args); }};
}

}  // namespace softpinch::cli
