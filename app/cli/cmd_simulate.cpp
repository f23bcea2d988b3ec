// softpinch simulate: one closed-loop run, its trajectory, summary and picture (app/simulate.hpp).
#include <cstdio>
#include <memory>

#include "commands.hpp"
#include "softpinch/app/simulate.hpp"
#include "softpinch/app/view.hpp"
#include "softpinch/io/exit_codes.hpp"

namespace softpinch::cli {

namespace {

struct SimulateArgs {
  ScenarioArgs scenario;
  std::string t_end, dt_out, out;
  LimitArgs limits;
  bool no_plot = false, quiet = false, view = false;
};

void print_summary(const io::Scenario& s, const app::SimulateReport& report) {
  const SimulationResult& r = report.run;
  const Observables& f = report.final_state;
  const DesiredCompression& dxd = report.dxd;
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
  const std::filesystem::path& dir = report.dir;
  std::printf("  wrote         %s, %s", (dir / "trajectory.csv").string().c_str(),
              (dir / "summary.json").string().c_str());
  finish_wrote_line(report.plot);
}

}  // namespace

int finish_simulate_run(const io::Scenario& s, const app::SimulateReport& report, bool view, bool quiet) {
  // --quiet: nothing on stdout when the run succeeds.
  const bool print = !quiet || !report.failure.empty();
  if (print) print_summary(s, report);
  if (view) {
    const app::ViewResult v = app::write_view(report.dir);
    if (print) std::printf("  view          %s\n", v.file.string().c_str());
  }
  if (!report.failure.empty()) {
    std::fprintf(stderr, "softpinch: %s\n", report.failure.c_str());
    return io::kExitIntegrationFailed;
  }
  return io::kExitDone;
}

Command add_simulate_command(CLI::App& app) {
  const auto [sub, args] = add_subcommand<SimulateArgs>(app,
      "simulate", "simulate the closed loop; writes DIR/trajectory.csv, DIR/summary.json and DIR/transients.png");
  add_scenario_args(sub, args->scenario);
  sub->add_option("--t-end", args->t_end, "end time T [s] (default 6, or the scenario's t_end)")->type_name("T");
  sub->add_option("--dt-out", args->dt_out, "trajectory sample spacing S [s] (default 0.002; simulate refuses 0: its trajectory needs samples)")->type_name("S");
  add_output_options(sub, args->out, args->no_plot, "transients.png", args->quiet);
  sub->add_flag("--view", args->view, "also write DIR/view.html, the run in 3-D (as softpinch view DIR)");
  add_limit_options(sub, args->limits, true);
  return {sub, [args] {
            // Everything that can reject the input runs before anything is written.
            const io::Scenario s = app::simulate_scenario(args->scenario.scenario, args->scenario.sets, args->t_end,
                                                          args->dt_out, resolve_limits(args->limits));
            const app::SimulateReport report = app::simulate_into(s, output_directory(args->out, s),
                                                                  {!args->no_plot, args->view, args->quiet});
            return finish_simulate_run(s, report, args->view, args->quiet);
          }};
}

}  // namespace softpinch::cli
