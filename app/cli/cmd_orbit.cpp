// softpinch orbit: a periodic orbit of the spin, or the return map's drift per period where
// none closes (app/orbit.hpp).
#include <cstdio>

#include "commands.hpp"
#include "softpinch/app/orbit.hpp"
#include "softpinch/io/exit_codes.hpp"

namespace softpinch::cli {

namespace {

struct OrbitArgs {
  ScenarioArgs scenario;
  std::string from_simulation, at, amplitude, tolerance, out;
  LimitArgs limits;
  bool no_plot = false, quiet = false;
};

void print_report(const app::OrbitReport& r) {
  const nlohmann::json& j = r.summary;
  std::printf("softpinch orbit  %s\n", j["scenario"].get<std::string>().c_str());
  std::printf("  start         %s\n", r.start.c_str());
  std::printf("  status        %s (%s), %d Newton steps + %d searching, %.3g s\n", j["status"].get<std::string>().c_str(),
              j["verdict"].get<std::string>().c_str(), r.solve.iterations, r.solve.search_iterations, r.wall_seconds);
  if (!r.solve.message.empty()) std::printf("  note          %s\n", r.solve.message.c_str());
  if (r.solve.status == analysis::OrbitStatus::failed) return;
  std::printf("  period        %.10g s (+- %.2g), swing %.6g rad, E above the member %.6g J\n", r.solve.period,
              r.period_error, r.swing, r.energy_above);
  const nlohmann::json& d = j["drift_per_period"];
  const nlohmann::json& e = j["drift_per_period_error"];
  std::printf("  per period    energy %.6g J (+- %.2g), (Z1 + Z2)/2 %.6g m (+- %.2g), spin angle %.6g rad (+- %.2g)\n",
              d["energy"].get<double>(), e.value("energy", 0.0), d["Zc"].get<double>(), e.value("Zc", 0.0),
              d["spin_angle"].get<double>(), e.value("spin_angle", 0.0));
  std::printf("  multipliers  ");
  for (const auto& m : r.solve.multipliers)
    if (std::abs(m.value) > 1e-3)
      std::printf(" %.8g%+.3gi (%s)", m.value.real(), m.value.imag(), std::string(analysis::multiplier_kind_name(m.kind)).c_str());
  std::printf("\n                the rest below 1e-3 in modulus; error %.2g\n", r.multiplier_error);
  std::printf("  wrote         %s, %s, %s", (r.dir / "orbit.json").string().c_str(), (r.dir / "orbit.csv").string().c_str(),
              (r.dir / "orbit_multipliers.csv").string().c_str());
  finish_wrote_line(r.plot);
}

}  // namespace

Command add_orbit_command(CLI::App& app) {
  const auto [sub, args] = add_subcommand<OrbitArgs>(app, "orbit",
      "a periodic orbit of the spin with its Floquet multipliers, or the drift per period of the return map where "
      "none closes; writes DIR/orbit.json, DIR/orbit.csv, DIR/orbit_multipliers.csv and DIR/orbit.png");
  add_scenario_args(sub, args->scenario);
  struct Option {
    const char* flag;
    std::string* value;
    const char* type;
    const char* help;
  };
  const Option options[] = {
      {"--from-simulation", &args->from_simulation, "T",
       "start from the scenario's run at time T, at its next turning point [s] (default 0)"},
      {"--at", &args->at, "FILE",
       "start from a run's final state (its summary.json), or with --amplitude from this stored equilibrium"},
      {"--amplitude", &args->amplitude, "A",
       "start from a swing of A along the spin mode of --at, or of the scenario's X_d [rad]"},
      {"--tolerance", &args->tolerance, "E", "Newton's tolerance E, scaled coordinates (default 1e-10)"}};
  for (const Option& o : options) sub->add_option(o.flag, *o.value, o.help)->type_name(o.type);
  add_output_options(sub, args->out, args->no_plot, "orbit.png", args->quiet);
  add_limit_options(sub, args->limits, false);
  return {sub, [args] {
            app::OrbitRequest req;
            fill_common_request(req, *args);
            req.from_simulation = args->from_simulation;
            req.at = args->at;
            req.amplitude = args->amplitude;
            req.tolerance = args->tolerance;
            const app::OrbitInputs in = app::orbit_inputs(req);
            const app::OrbitReport report = app::orbit_into(in, req, output_directory(args->out, in.scenario));
            const bool failed = report.solve.status == analysis::OrbitStatus::failed;
            if (!args->quiet || failed) print_report(report);
            if (failed) {
              std::fprintf(stderr, "softpinch: orbit: %s\n", report.solve.message.c_str());
              return io::kExitNotConverged;
            }
            return io::kExitDone;
          }};
}

}  // namespace softpinch::cli
