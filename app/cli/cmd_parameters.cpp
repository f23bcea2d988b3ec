// softpinch parameters: every setting a scenario file or --set accepts, with its value.
#include <cstdio>
#include <memory>
#include <sstream>

#include "commands.hpp"

namespace softpinch::cli {

Command add_parameters_command(CLI::App& app) {
  auto args = std::make_shared<ScenarioArgs>();
  CLI::App* sub = app.add_subcommand("parameters", "list every setting (table, name, value, unit, meaning)");
  add_scenario_args(sub, *args);
  return {sub, [args] {
            const io::Scenario s = resolve_scenario(*args);
            std::printf("%-12s %-22s %-14s %-14s %s\n", "table", "name", "value", "unit", "meaning");
            for (const auto& st : io::settings()) {
              std::ostringstream v;
              std::visit([&](const auto& x) {
                if constexpr (std::is_same_v<std::decay_t<decltype(x)>, bool>) v << (x ? "true" : "false");
                else v << x;
              }, st.get(s));
              std::printf("%-12.*s %-22.*s %-14s %-14.*s %.*s\n", int(st.table.size()), st.table.data(),
                          int(st.name.size()), st.name.data(), v.str().c_str(), int(st.unit.size()), st.unit.data(),
                          int(st.doc.size()), st.doc.data());
            }
            return 0;
          }};
}

}  // namespace softpinch::cli
