#include "softpinch/app/study_replay.hpp"

#include <string>

#include "softpinch/stop_request.hpp"
#include "softpinch/studies/study_checks.hpp"
#include "softpinch/studies/study_folder.hpp"

namespace softpinch::app {

io::Scenario replay_scenario(const studies::StudyDesign& d, std::int64_t i) {
  if (i < 0 || i >= d.sample_count())
    throw studies::StudyError("sample " + std::to_string(i) + ": allowed is 0 to " +
                              std::to_string(d.sample_count() - 1));
  studies::SampleInputs inputs;
  studies::sample_inputs(d, i, inputs);
  io::Scenario s = studies::sample_scenario(d, inputs);
  s.name = d.name + "_sample_" + std::to_string(i);
  io::validate_scenario(s);
  return s;
}

SampleReplay replay_sample(const studies::StudyDesign& d, std::int64_t i, const std::filesystem::path& study_dir,
                           const SimulateOptions& options) {
  if (i >= d.sample_count())
    throw studies::StudyError("--sample " + std::to_string(i) + ": allowed is 0 to " +
                              std::to_string(d.sample_count() - 1));
  // A replay beside the results of another design would be mistaken for one of them.
  studies::check_study_folder(d, study_dir, false);
  SampleReplay replay;
  studies::SampleWorkspace w;
  replay.sample = studies::evaluate_sample(d, i, w);
  if (replay.sample.interrupted) throw Interrupted();
  replay.row = studies::samples_csv_row(d, replay.sample);
  if (!replay.sample.simulated) return replay;
  replay.scenario = replay_scenario(d, i);
  replay.run = simulate_into(replay.scenario, study_dir / ("sample_" + std::to_string(i)), options);
  return replay;
}

}  // namespace softpinch::app
