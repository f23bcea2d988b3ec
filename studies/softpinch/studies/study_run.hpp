// Running a study into a folder, resumably (docs/studies.md).
//
// DIR/design.json  the resolved design and its hash, written before the first sample.
// DIR/samples.csv  one row per finished sample, appended in batches and synced to disk as
//                  samples finish (in completion order); sorted by sample once all are done.
// DIR/study.json   counts, rates and basin-stability fractions, when all are done.
// DIR/basin.csv    the fractions per grid point.
//
// Running again on the same DIR continues: finished samples are read back from samples.csv
// and skipped, a last row cut short by a kill is dropped, and a DIR holding another design
// is refused (fresh = true starts over). SIGINT/SIGTERM (interrupt.hpp) stop the loop
// between samples; what finished is synced and the run reports `interrupted`.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "softpinch/studies/statistics.hpp"
#include "softpinch/studies/study_design.hpp"

namespace softpinch::studies {

struct StudyProgress {
  std::int64_t done = 0;     // finished samples, including those found from an earlier run
  std::int64_t total = 0;
  std::int64_t resumed = 0;  // found finished when the run started
  double elapsed = 0;        // seconds since this run started
  double rate = 0;           // samples per second in this run
  std::map<std::string, std::int64_t> counts;  // this run's samples by status
};

struct StudyRunOptions {
  std::filesystem::path dir;
  int threads = 0;                 // 0: every core
  bool fresh = false;              // discard DIR's earlier results of this study
  int batch_rows = 256;            // rows per synced batch at most ...
  double batch_seconds = 1.0;      // ... and seconds between syncs at most
  // Called between samples from one thread at a time, about every progress_seconds.
  std::function<void(const StudyProgress&)> progress;
  double progress_seconds = 0.5;
};

enum class StudyOutcome { completed, interrupted };

struct StudyRunSummary {
  StudyOutcome outcome = StudyOutcome::completed;
  std::int64_t total = 0, resumed = 0, evaluated = 0;
  int threads = 1;
  double wall_seconds = 0;
  nlohmann::json statistics;       // study.json's statistics (completed runs)
};

// Throws StudyError (DIR holds another design or a damaged samples.csv) and OutputError.
StudyRunSummary run_study(const StudyDesign& d, const StudyRunOptions& opt);

// Counts and basin fractions from a complete samples.csv: overall and per grid point, with
// standard errors and 95 % Wilson intervals. Throws StudyError.
nlohmann::json study_statistics(const StudyDesign& d, const std::filesystem::path& samples_csv);

// The fields of one samples.csv line (quoted fields unquoted).
std::vector<std::string> split_csv_line(std::string_view line);

}  // namespace softpinch::studies
