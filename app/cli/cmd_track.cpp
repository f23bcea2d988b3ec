// softpinch track: where on the equilibrium family a motion is, and its long-time law
// (app/track.hpp).
#include <cstdio>

#include "commands.hpp"
#include "softpinch/app/track.hpp"
#include "softpinch/io/exit_codes.hpp"

namespace softpinch::cli {

namespace {

struct TrackArgs {
  ScenarioArgs scenario;
  std::string t_end, window, dt_out, tolerance, out;
  LimitArgs limits;
  bool envelope = false, no_plot = false, quiet = false;
};

void print_law(const char* name, const app::PowerLaw& law) {
  if (!law.fitted) return;
  std::printf("  law           %s ~ t^-%.4g (+- %.2g) over t = %.4g to %.4g s (%d rows)\n", name, law.exponent,
              law.exponent_error, law.t_from, law.t_to, law.points);
}

void print_report(const app::TrackReport& r) {
  std::printf("softpinch track  %s  (%s)\n", r.summary["scenario"].get<std::string>().c_str(), r.method.c_str());
  std::printf("  status        %s at t = %.6g s (%zu rows, %ld periods integrated for %ld, %.3g s)\n", r.status.c_str(),
              r.t_end, r.rows.size(), r.periods_integrated, r.periods_covered, r.wall_seconds);
  if (!r.message.empty()) std::printf("  ended         %s\n", r.message.c_str());
  if (!r.rows.empty()) {
    const analysis::TrackRow& last = r.rows.back();
    std::printf("  last window   t = %.6g s: spin rate rms %.6g rad/s, swing %.6g rad, E above the member %.6g J\n",
                last.window.t_begin, last.window.spin_rms, last.window.angle_amplitude, last.energy_above);
    std::printf("  its member    Y1 - Y2 = %.6g m, Z1 - Z2 = %.6g m, (Z1 + Z2)/2 = %.6g m, spin angle %.6g rad\n",
                last.coords.dY, last.coords.dZ, last.coords.Zc, last.coords.spin_angle);
    std::printf("                spin mode Re %.6g /s (c_phi = 0: %.6g /s), %.6g Hz\n", last.spin.eigenvalue.real(),
                last.spin.eigenvalue_undamped.real(), last.spin.frequency_hz);
  }
  print_law("spin rms", r.spin_law);
  print_law("E above member", r.energy_law);
  print_law("Re lambda_spin(member, 0)", r.growth_law);
  std::printf("  wrote         %s, %s", (r.dir / "family_track.csv").string().c_str(),
              (r.dir / "track.json").string().c_str());
  finish_wrote_line(r.plot);
}

}  // namespace

Command add_track_command(CLI::App& app) {
  const auto [sub, args] = add_subcommand<TrackArgs>(app, "track",
      "where on the equilibrium family a motion is, window by window, and its long-time law; writes "
      "DIR/family_track.csv, DIR/track.json and DIR/family_track.png");
  add_scenario_args(sub, args->scenario);
  sub->add_option("--t-end", args->t_end, "end time T [s] (default: the scenario's t_end)")->type_name("T");
  sub->add_option("--window", args->window, "shortest window W of whole spin periods [s] (default 10; simulation)")
      ->type_name("W");
  sub->add_option("--dt-out", args->dt_out, "spacing S of the samples the windows average [s] (default 0.005)")
      ->type_name("S");
  sub->add_flag("--envelope", args->envelope,
                "follow the envelope of the returns to the spin section instead of simulating every period");
  sub->add_option("--tolerance", args->tolerance, "the envelope's step tolerance E (default 0.02)")->type_name("E");
  add_output_options(sub, args->out, args->no_plot, "family_track.png", args->quiet);
  add_limit_options(sub, args->limits, false);
  return {sub, [args] {
            app::TrackRequest req;
            fill_common_request(req, *args);
            req.t_end = args->t_end;
            req.window = args->window;
            req.dt_out = args->dt_out;
            req.tolerance = args->tolerance;
            req.envelope = args->envelope;
            const app::TrackInputs in = app::track_inputs(req);
            const app::TrackReport report = app::track_into(in, req, output_directory(args->out, in.scenario));
            // A grasp failure or a swing that stopped is a result; only failed numerics exit 3.
            const bool failed = report.status == "integration_failed" || report.status == "step_failed";
            if (!args->quiet || failed) print_report(report);
            if (failed) {
              std::fprintf(stderr, "softpinch: track: integration failed: %s\n", report.message.c_str());
              return io::kExitIntegrationFailed;
            }
            return io::kExitDone;
          }};
}

}  // namespace softpinch::cli
