#include "commands.hpp"

namespace softpinch::cli {

void add_scenario_args(CLI::App* sub, ScenarioArgs& args) {
  sub->add_option("scenario", args.scenario,
                  "scenario name in studies/scenarios (paper, centred) or a path to a .toml file")
      ->capture_default_str();
  sub->add_option("--set", args.sets, "override one setting, NAME=VALUE (repeatable; `softpinch parameters` lists names)")
      ->type_name("NAME=VALUE")
      ->take_all();
}

studies::Scenario resolve_scenario(const ScenarioArgs& args) {
  studies::Scenario s = studies::load_scenario(args.scenario);
  for (const auto& a : args.sets) studies::apply_setting(s, a);
  studies::validate_scenario(s);
  return s;
}

std::filesystem::path output_directory(const std::string& out_option, const studies::Scenario& s) {
  return out_option.empty() ? std::filesystem::path("out") / s.name : std::filesystem::path(out_option);
}

}  // namespace softpinch::cli
