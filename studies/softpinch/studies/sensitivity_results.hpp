// The results of a [sensitivity] study, from its complete samples.csv: every output's
// Sobol' indices or Morris measures with their bootstrap intervals (sensitivity_indices.hpp),
// as DIR/sensitivity.json and DIR/sensitivity.csv (docs/studies.md, "Sensitivity analysis").
// Computed at the end of a run, of an MPI run and of a merge, and again by --plot-only; the
// rows alone decide them, so they are the same bits however the rows were made.
#pragma once

#include <filesystem>

#include <nlohmann/json.hpp>

#include "softpinch/io/output_file.hpp"
#include "softpinch/studies/study_design.hpp"

namespace softpinch::studies {

// sensitivity.json's content: {"method", "samples", "seed", "bootstrap", "confidence",
// "dummy", "runs", ["levels",] "outputs": {OUTPUT: {"n_used", ["variance",] "inputs": {NAME:
// {...}}}}}; an index that is undefined (V = 0, or no row used) is null. Throws StudyError
// when SAMPLES is missing, of another design, or incomplete.
nlohmann::json sensitivity_results(const StudyDesign& d, const std::filesystem::path& samples);

// RESULTS staged into OUT as DIR/sensitivity.json and DIR/sensitivity.csv (one row per
// output and input, in the design's order).
void stage_sensitivity_files(const StudyDesign& d, const nlohmann::json& results, const std::filesystem::path& dir,
                             io::OutputSet& out);

}  // namespace softpinch::studies
