// softpinch parameters and softpinch desired-compression: what a scenario holds, printed.
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>

#include "commands.hpp"
#include "softpinch/desired_compression.hpp"

namespace softpinch::cli {

namespace {

// A command of SCENARIO and --set that prints something of the scenario.
Command add_scenario_command(CLI::App& app, const char* name, const char* help,
                             void (*print)(const io::Scenario& s)) {
  const auto [sub, args] = add_subcommand<ScenarioArgs>(app, name, help);
  add_scenario_args(sub, *args);
  return {sub, [args, print] {
            print(resolve_scenario(*args));
            return 0;
          }};
}

// What a setting allows, as the messages that refuse a value say it.
std::string allowed_text(const io::Setting& st) {
  switch (st.kind) {
    case io::SettingKind::Bool: return "true or false";
    case io::SettingKind::Choice: {
      std::string c;
      for (auto ch : st.choices) c += (c.empty() ? "" : "|") + std::string(ch);
      return c;
    }
    case io::SettingKind::RealOrDesired: return std::string(bound_text(st.bound)) + " or \"desired\"";
    case io::SettingKind::Real: break;
  }
  return std::string(bound_text(st.bound));
}

// Every setting: table, name, value, unit, what it allows, meaning.
void print_parameters(const io::Scenario& s) {
  std::printf("%-12s %-22s %-14s %-14s %-24s %s\n", "table", "name", "value", "unit", "allowed", "meaning");
  for (const auto& st : io::settings()) {
    std::ostringstream v;
    std::visit([&](const auto& x) {
      if constexpr (std::is_same_v<std::decay_t<decltype(x)>, bool>) v << (x ? "true" : "false");
      else v << x;
    }, st.get(s));
    std::printf("%-12.*s %-22.*s %-14s %-14.*s %-24s %.*s\n", int(st.table.size()), st.table.data(),
                int(st.name.size()), st.name.data(), v.str().c_str(), int(st.unit.size()), st.unit.data(),
                allowed_text(st).c_str(), int(st.doc.size()), st.doc.data());
  }
}

// F and Δx_di of Eq. 35 (MODEL.md §11).
void print_desired_compression(const io::Scenario& s) {
  const DesiredCompression d = desired_compression(s.params);
  std::printf("F     = %.10g N\ndx_d1 = %.10g m\ndx_d2 = %.10g m\n", d.F, d.dx1, d.dx2);
}

}  // namespace

Command add_parameters_command(CLI::App& app) {
  return add_scenario_command(app, "parameters", "list every setting (table, name, value, unit, meaning)",
                              print_parameters);
}

Command add_desired_compression_command(CLI::App& app) {
  return add_scenario_command(app, "desired-compression", "print F, dx_d1 and dx_d2 of Eq. 35 (MODEL.md section 11)",
                              print_desired_compression);
}

}  // namespace softpinch::cli
