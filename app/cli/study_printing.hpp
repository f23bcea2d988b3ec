// What the study commands (study, study merge) print of a study's results.
#pragma once

#include <filesystem>

#include <nlohmann/json.hpp>

#include "softpinch/app/study_maps.hpp"

namespace softpinch::cli {

void print_maps(const app::StudyMaps& maps);                   // the pictures drawn, or why not
void print_fraction(const char* what, const nlohmann::json& p);  // a basin fraction of study.json
void print_status_counts(const nlohmann::json& statistics);      // the samples by status
void print_written(const std::filesystem::path& dir);            // samples.csv and study.json
// A [sensitivity] study's indices (statistics' "sensitivity"), one line per output, and its
// files; nothing for other studies.
void print_sensitivity(const studies::StudyDesign& d, const std::filesystem::path& dir, const nlohmann::json& statistics);

}  // namespace softpinch::cli
