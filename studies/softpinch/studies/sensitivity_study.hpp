// A [sensitivity] study's design as the study engine sees it: the inputs of sample i and
// where it sits (A, B or AB_i of base row j; step s of Morris trajectory t), the design's
// JSON and its words for --dry-run (docs/studies.md, "Sensitivity analysis").
#pragma once

#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "softpinch/studies/study_design.hpp"

namespace softpinch::studies {

// Appends sample i's sensitivity inputs to OUT.values (the unit-cube point of
// sensitivity_design.hpp through each input's distribution) and fills its place in the design.
void sensitivity_sample_inputs(const StudyDesign& d, std::int64_t i, SampleInputs& out);

nlohmann::json sensitivity_design_json(const SensitivitySpec& s);

// The lines of --dry-run: the cost (N(d + 2) or r(d + 1) runs), the method, the outputs, the inputs.
std::string describe_sensitivity(const StudyDesign& d);

}  // namespace softpinch::studies
