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
//
// A shard I/N (StudyShard) runs only the samples i with i mod N = I - 1; its DIR's
// design.json names the shard, and merge_study_shards (study_merge.hpp) joins N finished
// shards into one result. Across MPI ranks, run_study_mpi (study_mpi.hpp) runs the same
// journal, resume and finish steps (StudyJournal, finish_study) on rank 0.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <istream>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "softpinch/io/output_file.hpp"
#include "softpinch/io/output_folder.hpp"
#include "softpinch/studies/statistics.hpp"
#include "softpinch/studies/study_checks.hpp"
#include "softpinch/studies/study_design.hpp"

namespace softpinch::studies {

struct StudyProgress {
  std::int64_t done = 0;     // finished samples, including those found from an earlier run
  std::int64_t total = 0;
  std::int64_t resumed = 0;  // found finished when the run started
  double elapsed = 0;        // seconds since this run started
  double rate = 0;           // samples per second in this run
  std::map<std::string, std::int64_t> counts;  // the finished samples by status, those found included
};

// Shard I of N (1 <= I <= N): the samples i with i mod N = I - 1, in increasing order;
// local index k names the shard's k-th sample, k * N + I - 1. 1/1 is the whole study.
struct StudyShard {
  std::int64_t index = 1, count = 1;
  bool whole() const { return count == 1; }
  bool contains(std::int64_t i) const { return i % count == index - 1; }
  std::int64_t sample(std::int64_t k) const { return k * count + index - 1; }
  std::int64_t size(std::int64_t samples) const { return samples >= index ? (samples - index) / count + 1 : 0; }
  std::string text() const { return std::to_string(index) + "/" + std::to_string(count); }
  std::string phrase() const { return whole() ? std::string("the whole study") : "shard " + text(); }  // in messages
  bool operator==(const StudyShard&) const = default;
};
// "I/N" with 1 <= I <= N <= 1e6. Throws StudyError naming the text.
StudyShard parse_shard(std::string_view text);

struct StudyRunOptions {
  std::filesystem::path dir;
  int threads = 0;                 // 0: every core
  int master_threads = -1;         // MPI rank 0's evaluating threads: -1 as threads, 0 none
  bool fresh = false;              // discard DIR's earlier results of this study
  int batch_rows = 256;            // rows per synced batch at most ...
  double batch_seconds = 1.0;      // ... and seconds between syncs at most
  // Called between samples from one thread at a time, about every progress_seconds.
  std::function<void(const StudyProgress&)> progress{};
  double progress_seconds = 0.5;
  StudyShard shard{};              // the samples this run owns (default: all)
  // The --set overrides the design was loaded with, recorded with the study file's path in
  // design.json so that `softpinch study merge` can load the same design again.
  std::vector<std::string> sets{};
  StudyLimits limits{};            // the cost refused before the first sample (study_checks.hpp)
};

// The threads a run uses: opt.threads, or every core.
int run_threads(const StudyRunOptions& opt);

// failed: an MPI rank failed (StudyRunSummary::message says which and why); what finished
// is kept and running again continues.
enum class StudyOutcome { completed, interrupted, failed };

struct StudyRunSummary {
  StudyOutcome outcome = StudyOutcome::completed;
  std::int64_t total = 0, resumed = 0, evaluated = 0;  // total: the samples of this run's shard
  int threads = 1;                 // per rank
  int ranks = 1;                   // MPI ranks (run_study_mpi)
  bool worker = false;             // an MPI rank other than 0: it wrote nothing and has no results
  // MPI rank 0 interrupted while another rank did not answer (killed) or a sample was still
  // running: the caller reports and ends the process at once (_exit), leaving them behind.
  bool abandoned = false;
  StudyShard shard;
  double wall_seconds = 0;
  std::string message;             // why a run failed
  nlohmann::json statistics;       // study.json's statistics (completed runs)
  nlohmann::json parallel;         // MPI runs: ranks, threads, blocks, messages, the master's cost
};

// Throws StudyError (DIR holds another design or a damaged samples.csv) and OutputError.
StudyRunSummary run_study(const StudyDesign& d, const StudyRunOptions& opt);

// The folder of a study being run, as run_study and run_study_mpi share it. The constructor
// claims DIR (checks design.json against the design and the shard, or writes it; --fresh
// first removes the earlier results), reads the finished samples back from samples.csv
// (dropping a row cut short by a kill) and opens it for appending. add() appends rows of
// finished samples and syncs them to disk in batches (opt.batch_rows rows or
// opt.batch_seconds, whichever comes first). One thread at a time. Throws StudyError and
// OutputError.
class StudyJournal {
 public:
  StudyJournal(const StudyDesign& d, const StudyRunOptions& opt);
  StudyJournal(const StudyJournal&) = delete;
  StudyJournal& operator=(const StudyJournal&) = delete;

  const StudyShard& shard() const { return shard_; }
  std::int64_t total() const { return progress_.total; }     // the shard's samples
  std::int64_t resumed() const { return progress_.resumed; }  // found finished at the start
  std::int64_t done() const { return progress_.done; }
  std::int64_t evaluated() const { return progress_.done - progress_.resumed; }
  bool finished(std::int64_t sample) const { return done_[static_cast<size_t>(sample)] != 0; }
  bool complete() const { return progress_.done == progress_.total; }

  // One finished sample's row (a samples.csv line with its newline) and status.
  void add(std::int64_t sample, std::string_view row, std::string_view status);
  // Rows of finished samples as samples_csv_row wrote them, one after another (an MPI
  // worker's message). Each must be a sample of the shard; a sample already finished is
  // skipped. Returns the rows taken; throws StudyError for a line that is no such row.
  std::int64_t add_rows(std::string_view rows);
  void sync();              // writes and syncs what was added
  void sync_if_due();       // ... when opt.batch_seconds have passed since the last sync
  void close();             // sync(), then closes samples.csv
  // opt.progress, at most every opt.progress_seconds (always when forced).
  void report_progress(bool force = false);

 private:
  io::OutputFolder folder_;  // claimed first: one writer per folder
  const StudyDesign& d_;
  const StudyRunOptions& opt_;
  StudyShard shard_;
  int status_column_ = 0;
  std::vector<std::uint8_t> done_;  // by sample
  io::AppendFile journal_;
  std::string batch_;
  int batch_rows_ = 0;
  std::chrono::steady_clock::time_point t0_, last_sync_, last_progress_;
  StudyProgress progress_;
};

// The end of a complete run (all of the shard's samples in samples.csv): sorts samples.csv,
// then writes study.json (with SUM's counts and times, and EXTRA's fields) and, for a whole
// study, basin.csv. Returns SUM with its statistics. Throws StudyError and OutputError.
StudyRunSummary finish_study(const StudyDesign& d, const StudyRunOptions& opt, StudyRunSummary sum,
                             const nlohmann::json& extra = nlohmann::json::object());

// study.json (RUN's fields, then the design, its hash and the statistics) and basin.csv of
// a whole study's complete, sorted SAMPLES, staged into OUT as DIR/study.json and
// DIR/basin.csv; a [sensitivity] design's sensitivity.json and .csv too. Returns the
// statistics (with a sensitivity design's results under "sensitivity", which study.json
// leaves to sensitivity.json). Throws StudyError and OutputError.
nlohmann::json stage_study_results(const StudyDesign& d, const std::filesystem::path& samples,
                                   const std::filesystem::path& dir, nlohmann::json run, io::OutputSet& out);

// The sample index at the start of a samples.csv line, or -1.
std::int64_t samples_csv_index(std::string_view line);

// Counts and basin fractions from a complete samples.csv: overall and per grid point, with
// standard errors and 95 % Wilson intervals. Throws StudyError.
nlohmann::json study_statistics(const StudyDesign& d, const std::filesystem::path& samples_csv);

// The columns of a samples.csv whose first line IN reads: empty when that line is missing or
// is not the design's header (samples_csv_header).
std::vector<std::string> read_samples_header(std::istream& in, const StudyDesign& d);
// The index of NAME among HEADER's columns; HEADER's size when it has none of that name.
int column_index(const std::vector<std::string>& header, std::string_view name);

}  // namespace softpinch::studies
