#include "softpinch/studies/study_merge.hpp"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <map>
#include <memory>

#include "softpinch/io/output_file.hpp"
#include "softpinch/io/output_folder.hpp"
#include "softpinch/studies/study_checks.hpp"
#include "softpinch/studies/study_run.hpp"
#include "softpinch/studies/study_sample.hpp"
#include "softpinch/studies/study_folder.hpp"
#include "softpinch/studies/study_map_data.hpp"

namespace softpinch::studies {

namespace fs = std::filesystem;

namespace {

struct ShardFolder {
  fs::path dir;
  nlohmann::json design;  // its design.json
  std::string hash, study;
  StudyShard shard;
  // From the scan of its samples.csv.
  std::int64_t rows = 0;
  bool sorted = true;
  std::vector<std::int64_t> missing;  // up to kListed of them
  std::int64_t missing_count = 0;
};

constexpr size_t kListed = 10;

std::string quoted(const fs::path& p) { return p.string(); }

// "1, 4, 7" or "1, 4, 7, ... (12 in all)".
std::string sample_list(const std::vector<std::int64_t>& listed, std::int64_t count) {
  std::string s;
  for (std::int64_t i : listed) s += (s.empty() ? "" : ", ") + std::to_string(i);
  if (count > static_cast<std::int64_t>(listed.size())) s += ", ... (" + std::to_string(count) + " in all)";
  return s;
}

nlohmann::json read_design_json(const fs::path& dir) {
  const fs::path p = dir / "design.json";
  if (!fs::is_directory(dir)) throw StudyError("merge: " + quoted(dir) + " is not a folder");
  if (!fs::exists(p)) throw StudyError("merge: " + quoted(dir) + " holds no design.json, so it is not the folder of a study shard");
  try {
    return read_design_record(p, "merge the shards of one run as they were written");
  } catch (const StudyError& e) {
    throw StudyError(std::string("merge: ") + e.what());
  }
}

// Reads the rows of one shard's samples.csv in sample order: straight through when the file
// is sorted, through an index of the rows' offsets when not.
class ShardRows {
 public:
  ShardRows(const ShardFolder& s, std::int64_t samples, const std::string& header)
      : in_(s.dir / "samples.csv", std::ios::binary) {
    std::string line;
    std::getline(in_, line);
    (void)header;
    if (s.sorted) return;
    offsets_.assign(static_cast<size_t>(s.shard.size(samples)), -1);
    for (std::streamoff off = in_.tellg(); std::getline(in_, line) && !in_.eof(); off = in_.tellg()) {
      const std::int64_t i = samples_csv_index(line);
      offsets_[static_cast<size_t>((i - (s.shard.index - 1)) / s.shard.count)] = off;
    }
    in_.clear();
    indexed_ = true;
  }
  const std::string& row(std::int64_t k) {
    if (indexed_) in_.seekg(offsets_[static_cast<size_t>(k)]);
    if (!std::getline(in_, line_)) throw io::OutputError("cannot read back a row of a shard's samples.csv");
    return line_;
  }

 private:
  std::ifstream in_;
  std::vector<std::streamoff> offsets_;
  bool indexed_ = false;
  std::string line_;
};

// The shard folders' design.json files, in the order given.
std::vector<ShardFolder> read_shard_folders(const StudyMergeOptions& opt) {
  std::vector<ShardFolder> shards;
  for (const fs::path& dir : opt.shards) {
    ShardFolder s;
    s.dir = dir;
    s.design = read_design_json(dir);
    s.hash = s.design.value("design_hash", std::string());
    s.study = s.design.value("study", std::string("?"));
    if (s.design.contains("shard") && s.design["shard"].is_object()) {
      s.shard.index = s.design["shard"].value("index", std::int64_t{1});
      s.shard.count = s.design["shard"].value("count", std::int64_t{1});
    }
    std::error_code ec;
    if (fs::equivalent(dir, opt.out, ec))
      throw StudyError("merge: --out " + quoted(opt.out) + " is the folder of shard " + s.shard.text() +
                       "; give the merged result a folder of its own");
    shards.push_back(std::move(s));
  }
  return shards;
}

// The first shard of the design most shards hold; throws naming the shards of other designs.
const ShardFolder& one_design(const std::vector<ShardFolder>& shards) {
  std::map<std::string, int> votes;
  for (const auto& s : shards) ++votes[s.hash];
  std::string hash = shards.front().hash;
  for (const auto& [h, v] : votes)
    if (v > votes.at(hash)) hash = h;
  const ShardFolder* reference = nullptr;
  for (const auto& s : shards)
    if (s.hash == hash && !reference) reference = &s;
  std::string foreign;
  for (const auto& s : shards)
    if (s.hash != hash)
      foreign += (foreign.empty() ? "" : "; ") + quoted(s.dir) + " holds design " + s.hash + " (study '" + s.study + "')";
  if (!foreign.empty())
    throw StudyError("merge: not shards of one study: " + foreign + ", not design " + hash + " (study '" +
                     reference->study + "') of " + quoted(reference->dir));
  return *reference;
}

// The shards by index (I - 1), each of REFERENCE's count and given once; a shard not given is null.
std::vector<const ShardFolder*> shards_by_index(const std::vector<ShardFolder>& shards, const ShardFolder& reference) {
  const std::int64_t N = reference.shard.count;
  for (const auto& s : shards)
    if (s.shard.count != N)
      throw StudyError("merge: " + quoted(s.dir) + " holds shard " + s.shard.text() + ", but " + quoted(reference.dir) +
                       " is one of " + std::to_string(N) + " shards");
  std::vector<const ShardFolder*> by_index(static_cast<size_t>(N), nullptr);
  for (const auto& s : shards) {
    const ShardFolder*& slot = by_index[static_cast<size_t>(s.shard.index - 1)];
    if (slot)
      throw StudyError("merge: shard " + s.shard.text() + " is given twice: " + quoted(slot->dir) + " and " +
                       quoted(s.dir));
    slot = &s;
  }
  return by_index;
}

// The --set the shards ran with, from REFERENCE's design.json.
std::vector<std::string> shard_sets(const ShardFolder& reference) {
  std::vector<std::string> sets;
  if (reference.design.contains("sets") && reference.design["sets"].is_array())
    for (const auto& v : reference.design["sets"]) sets.push_back(v.get<std::string>());
  return sets;
}

// The design itself, loaded again from the study file the shards ran (or --study FILE).
StudyDesign load_shards_design(const StudyMergeOptions& opt, const ShardFolder& reference,
                               const std::vector<std::string>& sets) {
  std::string file = opt.study_file;
  if (file.empty()) file = reference.design.value("study_file", std::string());
  if (file.empty())
    throw StudyError("merge: " + quoted(reference.dir / "design.json") +
                     " does not name its study file; give it with --study FILE");
  StudyDesign d;
  try {
    d = load_study(file, sets);
  } catch (const StudyError& e) {
    throw StudyError(std::string("merge: the shards' study: ") + e.what() + " (--study FILE gives it)");
  }
  const std::string& hash = reference.hash;
  if (design_hash(d) != hash)
    throw StudyError("merge: " + file + " now gives design " + design_hash(d) + ", but the shards hold design " + hash +
                     ": the study file (or its scenario) changed since they ran; give the one they ran with (--study FILE)");
  return d;
}

// Scans shard S's samples.csv (of N samples in all), marking its samples in SEEN; counts its
// rows and notes whether they are sorted and which it lacks. Returns what it lacks ("" when
// nothing); throws for a row that is not one of the shard's or a sample met twice.
std::string scan_shard(const StudyDesign& d, ShardFolder& s, const std::string& header, std::vector<std::uint8_t>& seen) {
  const std::int64_t n = d.sample_count();
  check_design_record(s.design, d, s.dir / "design.json", "merge the shards of one run as they were written");
  const fs::path csv = s.dir / "samples.csv";
  check_samples_file(csv, "merge the shards of one run as they were written");
  std::ifstream in(csv, std::ios::binary);
  std::string line;
  if (!in || !std::getline(in, line) || in.eof() || line != header)
    throw StudyError("merge: " + quoted(csv) + (in ? " does not start with this design's header" : " is missing"));
  std::int64_t last = -1;
  for (long lineno = 2; std::getline(in, line); ++lineno) {
    if (in.eof()) break;  // a last row cut short by a kill: not a finished sample
    const std::int64_t i = check_sample_row(d, line, csv, lineno, "merge: it is not a row of this study's shards");
    if (!s.shard.contains(i))
      throw StudyError("merge: " + quoted(csv) + ":" + std::to_string(lineno) + ": not a row of shard " +
                       s.shard.text() + " of this design ('" + line.substr(0, 30) + "')");
    if (seen[static_cast<size_t>(i)])
      throw StudyError("merge: sample " + std::to_string(i) + " appears twice in " + quoted(csv));
    seen[static_cast<size_t>(i)] = 1;
    if (i < last) s.sorted = false;
    last = i;
    ++s.rows;
  }
  const std::int64_t want = s.shard.size(n);
  if (s.rows >= want) return "";
  s.missing_count = want - s.rows;
  for (std::int64_t k = 0; k < want && s.missing.size() < kListed; ++k)
    if (!seen[static_cast<size_t>(s.shard.sample(k))]) s.missing.push_back(s.shard.sample(k));
  return std::string("shard ") + s.shard.text() + " (" + quoted(s.dir) + ") lacks " + std::to_string(s.missing_count) +
         " of its " + std::to_string(want) + " samples: " + sample_list(s.missing, s.missing_count);
}

// Every shard's samples, each once: scans every shard, then throws naming the shards not
// given and the samples the given ones lack.
void check_every_sample(const StudyDesign& d, std::vector<ShardFolder>& shards,
                        const std::vector<const ShardFolder*>& by_index, const std::string& header) {
  const std::int64_t n = d.sample_count();
  const auto N = static_cast<std::int64_t>(by_index.size());
  std::string not_given;
  std::int64_t not_given_samples = 0;
  for (std::int64_t I = 1; I <= N; ++I)
    if (!by_index[static_cast<size_t>(I - 1)]) {
      const StudyShard s{I, N};
      not_given += (not_given.empty() ? "" : ", ") + s.text();
      not_given_samples += s.size(n);
    }
  std::vector<std::uint8_t> seen(static_cast<size_t>(n), 0);
  std::string lacking;
  for (auto& s : shards) {
    const std::string l = scan_shard(d, s, header, seen);
    if (!l.empty()) lacking += (lacking.empty() ? "" : "; ") + l;
  }
  if (!not_given.empty() || !lacking.empty()) {
    std::string m = "merge: samples are missing: ";
    if (!not_given.empty())
      m += "shard" + std::string(not_given.find(',') == std::string::npos ? " " : "s ") + not_given + " not given (" +
           std::to_string(not_given_samples) + " samples)";
    if (!lacking.empty()) m += (not_given.empty() ? "" : "; ") + lacking + " (run its command again to finish it)";
    throw StudyError(m);
  }
}

// The merged samples.csv's rows, in sample order, from the shards' (sample i is row i / N of shard i mod N + 1).
void write_merged_rows(io::AtomicFile& csv, const std::vector<const ShardFolder*>& by_index, std::int64_t n,
                       const std::string& header) {
  const auto N = static_cast<std::int64_t>(by_index.size());
  std::vector<std::unique_ptr<ShardRows>> readers;
  for (std::int64_t I = 1; I <= N; ++I)
    readers.push_back(std::make_unique<ShardRows>(*by_index[static_cast<size_t>(I - 1)], n, header));
  for (std::int64_t i = 0; i < n; ++i) {
    const std::string& row = readers[static_cast<size_t>(i % N)]->row(i / N);
    if (samples_csv_index(row) != i) throw io::OutputError("merge: a shard's samples.csv changed while it was read");
    csv << row << "\n";
  }
}

// study.json's merged_from: each shard's folder, rows and (from its study.json) how it ran.
nlohmann::json merged_from(const std::vector<const ShardFolder*>& by_index) {
  nlohmann::json from = nlohmann::json::array();
  for (const ShardFolder* s : by_index) {
    nlohmann::json f = {{"folder", s->dir.string()}, {"shard", s->shard.text()}, {"samples", s->rows}};
    std::ifstream sj(s->dir / "study.json");
    if (sj) {
      try {
        const nlohmann::json j = nlohmann::json::parse(sj);
        for (const char* key : {"threads", "ranks", "wall_seconds", "samples_per_second"})
          if (j.contains(key)) f[key] = j[key];
      } catch (const nlohmann::json::exception&) {
      }
    }
    from.push_back(f);
  }
  return from;
}

}  // namespace

StudyMergeSummary merge_study_shards(const StudyMergeOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  if (opt.shards.empty()) throw StudyError("merge: no shard folders given (softpinch study merge DIR_1 ... DIR_N --out DIR)");
  if (opt.out.empty()) throw StudyError("merge: --out DIR is required (the merged result's folder)");

  // 1. The shards' designs: one hash, one count, each shard once.
  std::vector<ShardFolder> shards = read_shard_folders(opt);
  const ShardFolder& reference = one_design(shards);
  const std::vector<const ShardFolder*> by_index = shards_by_index(shards, reference);
  const auto N = static_cast<std::int64_t>(by_index.size());

  // 2. The design itself, loaded again from the study file the shards ran.
  const std::vector<std::string> sets = shard_sets(reference);
  StudyMergeSummary sum;
  sum.design = load_shards_design(opt, reference, sets);
  const StudyDesign& d = sum.design;
  const std::int64_t n = d.sample_count();
  sum.samples = n;
  sum.shard_count = N;

  // 3. Every shard's samples, each once.
  const std::string header = samples_csv_header(d);
  check_every_sample(d, shards, by_index, header);

  // 4. The merged result: design.json, then samples.csv, study.json and basin.csv together.
  const io::OutputFolder folder(opt.out);
  StudyRunOptions claim;
  claim.dir = opt.out;
  claim.sets = sets;
  claim_study_directory(d, claim);
  io::OutputSet out;
  io::AtomicFile& csv = out.add(opt.out / "samples.csv");
  csv << header << "\n";
  write_merged_rows(csv, by_index, n, header);
  csv.close();
  nlohmann::json run;
  run["merged_from"] = merged_from(by_index);
  run["shards"] = N;
  sum.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  run["wall_seconds"] = sum.wall_seconds;
  sum.statistics = stage_study_results(d, csv.partial_path(), opt.out, run, out);
  out.commit();
  // As a run's: a merged study whose every sample failed has nothing to map (its rows kept).
  if (const auto why = every_sample_failed(d, opt.out / "samples.csv")) throw StudyError(*why);
  return sum;
}

}  // namespace softpinch::studies
