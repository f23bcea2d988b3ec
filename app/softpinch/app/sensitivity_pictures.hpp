// The pictures of a [sensitivity] study (docs/studies.md, "Sensitivity analysis"), drawn
// from its results (studies/sensitivity_results.hpp):
// - Sobol': per output a panel of bars, S_i and S_Ti with their interval whiskers, the
//   inputs sorted by S_Ti, the dummy's S_Ti (its interval's upper end) marked as a level
//   (0 for a deterministic model: its runs repeat others, docs/studies.md);
// - Morris: per output μ* against σ, each input labelled, μ* with its interval, the dummy
//   in red.
// Both are DIR/sensitivity.png with its script DIR/sensitivity.gp (the data inline).
#pragma once

#include <filesystem>

#include <nlohmann/json.hpp>

#include "softpinch/app/study_maps.hpp"
#include "softpinch/io/output_file.hpp"
#include "softpinch/studies/study_design.hpp"

namespace softpinch::app {

// Recomputes the results from DIR/samples.csv (complete), stages DIR/sensitivity.json and
// DIR/sensitivity.csv into OUT and, when DRAW, the picture; adds what it wrote to MAPS.
// Throws StudyError, OutputError and Interrupted.
void stage_sensitivity_outputs(const studies::StudyDesign& d, const std::filesystem::path& dir, io::OutputSet& out,
                               bool draw, StudyMaps& maps);

// The picture's gnuplot body (terminal, output `image`, the panels) for RESULTS.
std::string sensitivity_picture_script(const studies::StudyDesign& d, const nlohmann::json& results);

}  // namespace softpinch::app
