#include "commands.hpp"

#include "softpinch/app/simulate.hpp"
#include "softpinch/io/input_text.hpp"

namespace softpinch::cli {

void add_scenario_args(CLI::App* sub, ScenarioArgs& args) {
  sub->add_option("scenario", args.scenario,
                  "scenario name in studies/scenarios (paper, centred) or a path to a .toml file")
      ->type_name("SCENARIO")
      ->capture_default_str();
  // One NAME=VALUE per --set, so that `--set k1=1 centred` leaves the scenario name alone.
  sub->add_option("--set", args.sets, "override one setting, NAME=VALUE (repeatable; `softpinch parameters` lists names)")
      ->type_name("NAME=VALUE")
      ->expected(1)
      ->allow_extra_args(false)
      ->take_all();
}

io::Scenario resolve_scenario(const ScenarioArgs& args) { return app::resolve_scenario(args.scenario, args.sets); }

std::filesystem::path output_directory(const std::string& out_option, const io::Scenario& s) {
  return out_option.empty() ? std::filesystem::path("out") / s.name : std::filesystem::path(out_option);
}

CLI::Option* add_solver_option(CLI::App* sub, std::string& solver, const std::string& help) {
  return sub->add_option("--solver", solver, help)->check(CLI::IsMember({"ipopt", "nlopt"}))->capture_default_str();
}

namespace {

void add_out_option(CLI::App* sub, std::string& out) {
  // An empty DIR is refused with every other empty option (main.cpp).
  sub->add_option("--out", out, "output folder (default out/SCENARIO)")->type_name("DIR");
}

void add_quiet_flag(CLI::App* sub, bool& quiet) {
  sub->add_flag("--quiet", quiet, "no progress on stderr, and nothing printed on success");
}

}  // namespace

void add_output_options(CLI::App* sub, std::string& out, bool& quiet) {
  add_out_option(sub, out);
  add_quiet_flag(sub, quiet);
}

void add_output_options(CLI::App* sub, std::string& out, bool& no_plot, const std::string& picture, bool& quiet) {
  add_out_option(sub, out);
  sub->add_flag("--no-plot", no_plot, "do not draw " + picture);
  add_quiet_flag(sub, quiet);
}

void add_limit_options(CLI::App* sub, LimitArgs& args, bool rows) {
  const io::RunLimits defaults;
  if (rows)
    sub->add_option("--max-rows", args.max_rows,
                    "refuse runs that would write more trajectory rows than N (default " +
                        io::format_number(defaults.max_rows) + ", about 0.8 GB)")
        ->type_name("N");
  sub->add_option("--max-steps", args.max_steps,
                  "refuse runs that need more integration steps than N (default " +
                      io::format_number(defaults.max_steps) + ")")
      ->type_name("N");
}

io::RunLimits resolve_limits(const LimitArgs& args) {
  io::RunLimits limits;
  if (!args.max_rows.empty()) limits.max_rows = io::parse_limit("--max-rows", args.max_rows);
  if (!args.max_steps.empty()) limits.max_steps = io::parse_limit("--max-steps", args.max_steps);
  return limits;
}

}  // namespace softpinch::cli
