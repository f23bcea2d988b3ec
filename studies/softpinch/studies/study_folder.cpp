#include "softpinch/studies/study_folder.hpp"

#include <fstream>
#include <regex>
#include <system_error>

#include <nlohmann/json.hpp>

#include "softpinch/io/input_text.hpp"
#include "softpinch/io/output_file.hpp"
#include "softpinch/io/output_folder.hpp"
#include "softpinch/studies/sample_columns.hpp"
#include "softpinch/studies/study_checks.hpp"

namespace softpinch::studies {

namespace fs = std::filesystem;

namespace {

// The shard a design.json names (1/1 when none).
StudyShard recorded_shard(const nlohmann::json& j) {
  StudyShard s;
  if (j.contains("shard") && j["shard"].is_object()) {
    s.index = j["shard"].value("index", std::int64_t{1});
    s.count = j["shard"].value("count", std::int64_t{1});
  }
  return s;
}

constexpr const char* kOtherOutRemedy = "use another --out, or --fresh to discard them";

// DIR/design.json, which exists, against the design and the shard.
void check_recorded_design(const StudyDesign& d, const StudyRunOptions& opt) {
  const fs::path design = opt.dir / "design.json";
  const nlohmann::json j = read_design_record(design, "--fresh starts the study over");
  check_design_record(j, d, design, kOtherOutRemedy);
  const StudyShard held = recorded_shard(j);
  if (!(held == opt.shard))
    throw StudyError(opt.dir.string() + " holds " + held.phrase() + " of this design, not " +
                     opt.shard.phrase() + ": " + kOtherOutRemedy);
}

void refuse_samples_without_design(const fs::path& dir) {
  const fs::path samples = dir / "samples.csv";
  if (fs::exists(samples))
    throw StudyError(samples.string() + " exists without design.json, so its design is unknown: use another --out, "
                     "or --fresh to discard it");
}

// Every finished row of DIR/samples.csv, if there is one, against the design (a last row
// cut short by a kill is not a finished sample).
void check_samples_rows(const StudyDesign& d, const fs::path& dir, const std::string& remedy) {
  const fs::path samples = dir / "samples.csv";
  check_samples_file(samples, remedy);
  std::ifstream in(samples, std::ios::binary);
  std::string line;
  if (!in || !std::getline(in, line)) return;
  if (line != samples_csv_header(d))
    throw StudyError(samples.string() + " starts with '" + io::shown(line) + "', not this design's header; " + remedy);
  for (long lineno = 2; std::getline(in, line); ++lineno) {
    if (in.eof()) break;
    check_sample_row(d, line, samples, lineno, remedy);
  }
}

}  // namespace

StudyFolderState check_study_directory(const StudyDesign& d, const StudyRunOptions& opt) {
  if (const auto why = io::output_folder_refusal(opt.dir)) throw io::OutputError(*why);
  StudyFolderState st;
  st.total = opt.shard.size(d.sample_count());
  if (opt.fresh) return st;
  if (!fs::exists(opt.dir / "design.json")) {
    refuse_samples_without_design(opt.dir);
    return st;
  }
  check_recorded_design(d, opt);
  st.started = true;
  const fs::path samples = opt.dir / "samples.csv";
  check_samples_file(samples, kFreshRemedy);
  std::ifstream in(samples, std::ios::binary);
  std::string line;
  if (!in || !std::getline(in, line)) return st;
  if (line != samples_csv_header(d))
    throw StudyError(samples.string() + " starts with '" + io::shown(line) + "', not this design's header; " +
                     kFreshRemedy);
  std::vector<std::uint8_t> seen(static_cast<size_t>(d.sample_count()), 0);
  for (long lineno = 2; std::getline(in, line); ++lineno) {
    if (in.eof()) break;  // a last row cut short by a kill: not a finished sample
    const std::int64_t i = check_sample_row(d, line, samples, lineno, kFreshRemedy);
    if (!opt.shard.contains(i))
      throw StudyError(samples.string() + ":" + std::to_string(lineno) + ": sample " + std::to_string(i) +
                       " is not of shard " + opt.shard.text() + "; " + kFreshRemedy);
    st.finished += seen[static_cast<size_t>(i)] ? 0 : 1;
    seen[static_cast<size_t>(i)] = 1;
  }
  return st;
}

void claim_study_directory(const StudyDesign& d, const StudyRunOptions& opt) {
  const fs::path& dir = opt.dir;
  const fs::path design = dir / "design.json";
  const std::string hash = design_hash(d);
  if (opt.fresh) remove_study_files(dir);
  if (fs::exists(design)) {
    check_recorded_design(d, opt);
    return;
  }
  refuse_samples_without_design(dir);
  nlohmann::json j = design_json(d);
  j["design_hash"] = hash;
  j["version"] = toolkit_version();
  std::error_code ec;
  const fs::path source = fs::absolute(d.source, ec);
  j["study_file"] = (ec ? d.source : source).lexically_normal().string();
  j["sets"] = opt.sets;
  if (!opt.shard.whole()) j["shard"] = {{"index", opt.shard.index}, {"count", opt.shard.count}};
  io::write_file_atomically(design, j.dump(2) + "\n");
}

void check_study_folder(const StudyDesign& d, const fs::path& dir, bool required) {
  const fs::path file = dir / "design.json";
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(file, ec))) {
    if (!required) return;
    throw StudyError(dir.string() + " holds no design.json: not the folder of a run of this study; run the study "
                     "first (softpinch study FILE --out " + dir.string() + ")");
  }
  const nlohmann::json j = read_design_record(file, "--fresh starts the study over");
  const std::string remedy = "give the folder of this study's run (--out), or run it there again with --fresh";
  check_design_record(j, d, file, remedy);
  if (j.contains("shard") && j["shard"].is_object())
    throw StudyError(dir.string() + " holds one shard of this study, not the whole study: merge the shards (softpinch "
                     "study merge) and use the merged folder");
  check_samples_rows(d, dir, remedy);
}

const std::vector<std::string>& study_folder_files() {
  static const std::vector<std::string> names = {
      "design.json", "samples.csv", "study.json",  "basin.csv",        "map.csv",          "map.gp",
      "map.png",     "basin.gp",    "basin.png",   "scatter.gp",       "scatter.png",      "sensitivity.json",
      "sensitivity.csv", "sensitivity.gp", "sensitivity.png"};
  return names;
}

void remove_study_files(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return;
  auto remove = [](const fs::path& p, bool all) {
    std::error_code e;
    if (all) fs::remove_all(p, e);
    else fs::remove(p, e);
    if (e) throw io::OutputError("cannot remove " + p.string() + ": " + e.message(), e.value(), p);
  };
  for (const std::string& name : study_folder_files()) {
    remove(dir / name, false);
    remove(dir / (name + ".partial"), false);
  }
  // Replays of the earlier design's samples (study --sample I).
  static const std::regex replay("sample_[0-9]+");
  for (const auto& entry : fs::directory_iterator(dir, ec))
    if (entry.is_directory() && std::regex_match(entry.path().filename().string(), replay)) remove(entry.path(), true);
}

}  // namespace softpinch::studies
