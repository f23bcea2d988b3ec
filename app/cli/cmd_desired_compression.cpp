// softpinch desired-compression: F and Δx_di of Eq. 35 (MODEL.md §11).
#include <cstdio>
#include <memory>

#include "commands.hpp"
#include "softpinch/desired_compression.hpp"

namespace softpinch::cli {

Command add_desired_compression_command(CLI::App& app) {
  auto args = std::make_shared<ScenarioArgs>();
  CLI::App* sub = app.add_subcommand("desired-compression", "print F, dx_d1 and dx_d2 of Eq. 35 (MODEL.md section 11)");
  add_scenario_args(sub, *args);
  return {sub, [args] {
            const io::Scenario s = resolve_scenario(*args);
            const DesiredCompression d = desired_compression(s.params);
            std::printf("F     = %.10g N\ndx_d1 = %.10g m\ndx_d2 = %.10g m\n", d.F, d.dx1, d.dx2);
            return 0;
          }};
}

}  // namespace softpinch::cli
