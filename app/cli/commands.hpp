// The softpinch command line: one file per command, each adding its subcommand here.
#pragma once

#include <cstdio>
#include <optional>

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "softpinch/app/simulate.hpp"
#include "softpinch/io/gnuplot.hpp"
#include "softpinch/io/run_limits.hpp"
#include "softpinch/io/scenario.hpp"

namespace softpinch::cli {

// A command's entry point, run after parsing when its subcommand was chosen.
using Action = std::function<int()>;

struct Command {
  CLI::App* app;
  Action run;
};

// A subcommand NAME of APP and the arguments its options fill (kept alive by the command's
// action, which runs after parsing).
template <class Args>
std::pair<CLI::App*, std::shared_ptr<Args>> add_subcommand(CLI::App& app, const std::string& name,
                                                           const std::string& help) {
  return {app.add_subcommand(name, help), std::make_shared<Args>()};
}

// SCENARIO and --set NAME=VALUE..., shared by every command that reads a scenario.
struct ScenarioArgs {
  std::string scenario = "paper";
  std::vector<std::string> sets;
};
void add_scenario_args(CLI::App* sub, ScenarioArgs& args);
io::Scenario resolve_scenario(const ScenarioArgs& args);

// --solver ipopt|nlopt (the solver of an equilibrium's minimising-movement steps).
CLI::Option* add_solver_option(CLI::App* sub, std::string& solver, const std::string& help);

// --out DIR, or out/SCENARIO when it is not given.
std::filesystem::path output_directory(const std::string& out_option, const io::Scenario& s);
// --out DIR and --quiet, the options of every command that writes a folder (an empty DIR,
// --out "", is refused with every empty option in main.cpp); with a picture to draw, --no-plot
// ("do not draw PICTURE") between them.
void add_output_options(CLI::App* sub, std::string& out, bool& quiet);
void add_output_options(CLI::App* sub, std::string& out, bool& no_plot, const std::string& picture, bool& quiet);

// --max-rows N and --max-steps N: the limits of run_limits.hpp, raised by the user.
struct LimitArgs {
  std::string max_rows, max_steps;
};
void add_limit_options(CLI::App* sub, LimitArgs& args, bool rows);
io::RunLimits resolve_limits(const LimitArgs& args);

// The end of a report's "wrote" line: the picture when it was drawn, then the newline, and a
// line saying why it was not drawn when it was tried and failed.
inline void finish_wrote_line(const std::optional<io::PlotResult>& plot) {
  if (plot && plot->drawn) std::printf(", %s", plot->image.string().c_str());
  std::printf("\n");
  if (plot && !plot->drawn) std::printf("  picture       not drawn: %s\n", plot->message.c_str());
}

// The fields a scenario command's request shares with the others, from its arguments (a
// scenario, --set, --no-plot, --quiet and the limit flags).
template <class Request, class Args>
void fill_common_request(Request& req, const Args& args) {
  req.scenario = args.scenario.scenario;
  req.sets = args.scenario.sets;
  req.plot = !args.no_plot;
  req.quiet = args.quiet;
  req.limits = resolve_limits(args.limits);
}

// The report of a finished simulate run on stdout, then its view.html when VIEW (written
// after the report, as `softpinch view DIR` would); returns the exit code. QUIET: the report
// only when the run failed. Shared by `simulate` and `study --sample I`.
int finish_simulate_run(const io::Scenario& s, const app::SimulateReport& report, bool view, bool quiet);

Command add_simulate_command(CLI::App& app);
Command add_desired_compression_command(CLI::App& app);
Command add_parameters_command(CLI::App& app);
Command add_stability_command(CLI::App& app);
Command add_equilibrium_command(CLI::App& app);
Command add_study_command(CLI::App& app);
Command add_study_merge_command(CLI::App* study);  // `study merge`, added by add_study_command
Command add_view_command(CLI::App& app);
Command add_continuation_command(CLI::App& app);
Command add_track_command(CLI::App& app);
Command add_orbit_command(CLI::App& app);

}  // namespace softpinch::cli
