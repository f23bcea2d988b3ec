// `softpinch study --sample I` as a library call: sample I of a design evaluated again, and
// its run replayed as a simulate run of the sample's scenario into DIR/sample_I (the same
// inputs and steps, so its end state is the row's).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>

#include "softpinch/app/simulate.hpp"
#include "softpinch/studies/study_design.hpp"
#include "softpinch/studies/study_sample.hpp"

namespace softpinch::app {

struct SampleReplay {
  studies::SampleResult sample;        // the sample's row, evaluated again
  std::string row;                     // its samples.csv line
  io::Scenario scenario;               // the sample's scenario, named STUDY_sample_I
  std::optional<SimulateReport> run;   // the replay; none when the sample has no run (sample.error says why)
};

// The scenario of sample I, named STUDY_sample_I and checked. Throws StudyError (I out of
// range) and ScenarioError.
io::Scenario replay_scenario(const studies::StudyDesign& d, std::int64_t i);

// Throws StudyError (I out of range) and what simulate_into throws.
SampleReplay replay_sample(const studies::StudyDesign& d, std::int64_t sample, const std::filesystem::path& study_dir,
                           const SimulateOptions& options);

}  // namespace softpinch::app
