// A study's folder (docs/studies.md, "Checks"): what it may hold, and its identity wherever
// it is read or written: claimed for a run (design.json checked or written), checked for a
// dry run as the run would check it, and checked before its maps are drawn or a sample is
// replayed. The row and design checks it uses are study_checks.hpp's.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "softpinch/studies/study_design.hpp"
#include "softpinch/studies/study_run.hpp"

namespace softpinch::studies {

// How a message about a folder that holds other results ends.
inline constexpr const char* kFreshRemedy = "--fresh starts over";

// What a run into opt.dir would find, checked as the run checks it, writing nothing (for
// --dry-run): whether the folder is in use, design.json against the design and the shard,
// every row of samples.csv against the design. With opt.fresh the earlier results would be
// discarded, so only the folder is checked. Throws StudyError and OutputError as the run would.
struct StudyFolderState {
  bool started = false;        // the folder holds this design's (unfinished or finished) run
  std::int64_t finished = 0;   // of its samples, found in samples.csv
  std::int64_t total = 0;      // the shard's samples
};
StudyFolderState check_study_directory(const StudyDesign& d, const StudyRunOptions& opt);

// Checks DIR/design.json against the design and opt.shard, or writes it for a new study (the
// design, its hash, the version, the shard, the study file's path and opt.sets); opt.fresh
// first removes every file of an earlier run (remove_study_files). Throws StudyError and
// OutputError.
void claim_study_directory(const StudyDesign& d, const StudyRunOptions& opt);

// DIR's design.json against D (check_design_record), and every finished row of its
// samples.csv (check_sample_row), for what reads a study's folder without running it (its
// maps, --plot-only, --sample I). REQUIRED: a folder without design.json is refused (the
// maps need a run); otherwise it is fine (a replay into a new folder). Throws StudyError.
void check_study_folder(const StudyDesign& d, const std::filesystem::path& dir, bool required);

// The files a study writes into its folder (the run's, the maps' and their scripts).
const std::vector<std::string>& study_folder_files();

// Removes every file of study_folder_files() from DIR, their .partial leftovers, and the
// replays' sample_I folders. Throws OutputError.
void remove_study_files(const std::filesystem::path& dir);

}  // namespace softpinch::studies
