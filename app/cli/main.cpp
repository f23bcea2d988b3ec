// softpinch: simulate and analyse 3-D pinching by two soft-tipped fingers.
#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <string>

#include "commands.hpp"
#include "softpinch/parameters.hpp"
#include "softpinch/pose.hpp"
#include "softpinch/io/exit_codes.hpp"
#include "softpinch/io/input_text.hpp"
#include "softpinch/io/interrupt.hpp"
#include "softpinch/io/output_file.hpp"
#include "softpinch/studies/study_mpi.hpp"

namespace {

// One scheme for every command (README, "Exit codes").
constexpr const char* kExitCodeHelp =
    "Exit codes: 0 done; 1 an analysis did not converge (its outputs say so); 2 bad input or an I/O failure "
    "(one line names it; nothing written); 3 integration failed (the run's own checks failed; the outputs say "
    "where); 130 interrupted by SIGINT, SIGTERM or SIGHUP (earlier outputs kept).";

int bad_input(const std::string& what) {
  // Under mpirun every rank reads the same input and meets the same error: rank 0 says it.
  static const bool other_rank = softpinch::studies::mpi_launch_from_environment().rank > 0;
  if (!other_rank) std::fprintf(stderr, "softpinch: error: %s\n", what.c_str());
  return softpinch::io::kExitBadInput;
}

// The first option of APP's parsed command (or its parsed subcommand) given an empty value
// (`--out ""`, `--shard ""`): taken as not given, it would be accepted and ignored.
std::string empty_option(const CLI::App* app, std::string command) {
  command += (command.empty() ? "" : " ") + app->get_name();
  for (const CLI::Option* o : app->get_options()) {
    if (o->count() == 0 || o->get_type_size() == 0) continue;  // not given, or a flag
    for (const std::string& r : o->results())
      if (r.empty()) {
        const std::string type = o->get_type_name();
        return o->get_name() + " '': allowed is " + (type.empty() || type == "TEXT" ? "a value" : type) +
               ", not an empty text (" + command + " --help)";
      }
  }
  for (const CLI::App* sub : app->get_subcommands()) {
    const std::string m = empty_option(sub, command);
    if (!m.empty()) return m;
  }
  return "";
}

// The message of a std::filesystem error: its reason and its paths, each shortened.
std::string filesystem_message(const std::filesystem::filesystem_error& e) {
  std::string m = e.code().message();
  for (const auto* p : {&e.path1(), &e.path2()})
    if (!p->empty()) m += (m.empty() ? "" : ": ") + softpinch::io::shown(p->string(), 120);
  return "cannot use a file or folder: " + m;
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
                                              cli::add_continuation_command(app), cli::add_track_command(app),
                                              cli::add_orbit_command(app)};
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
  for (const auto& c : commands)
    if (c.app->parsed())
      if (const std::string m = empty_option(c.app, "softpinch"); !m.empty()) return bad_input(m);
  // SIGINT, SIGTERM and SIGHUP ask every computation to stop (stop_request.hpp): the command ends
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
  } catch (const std::filesystem::filesystem_error& e) {
    return bad_input(filesystem_message(e));
  } catch (const std::exception& e) {
    return bad_input(e.what());
  }
  return io::kExitBadInput;
}
