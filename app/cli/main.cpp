// softpinch: simulate and analyse 3-D pinching by two soft-tipped fingers.
#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "commands.hpp"
#include "softpinch/parameters.hpp"
#include "softpinch/pose.hpp"
#include "softpinch/io/exit_codes.hpp"
#include "softpinch/io/input_text.hpp"
#include "softpinch/io/interrupt.hpp"
#include "softpinch/io/output_file.hpp"

namespace {

// One scheme for every command (README, "Exit codes").
constexpr const char* kExitCodeHelp =
    "Exit codes: 0 done; 1 an analysis did not converge (its outputs say so); 2 bad input or an I/O failure "
    "(one line names it; nothing written); 3 integration failed (the run's own checks failed; the outputs say "
    "where); 130 interrupted by SIGINT or SIGTERM (earlier outputs kept).";

int bad_input(const std::string& what) {
  std::fprintf(stderr, "softpinch: error: %s\n", what.c_str());
  return softpinch::io::kExitBadInput;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace softpinch;
  CLI::App app{"softpinch: stability analysis and parameter study of 3-D pinching by two robot fingers "
               "with soft hemispherical tips (model: docs/model-notes.md)"};
  app.require_subcommand(1);
  app.footer(kExitCodeHelp);
  const std::vector<cli::Command> commands = {cli::add_simulate_command(app), cli::add_desired_compression_command(app),
                                              cli::add_parameters_command(app),
                                              cli::add_stability_command(app), cli::add_equilibrium_command(app),
                                              cli::add_study_command(app), cli::add_view_command(app),
                                              cli::add_continuation_command(app)};
  std::vector<std::string> names;
  std::string name_list;
  for (const auto& c : commands) {
    c.app->footer(kExitCodeHelp);
    names.push_back(c.app->get_name());
    name_list += (name_list.empty() ? "" : ", ") + c.app->get_name();
  }

  // A mistyped command, before CLI11 takes it for a stray argument.
  const std::string first = argc > 1 ? argv[1] : "";
  const bool known = std::find(names.begin(), names.end(), first) != names.end();
  if (argc == 1) return bad_input("a command is required: " + name_list + " (softpinch --help)");
  if (!first.empty() && first[0] != '-' && !known) {
    const std::string guess = io::closest(first, names);
    return bad_input("unknown command '" + io::shown(first) + "'" +
                     (guess.empty() ? "" : "; did you mean '" + guess + "'?") + " (commands: " + name_list + ")");
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help
    // CLI11's message, on one line, and the exit code of every other bad input.
    return bad_input(io::shown(e.what(), 300) + " (softpinch " + (known ? first + " " : "") + "--help)");
  }
  // SIGINT and SIGTERM ask every computation to stop (stop_request.hpp): the command ends
  // within a second with 130, keeping earlier outputs.
  io::install_interrupt_handlers();
  try {
    for (const auto& c : commands) {
      if (!c.app->parsed()) continue;
      const int code = c.run();
      // The report on stdout is an output too: a full disk or a closed pipe under it is an
      // I/O failure, not "done".
      if (std::fflush(stdout) != 0 || std::ferror(stdout))
        return bad_input(std::string("cannot write the standard output: ") + std::strerror(errno));
      return code;
    }
  } catch (const io::Interrupted&) {
    std::fprintf(stderr, "%s\n", io::kInterruptedMessage);
    return io::kExitInterrupted;
  } catch (const io::OutputError& e) {
    return bad_input(e.what());
  } catch (const io::ScenarioError& e) {
    return bad_input(e.what());
  } catch (const InvalidValue& e) {
    return bad_input(e.what());
  } catch (const PoseError& e) {
    return bad_input(e.what());
  } catch (const std::exception& e) {
    return bad_input(e.what());
  }
  return io::kExitBadInput;
}
