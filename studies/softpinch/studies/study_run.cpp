#include "softpinch/studies/study_run.hpp"

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <exception>
#include <fstream>
#include <mutex>
#include <vector>

#include "softpinch/studies/interrupt.hpp"
#include "softpinch/studies/output_file.hpp"
#include "softpinch/studies/parallel_for.hpp"
#include "softpinch/studies/study_sample.hpp"

namespace softpinch::studies {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// The sample index at the start of a samples.csv line, or −1.
std::int64_t leading_index(std::string_view line) {
  std::int64_t v = 0;
  size_t k = 0;
  for (; k < line.size() && line[k] >= '0' && line[k] <= '9'; ++k) v = v * 10 + (line[k] - '0');
  return k > 0 && k < line.size() && line[k] == ',' ? v : -1;
}

// Checks DIR/design.json against the design, or writes it for a new study.
void claim_directory(const StudyDesign& d, const fs::path& dir, bool fresh) {
  const fs::path design = dir / "design.json", samples = dir / "samples.csv";
  const std::string hash = design_hash(d);
  if (fresh) {
    for (const char* name : {"samples.csv", "study.json", "basin.csv", "design.json"}) {
      std::error_code ec;
      fs::remove(dir / name, ec);
      if (ec) throw OutputError("cannot remove " + (dir / name).string() + ": " + ec.message());
    }
  }
  if (fs::exists(design)) {
    std::ifstream in(design);
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(in);
    } catch (const nlohmann::json::exception&) {
      throw StudyError(design.string() + " is not readable JSON; --fresh starts the study over");
    }
    const std::string other = j.value("design_hash", std::string());
    if (other != hash)
      throw StudyError(dir.string() + " holds results of another design (study '" + j.value("study", std::string("?")) +
                       "', design " + other + "; this one is " + hash +
                       "): use another --out, or --fresh to discard them");
    return;
  }
  if (fs::exists(samples))
    throw StudyError(samples.string() + " exists without design.json, so its design is unknown: use another --out, "
                     "or --fresh to discard it");
  nlohmann::json j = design_json(d);
  j["design_hash"] = hash;
  j["version"] = toolkit_version();
  write_file_atomically(design, j.dump(2) + "\n");
}

// Marks the samples already in samples.csv.
std::int64_t read_finished(const fs::path& samples, std::int64_t n, std::vector<std::uint8_t>& done) {
  std::ifstream in(samples);
  std::string line;
  std::getline(in, line);  // header (checked by AppendFile)
  std::int64_t count = 0;
  for (long lineno = 2; std::getline(in, line); ++lineno) {
    const std::int64_t i = leading_index(line);
    if (i < 0 || i >= n)
      throw StudyError(samples.string() + ":" + std::to_string(lineno) + ": not a row of this design (sample " +
                       (i < 0 ? std::string("?") : std::to_string(i)) + " of 0.." + std::to_string(n - 1) +
                       "); --fresh starts over");
    if (!done[static_cast<size_t>(i)]) ++count;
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
  AtomicFile out(samples);
  out << header << "\n";
  std::int64_t last = -1;
  for (const Row& r : rows) {
    if (r.sample == last) continue;  // a row written twice (never expected; kept once)
    last = r.sample;
    line.resize(r.length);
    in.seekg(r.offset);
    in.read(line.data(), r.length);
    if (!in) throw OutputError("cannot read back " + samples.string());
    out << line << "\n";
  }
  out.commit();
}

nlohmann::json proportion_json(const Proportion& p) {
  return {{"successes", p.successes},       {"trials", p.trials},         {"fraction", p.fraction},
          {"standard_error", p.standard_error}, {"wilson95_low", p.wilson_low}, {"wilson95_high", p.wilson_high}};
}

}  // namespace

std::vector<std::string> split_csv_line(std::string_view line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (size_t k = 0; k < line.size(); ++k) {
    const char c = line[k];
    if (quoted) {
      if (c == '"' && k + 1 < line.size() && line[k + 1] == '"') {
        out.back() += '"';
        ++k;
      } else if (c == '"') {
        quoted = false;
      } else {
        out.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.emplace_back();
    } else {
      out.back() += c;
    }
  }
  return out;
}

nlohmann::json study_statistics(const StudyDesign& d, const fs::path& samples_csv) {
  std::ifstream in(samples_csv);
  std::string line;
  if (!std::getline(in, line) || line != samples_csv_header(d))
    throw StudyError(samples_csv.string() + ": not the samples of this design (header differs)");
  const std::vector<std::string> header = split_csv_line(line);
  auto column = [&](const std::string& name) {
    return static_cast<int>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const int c_status = column("status"), c_failure = column("failure"), c_verdict = column("verdict");
  const bool stability = d.evaluate.stability;
  const std::int64_t G = d.grid_points();
  std::vector<long> trials(static_cast<size_t>(G)), held(static_cast<size_t>(G)), stable(static_cast<size_t>(G));
  std::map<std::string, std::int64_t> by_status, by_failure, by_verdict;
  std::int64_t rows = 0;
  while (std::getline(in, line)) {
    const std::vector<std::string> f = split_csv_line(line);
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

StudyRunSummary run_study(const StudyDesign& d, const StudyRunOptions& opt) {
  const auto t0 = Clock::now();
  StudyRunSummary sum;
  sum.total = d.sample_count();
  sum.threads = opt.threads > 0 ? opt.threads : default_thread_count();
  ensure_writable_directory(opt.dir);
  claim_directory(d, opt.dir, opt.fresh);

  const fs::path samples = opt.dir / "samples.csv";
  std::vector<std::uint8_t> done(static_cast<size_t>(sum.total), 0);
  {
    AppendFile check(samples, samples_csv_header(d));  // creates it, or checks its header and drops a cut row
    check.close();
  }
  sum.resumed = read_finished(samples, sum.total, done);

  if (sum.resumed < sum.total) {
    AppendFile journal(samples, samples_csv_header(d));
    std::mutex lock;  // guards everything below it
    std::string batch;
    int batch_rows = 0;
    auto last_sync = Clock::now(), last_progress = Clock::now();
    StudyProgress progress;
    progress.total = sum.total;
    progress.resumed = sum.resumed;
    progress.done = sum.resumed;
    std::exception_ptr failure;
    std::atomic<bool> stop{false};
    std::vector<SampleWorkspace> workspaces(static_cast<size_t>(sum.threads));

    parallel_for_dynamic(sum.total, sum.threads, [&](std::int64_t i, int thread) {
      if (done[static_cast<size_t>(i)] || stop.load(std::memory_order_relaxed)) return;
      if (interrupted()) {
        stop = true;
        return;
      }
      const SampleResult r = evaluate_sample(d, i, workspaces[static_cast<size_t>(thread)]);
      const std::string row = samples_csv_row(d, r);
      const std::lock_guard<std::mutex> g(lock);
      if (failure) return;
      try {
        batch += row;
        ++batch_rows;
        ++progress.done;
        ++progress.counts[std::string(r.status_text())];
        if (batch_rows >= opt.batch_rows || seconds_since(last_sync) >= opt.batch_seconds) {
          journal.append(batch);
          journal.sync();
          batch.clear();
          batch_rows = 0;
          last_sync = Clock::now();
        }
        if (opt.progress && seconds_since(last_progress) >= opt.progress_seconds) {
          progress.elapsed = seconds_since(t0);
          progress.rate = static_cast<double>(progress.done - progress.resumed) / std::max(progress.elapsed, 1e-9);
          opt.progress(progress);
          last_progress = Clock::now();
        }
      } catch (...) {
        failure = std::current_exception();
        stop = true;
      }
    });
    if (failure) std::rethrow_exception(failure);
    journal.append(batch);
    journal.close();
    sum.evaluated = progress.done - sum.resumed;
    if (opt.progress) {
      progress.elapsed = seconds_since(t0);
      progress.rate = static_cast<double>(sum.evaluated) / std::max(progress.elapsed, 1e-9);
      opt.progress(progress);
    }
    if (sum.resumed + sum.evaluated < sum.total) {
      sum.outcome = StudyOutcome::interrupted;
      sum.wall_seconds = seconds_since(t0);
      return sum;
    }
  }

  // Complete: sorted samples, statistics, basin table.
  sort_samples(samples, sum.total);
  sum.wall_seconds = seconds_since(t0);
  sum.statistics = study_statistics(d, samples);
  nlohmann::json j;
  j["study"] = d.name;
  j["design_hash"] = design_hash(d);
  j["version"] = toolkit_version();
  j["design"] = design_json(d);
  j["threads"] = sum.threads;
  j["wall_seconds"] = sum.wall_seconds;
  j["samples_evaluated"] = sum.evaluated;
  j["samples_resumed"] = sum.resumed;
  j["samples_per_second"] = sum.evaluated > 0 ? static_cast<double>(sum.evaluated) / sum.wall_seconds : 0.0;
  j["statistics"] = sum.statistics;
  OutputSet out;
  out.add(opt.dir / "study.json") << j.dump(2) << "\n";
  if (!d.axes.empty()) {
    AtomicFile& basin = out.add(opt.dir / "basin.csv");
    std::string h = "grid_point";
    for (const auto& ax : d.axes) h += "," + ax.name;
    h += ",samples,held_fraction,held_se,held_wilson95_low,held_wilson95_high";
    if (d.evaluate.stability) h += ",stable_fraction,stable_se,stable_wilson95_low,stable_wilson95_high";
    basin << h << "\n";
    for (const auto& p : sum.statistics["per_grid_point"]) {
      std::string row = std::to_string(p["grid_point"].get<std::int64_t>());
      auto put = [&](double v) {
        char buf[32];
        const auto res = std::to_chars(buf, buf + sizeof buf, v);
        row += ',';
        row.append(buf, res.ptr);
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
  out.commit();
  return sum;
}

}  // namespace softpinch::studies
