// `softpinch study` as a library call (docs/studies.md): the options checked together, then
// one of four actions on the study's folder: a dry run's plan, the replay of one sample, the
// maps redrawn from finished results, or the run itself (parallel and resumable, across MPI
// ranks when the caller's runner is the MPI one). The command line and Python share it.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "softpinch/app/study_maps.hpp"
#include "softpinch/app/study_replay.hpp"
#include "softpinch/studies/study_checks.hpp"
#include "softpinch/studies/study_design.hpp"
#include "softpinch/studies/study_folder.hpp"
#include "softpinch/studies/study_run.hpp"

namespace softpinch::app {

// The options as given; a text is "" when the option was not given (checked by
// check_study_options, whose messages name the command line's flags).
struct StudyRequest {
  std::string study;               // a shipped study or a .toml path
  std::vector<std::string> sets;   // --set NAME=VALUE
  std::string out;                 // "": out/NAME
  std::string threads, sample, master_threads, max_samples, max_steps;
  std::string shard;               // --shard I/N
  bool shard_given = false;
  bool fresh = false, dry_run = false, plot_only = false, view = false;
  bool plot = true;                // draw the maps (and the replay's picture)
  bool quiet = false;              // no progress on stderr
  // Called with each of the design's warnings once it is read, before anything runs.
  std::function<void(const std::string&)> warning{};
  // The run's progress to a caller of its own (Python's progress=callable) instead of the
  // stderr line: about every 0.5 s from one thread at a time, and once at the end.
  std::function<void(const studies::StudyProgress&)> progress{};
};

// The options, checked together: a combination in which one would be accepted and ignored
// is refused, naming both.
struct StudyChoice {
  int threads = 0, master_threads = -1;
  long long sample = -1;
  studies::StudyShard shard;
  studies::StudyLimits limits;
};
StudyChoice check_study_options(const StudyRequest& req);  // throws StudyError, ScenarioError

enum class StudyAction {
  skipped,  // an MPI rank other than 0 asked for a dry run, a replay or a redraw: rank 0 does it
  dry_run,  // plan says what the run would do
  replay,   // replay holds sample I's run
  redraw,   // maps from the folder's finished results
  run,      // summary holds the run; maps where it finished a whole study and plot is on
};

struct StudyReport {
  StudyAction action = StudyAction::skipped;
  studies::StudyDesign design;
  std::filesystem::path dir;
  StudyChoice choice;
  std::string plan;
  std::optional<SampleReplay> replay;
  studies::StudyRunSummary summary;
  std::optional<StudyMaps> maps;
};

// Runs a study's options (run_study, or the MPI runner under mpirun).
using StudyRunner = std::function<studies::StudyRunSummary(const studies::StudyDesign&, const studies::StudyRunOptions&)>;

// Checks every option and the design before anything is written, then acts. Progress goes to
// stderr through io::Progress unless quiet. A failed or interrupted run returns with its
// summary's outcome (its finished samples are kept); refusals throw StudyError, ScenarioError
// or OutputError, and a replay throws what simulate does.
StudyReport study(const StudyRequest& req, const StudyRunner& runner = {});

}  // namespace softpinch::app
