// Joining the shards of a study (`softpinch study FILE --shard I/N`, one job of an array
// each) into the result of one run (docs/studies.md, "Across machines").
//
// Every shard folder must hold a design.json of the same design (its hash) and the same
// count N, and together they must cover shards 1..N once each; their samples.csv must hold
// every sample of their shard exactly once (a row cut short by a kill does not count). What
// is missing is named: the shards not given, and the samples each shard lacks. Only then is
// anything written: OUT/design.json, OUT/samples.csv (sorted by sample), OUT/study.json and
// OUT/basin.csv, as one run of the whole study writes them (the maps are drawn by the caller
// with write_study_maps).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "softpinch/studies/study_design.hpp"

namespace softpinch::studies {

struct StudyMergeOptions {
  std::vector<std::filesystem::path> shards;  // the shards' folders, in any order
  std::filesystem::path out;                  // the merged result's folder (not a shard's)
  // The study file; empty: the one the shards' design.json names (with their --set list).
  // Either way it must give the shards' design hash.
  std::string study_file;
};

struct StudyMergeSummary {
  StudyDesign design;
  std::int64_t samples = 0;
  std::int64_t shard_count = 0;
  double wall_seconds = 0;
  nlohmann::json statistics;  // as study.json holds them
};

// Checks the shards and writes the merged result. Throws StudyError (one line naming the
// folder, the shard or the samples at fault) and OutputError; on any error nothing is written,
// but for one: a merged study whose every sample failed is written, then refused as a run is
// (every_sample_failed: nothing to map).
StudyMergeSummary merge_study_shards(const StudyMergeOptions& opt);

}  // namespace softpinch::studies
