#include "softpinch/studies/study_run.hpp"

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <exception>
#include <fstream>
#include <mutex>
#include <vector>

#include "softpinch/io/csv.hpp"
#include "softpinch/io/input_text.hpp"
#include "softpinch/io/interrupt.hpp"
#include "softpinch/io/output_file.hpp"
#include "softpinch/io/output_folder.hpp"
#include "softpinch/studies/parallel_for.hpp"
#include "softpinch/studies/sensitivity_results.hpp"
#include "softpinch/studies/study_checks.hpp"
#include "softpinch/studies/study_folder.hpp"
#include "softpinch/studies/study_sample.hpp"
#include "softpinch/stopwatch.hpp"

namespace softpinch::studies {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

std::int64_t leading_index(std::string_view line) { return samples_csv_index(line); }

// Marks the samples already in samples.csv, each row checked against the design, and counts
// them by status (the progress line counts the whole study).
std::int64_t read_finished(const StudyDesign& d, const fs::path& samples, const StudyShard& shard,
                           std::vector<std::uint8_t>& done, std::map<std::string, std::int64_t>& by_status) {
  const size_t status_field = 1 + d.input_names().size();
  std::ifstream in(samples);
  std::string line;
  std::getline(in, line);  // header (checked by AppendFile)
  std::int64_t count = 0;
  for (long lineno = 2; std::getline(in, line); ++lineno) {
    const std::int64_t i = check_sample_row(d, line, samples, lineno, kFreshRemedy);
    if (!shard.contains(i))
      throw StudyError(samples.string() + ":" + std::to_string(lineno) + ": sample " + std::to_string(i) +
                       " is not of shard " + shard.text() + "; " + kFreshRemedy);
    if (!done[static_cast<size_t>(i)]) {
      ++count;
      ++by_status[io::split_csv_line(line)[status_field]];
    }
    done[static_cast<size_t>(i)] = 1;
  }
  return count;
}

// Rewrites samples.csv sorted by sample, holding only an index of the rows in memory.
void sort_samples(const fs::path& samples, std::int64_t n) {
  std::ifstream in(samples, std::ios::binary);
  std::string header;
  std::getline(in, header);
  struct Row {
    std::int64_t sample;
    std::streamoff offset;
    std::uint32_t length;
  };
  std::vector<Row> rows;
  rows.reserve(static_cast<size_t>(n));
  std::string line;
  bool sorted = true;
  for (std::streamoff off = in.tellg(); std::getline(in, line); off = in.tellg()) {
    const Row r{leading_index(line), off, static_cast<std::uint32_t>(line.size())};
    if (!rows.empty() && r.sample <= rows.back().sample) sorted = false;
    rows.push_back(r);
  }
  if (sorted) return;
  std::stable_sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) { return a.sample < b.sample; });
  in.clear();
  io::AtomicFile out(samples);
  out << header << "\n";
  std::int64_t last = -1;
  for (const Row& r : rows) {
    if (r.sample == last) continue;  // a row written twice (never expected; kept once)
    last = r.sample;
    line.resize(r.length);
    in.seekg(r.offset);
    in.read(line.data(), r.length);
    if (!in) throw io::OutputError("cannot read back " + samples.string());
    out << line << "\n";
  }
  out.commit();
}

nlohmann::json proportion_json(const Proportion& p) {
  return {{"successes", p.successes},       {"trials", p.trials},         {"fraction", p.fraction},
          {"standard_error", p.standard_error}, {"wilson95_low", p.wilson_low}, {"wilson95_high", p.wilson_high}};
}

}  // namespace

std::vector<std::string> read_samples_header(std::istream& in, const StudyDesign& d) {
  std::string line;
  if (!std::getline(in, line) || line != samples_csv_header(d)) return {};
  return io::split_csv_line(line);
}

int column_index(const std::vector<std::string>& header, std::string_view name) {
  return static_cast<int>(std::find(header.begin(), header.end(), name) - header.begin());
}

nlohmann::json study_statistics(const StudyDesign& d, const fs::path& samples_csv) {
  std::ifstream in(samples_csv);
  const std::vector<std::string> header = read_samples_header(in, d);
  if (header.empty()) throw StudyError(samples_csv.string() + ": not the samples of this design (header differs)");
  const int c_status = column_index(header, "status"), c_failure = column_index(header, "failure"),
            c_verdict = column_index(header, "verdict");
  std::string line;
  const bool stability = d.evaluate.stability;
  const std::int64_t G = d.grid_points();
  std::vector<long> trials(static_cast<size_t>(G)), held(static_cast<size_t>(G)), stable(static_cast<size_t>(G));
  std::map<std::string, std::int64_t> by_status, by_failure, by_verdict;
  std::int64_t rows = 0;
  while (std::getline(in, line)) {
    const std::vector<std::string> f = io::split_csv_line(line);
    if (static_cast<int>(f.size()) != static_cast<int>(header.size()))
      throw StudyError(samples_csv.string() + ": row " + std::to_string(rows + 1) + " has " + std::to_string(f.size()) +
                       " fields, the header " + std::to_string(header.size()));
    const std::int64_t i = leading_index(line);
    const size_t g = static_cast<size_t>(i / d.replicates);
    ++rows;
    ++trials[g];
    ++by_status[f[c_status]];
    if (!f[c_failure].empty()) ++by_failure[f[c_failure]];
    const bool h = f[c_status] == "held";
    held[g] += h;
    if (stability) {
      if (!f[c_verdict].empty()) ++by_verdict[f[c_verdict]];
      stable[g] += h && f[c_verdict] == "stable_on_family";
    }
  }
  long all_trials = 0, all_held = 0, all_stable = 0;
  nlohmann::json per = nlohmann::json::array();
  for (std::int64_t g = 0; g < G; ++g) {
    const size_t k = static_cast<size_t>(g);
    all_trials += trials[k];
    all_held += held[k];
    all_stable += stable[k];
    if (d.axes.empty()) continue;
    nlohmann::json p = {{"grid_point", g}, {"samples", trials[k]}};
    const std::vector<double> v = grid_values(d, g);
    for (size_t a = 0; a < d.axes.size(); ++a) p[d.axes[a].name] = v[a];
    p["held"] = proportion_json(proportion(held[k], trials[k]));
    if (stability) p["held_and_stable"] = proportion_json(proportion(stable[k], trials[k]));
    per.push_back(p);
  }
  nlohmann::json j;
  j["samples"] = rows;
  j["counts_by_status"] = by_status;
  j["counts_by_failure"] = by_failure;
  if (stability) j["counts_by_verdict"] = by_verdict;
  j["basin_stability"] = {{"held", proportion_json(proportion(all_held, all_trials))}};
  if (stability) j["basin_stability"]["held_and_stable"] = proportion_json(proportion(all_stable, all_trials));
  j["basin_stability"]["confidence"] = 0.95;
  j["per_grid_point"] = per;
  return j;
}

StudyShard parse_shard(std::string_view text) {
  auto number = [](std::string_view t, std::int64_t& v) {
    const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
    return !t.empty() && r.ec == std::errc() && r.ptr == t.data() + t.size();
  };
  const size_t slash = text.find('/');
  StudyShard s;
  if (slash == std::string_view::npos || !number(text.substr(0, slash), s.index) ||
      !number(text.substr(slash + 1), s.count) || s.count < 1 || s.count > 1000000 || s.index < 1 ||
      s.index > s.count)
    throw StudyError("--shard " + std::string(text) + ": allowed is I/N with 1 <= I <= N <= 1000000 (shard I of N)");
  return s;
}

std::int64_t samples_csv_index(std::string_view line) {
  std::int64_t v = 0;
  size_t k = 0;
  for (; k < line.size() && k < 19 && line[k] >= '0' && line[k] <= '9'; ++k) v = v * 10 + (line[k] - '0');
  return k > 0 && k < line.size() && line[k] == ',' ? v : -1;
}

// ---- StudyJournal ---------------------------------------------------------------------

namespace {

// Creates samples.csv with its header, or checks the header and drops a row cut short, before
// the finished samples are read back.
const StudyRunOptions& claimed(const StudyDesign& d, const StudyRunOptions& opt) {
  check_study_cost(d, opt.limits);
  claim_study_directory(d, opt);
  io::AppendFile check(opt.dir / "samples.csv", samples_csv_header(d));
  check.close();
  return opt;
}

}  // namespace

StudyJournal::StudyJournal(const StudyDesign& d, const StudyRunOptions& opt)
    : folder_(opt.dir),
      d_(d),
      opt_(claimed(d, opt)),
      shard_(opt.shard),
      status_column_(1 + static_cast<int>(d.input_names().size())),
      done_(static_cast<size_t>(d.sample_count()), 0),
      journal_(opt.dir / "samples.csv", samples_csv_header(d)),
      t0_(Clock::now()),
      last_sync_(t0_),
      last_progress_(t0_) {
  progress_.total = shard_.size(d.sample_count());
  progress_.resumed = read_finished(d, opt.dir / "samples.csv", shard_, done_, progress_.counts);
  progress_.done = progress_.resumed;
}

void StudyJournal::add(std::int64_t sample, std::string_view row, std::string_view status) {
  std::uint8_t& seen = done_[static_cast<size_t>(sample)];
  if (seen) return;
  seen = 1;
  batch_ += row;
  ++batch_rows_;
  ++progress_.done;
  ++progress_.counts[std::string(status)];
  if (batch_rows_ >= opt_.batch_rows || seconds_since(last_sync_) >= opt_.batch_seconds) sync();
}

std::int64_t StudyJournal::add_rows(std::string_view rows) {
  std::int64_t taken = 0;
  const std::int64_t n = d_.sample_count();
  while (!rows.empty()) {
    const size_t end = rows.find('\n');
    if (end == std::string_view::npos) throw StudyError("a row without its end of line");
    const std::string_view line = rows.substr(0, end + 1);
    rows.remove_prefix(end + 1);
    const std::int64_t i = samples_csv_index(line);
    if (i < 0 || i >= n || !shard_.contains(i))
      throw StudyError("not a row of " + shard_.phrase() + ": '" + std::string(line.substr(0, 40)) + "'");
    // The status: the field after the sample and the inputs (numbers, never quoted).
    size_t pos = 0;
    for (int c = 0; c < status_column_ && pos != std::string_view::npos; ++c) {
      pos = line.find(',', pos);
      if (pos != std::string_view::npos) ++pos;
    }
    if (pos == std::string_view::npos) throw StudyError("a row without its status: '" + std::string(line.substr(0, 40)) + "'");
    const size_t stop = line.find(',', pos);
    add(i, line, line.substr(pos, stop == std::string_view::npos ? std::string_view::npos : stop - pos));
    ++taken;
  }
  return taken;
}

void StudyJournal::sync() {
  if (batch_rows_ == 0) return;
  journal_.append(batch_);
  journal_.sync();
  batch_.clear();
  batch_rows_ = 0;
  last_sync_ = Clock::now();
}

void StudyJournal::sync_if_due() {
  if (batch_rows_ > 0 && seconds_since(last_sync_) >= opt_.batch_seconds) sync();
}

void StudyJournal::close() {
  journal_.append(batch_);
  batch_.clear();
  batch_rows_ = 0;
  journal_.close();
}

void StudyJournal::report_progress(bool force) {
  if (!opt_.progress || (!force && seconds_since(last_progress_) < opt_.progress_seconds)) return;
  progress_.elapsed = seconds_since(t0_);
  progress_.rate = static_cast<double>(evaluated()) / std::max(progress_.elapsed, 1e-9);
  opt_.progress(progress_);
  last_progress_ = Clock::now();
}

// ---- Running and finishing -------------------------------------------------------------

int run_threads(const StudyRunOptions& opt) { return opt.threads > 0 ? opt.threads : default_thread_count(); }

StudyRunSummary run_study(const StudyDesign& d, const StudyRunOptions& opt) {
  const auto t0 = Clock::now();
  StudyRunSummary sum;
  sum.threads = run_threads(opt);
  sum.shard = opt.shard;
  StudyJournal journal(d, opt);
  sum.total = journal.total();
  sum.resumed = journal.resumed();

  if (!journal.complete()) {
    std::mutex lock;  // guards the journal
    std::exception_ptr failure;
    std::atomic<bool> stop{false};
    std::vector<SampleWorkspace> workspaces(static_cast<size_t>(sum.threads));
    for (SampleWorkspace& w : workspaces) w.max_steps = opt.limits.max_steps;
    const StudyShard shard = opt.shard;

    parallel_for_dynamic(sum.total, sum.threads, [&](std::int64_t k, int thread) {
      const std::int64_t i = shard.sample(k);
      if (journal.finished(i) || stop.load(std::memory_order_relaxed)) return;
      if (io::interrupted()) {
        stop = true;
        return;
      }
      const SampleResult r = evaluate_sample(d, i, workspaces[static_cast<size_t>(thread)]);
      if (r.interrupted) {
        stop = true;
        return;
      }
      const std::string row = samples_csv_row(d, r);
      const std::lock_guard<std::mutex> g(lock);
      if (failure) return;
      try {
        journal.add(i, row, r.status_text());
        journal.report_progress();
      } catch (...) {
        failure = std::current_exception();
        stop = true;
      }
    });
    if (failure) std::rethrow_exception(failure);
    journal.close();
    sum.evaluated = journal.evaluated();
    journal.report_progress(true);
    if (!journal.complete()) {
      sum.outcome = StudyOutcome::interrupted;
      sum.wall_seconds = seconds_since(t0);
      return sum;
    }
  } else {
    journal.close();
  }
  sum.wall_seconds = seconds_since(t0);
  return finish_study(d, opt, sum);
}

nlohmann::json stage_study_results(const StudyDesign& d, const fs::path& samples, const fs::path& dir,
                                   nlohmann::json run, io::OutputSet& out) {
  nlohmann::json statistics = study_statistics(d, samples);
  nlohmann::json j;
  j["study"] = d.name;
  j["design_hash"] = design_hash(d);
  j["version"] = toolkit_version();
  j["design"] = design_json(d);
  for (auto& [k, v] : run.items()) j[k] = v;
  j["statistics"] = statistics;
  out.add(dir / "study.json") << j.dump(2) << "\n";
  if (d.sensitivity.active()) {  // sensitivity.json and .csv; the caller gets them too
    statistics["sensitivity"] = sensitivity_results(d, samples);
    stage_sensitivity_files(d, statistics["sensitivity"], dir, out);
  }
  if (!d.axes.empty()) {
    io::AtomicFile& basin = out.add(dir / "basin.csv");
    std::string h = "grid_point";
    for (const auto& ax : d.axes) h += "," + ax.name;
    h += ",samples,held_fraction,held_se,held_wilson95_low,held_wilson95_high";
    if (d.evaluate.stability) h += ",stable_fraction,stable_se,stable_wilson95_low,stable_wilson95_high";
    basin << h << "\n";
    for (const auto& p : statistics["per_grid_point"]) {
      std::string row = std::to_string(p["grid_point"].get<std::int64_t>());
      auto put = [&](double v) {
        row += ',';
        row += io::format_number(v);
      };
      for (const auto& ax : d.axes) put(p[ax.name].get<double>());
      row += ',';
      row += std::to_string(p["samples"].get<long>());
      for (const char* key : {"held", "held_and_stable"}) {
        if (!p.contains(key)) continue;
        const auto& q = p[key];
        for (const char* f : {"fraction", "standard_error", "wilson95_low", "wilson95_high"}) put(q[f].get<double>());
      }
      basin << row << "\n";
    }
  }
  return statistics;
}

StudyRunSummary finish_study(const StudyDesign& d, const StudyRunOptions& opt, StudyRunSummary sum,
                             const nlohmann::json& extra) {
  // Complete: sorted samples, statistics, basin table.
  const fs::path samples = opt.dir / "samples.csv";
  sort_samples(samples, sum.total);
  nlohmann::json run;
  run["threads"] = sum.threads;
  if (sum.ranks > 1) run["ranks"] = sum.ranks;
  run["wall_seconds"] = sum.wall_seconds;
  run["samples_evaluated"] = sum.evaluated;
  run["samples_resumed"] = sum.resumed;
  run["samples_per_second"] = sum.evaluated > 0 ? static_cast<double>(sum.evaluated) / sum.wall_seconds : 0.0;
  for (auto& [k, v] : extra.items()) run[k] = v;
  io::OutputSet out;
  if (sum.shard.whole()) {
    sum.statistics = stage_study_results(d, samples, opt.dir, run, out);
  } else {
    // A shard's own study.json: its counts, not basin fractions of a subset (merge them).
    nlohmann::json all = study_statistics(d, samples);
    sum.statistics = {{"samples", all["samples"]},
                      {"counts_by_status", all["counts_by_status"]},
                      {"counts_by_failure", all["counts_by_failure"]}};
    if (all.contains("counts_by_verdict")) sum.statistics["counts_by_verdict"] = all["counts_by_verdict"];
    nlohmann::json j;
    j["study"] = d.name;
    j["design_hash"] = design_hash(d);
    j["version"] = toolkit_version();
    j["shard"] = {{"index", sum.shard.index}, {"count", sum.shard.count}};
    for (auto& [k, v] : run.items()) j[k] = v;
    j["statistics"] = sum.statistics;
    out.add(opt.dir / "study.json") << j.dump(2) << "\n";
  }
  out.commit();
  return sum;
}

}  // namespace softpinch::studies
