// The checks that hold a study together, each in one place (docs/studies.md, "Checks"):
// - the design as a whole, before its first sample: it varies something, its map's metric
//   is a column this design writes, its scatter names two of its inputs, a tie moves
//   settings of one unit, and no [set] or --set override is silently replaced by an axis,
//   an input or a tie;
// - a folder's identity, wherever a folder is read (resume, --plot-only, --sample, merge):
//   design.json records exactly this design, and every row of samples.csv holds the inputs
//   the design gives its index and fields of its columns' kinds;
// - the files a study folder may hold, so that --fresh leaves none of an earlier run.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "softpinch/studies/study_design.hpp"

namespace softpinch::studies {

// The design-wide checks of load_study. WHERE prefixes each message ("spin_map.toml: ");
// COMMAND_SETS are the --set overrides (the last of d.base.overrides; the others came from
// the file's [set]). Throws StudyError.
void check_study_design(const StudyDesign& d, const std::vector<std::string>& command_sets, const std::string& where);

// A folder's design.json (FILE, which exists), parsed: a folder, a FIFO or a device there is
// refused as no design.json, text that is not JSON as unreadable. Throws StudyError naming
// FILE; REMEDY ends the message.
nlohmann::json read_design_record(const std::filesystem::path& file, const std::string& remedy);

// DIR/design.json (RECORDED) against the design D: the same hash, and the same recorded
// design (a hand edit that kept the hash is refused too). Throws StudyError naming the file
// and the first key that differs; REMEDY ends the message ("--fresh starts over").
void check_design_record(const nlohmann::json& recorded, const StudyDesign& d, const std::filesystem::path& file,
                         const std::string& remedy);

// A study's cost, bounded before it starts (docs/studies.md, "Limits"): at most max_samples
// samples (study --max-samples), and at most max_steps integration steps in one sample's
// run and in its settling run (study --max-steps; the estimate of io/run_limits.hpp at the
// design's longest t_end and smallest step).
struct StudyLimits {
  double max_samples = 1e6;
  double max_steps = 1e8;
};
// Throws StudyError with the estimate, the settings that make it and the flag that raises
// the limit.
void check_study_cost(const StudyDesign& d, const StudyLimits& limits);

// A folder's samples.csv (FILE) may be read: absent, or a regular file (a FIFO would block
// the open). Throws StudyError naming FILE; REMEDY ends the message.
void check_samples_file(const std::filesystem::path& file, const std::string& remedy);

// A samples.csv row against the design: its index is one of the design's samples, it has the
// header's fields, its inputs are exactly those the design gives that index (as the run
// writes them), and every other field is of its column's kind (sample_field_refusal: a
// status of the closed set, a number that reads as a finite number or empty). Throws
// StudyError naming FILE:LINENO and the column; returns the index.
std::int64_t check_sample_row(const StudyDesign& d, std::string_view row, const std::filesystem::path& file,
                              long lineno, const std::string& remedy);

}  // namespace softpinch::studies
