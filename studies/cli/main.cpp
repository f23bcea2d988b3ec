// softpinch: simulate and analyse 3-D pinching by two soft-tipped fingers.
#include <exception>
#include <iostream>

#include "commands.hpp"
#include "softpinch/parameters.hpp"
#include "softpinch/pose.hpp"

int main(int argc, char** argv) {
  using namespace softpinch;
  CLI::App app{"softpinch: stability analysis and parameter study of 3-D pinching by two robot fingers "
               "with soft hemispherical tips (model: docs/model-notes.md)"};
  app.require_subcommand(1);
  const std::vector<cli::Command> commands = {cli::add_simulate_command(app), cli::add_desired_compression_command(app),
                                              cli::add_parameters_command(app),
                                              cli::add_stability_command(app), cli::add_equilibrium_command(app)};
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    for (const auto& c : commands)
      if (c.app->parsed()) return c.run();
  } catch (const studies::ScenarioError& e) {
    std::cerr << "softpinch: error: " << e.what() << "\n";
  } catch (const InvalidValue& e) {
    std::cerr << "softpinch: error: " << e.what() << "\n";
  } catch (const PoseError& e) {
    std::cerr << "softpinch: error: " << e.what() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "softpinch: error: " << e.what() << "\n";
  }
  return 2;
}
