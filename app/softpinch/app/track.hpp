// `softpinch track` as a library call: where on the equilibrium family a motion is, window
// by window, from a direct simulation or from the envelope of its returns to the spin
// section (analysis/family_track.hpp, analysis/spin_envelope.hpp; docs/spin_fate.md), into
// family_track.csv, track.json and family_track.png.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "softpinch/analysis/family_track.hpp"
#include "softpinch/io/gnuplot.hpp"
#include "softpinch/io/run_limits.hpp"
#include "softpinch/io/scenario.hpp"

namespace softpinch::app {

struct TrackRequest {
  std::string scenario = "paper";
  std::vector<std::string> sets;
  // Texts of the options as the user gave them; empty: the default.
  std::string t_end;      // --t-end T [s] (default: the scenario's t_end)
  std::string window;     // --window W [s]: a simulation's windows (default 10)
  std::string dt_out;     // --dt-out S [s]: the samples the windows average (default 0.005)
  std::string tolerance;  // --tolerance E: the envelope's step tolerance (default 0.02)
  bool envelope = false;  // --envelope: follow the envelope of the returns instead of simulating
  bool plot = true;
  bool quiet = false;
  io::RunLimits limits;
};

// The request's inputs, checked (every error names the option). Throws ScenarioError.
struct TrackInputs {
  io::Scenario scenario;
  double window = 10, dt_out = 0.005, tolerance = 0.02;
  bool envelope = false;
};
TrackInputs track_inputs(const TrackRequest& r);

// The long-time law read off the rows: spin_rms ∝ t^(−α) fitted by least squares in log–log
// over the last decade of t, with the standard error of α; the same for energy_above and for
// Re λ_spin(member, c_φ = 0) where it keeps one sign.
struct PowerLaw {
  bool fitted = false;
  double exponent = 0, exponent_error = 0;  // α and its standard error
  double t_from = 0, t_to = 0;
  int points = 0;
};

struct TrackReport {
  std::filesystem::path dir;
  std::string method;             // "simulation" or "envelope"
  std::string status;             // the run's status (simulate's names) or the envelope's
  std::string message;            // why it ended early; empty when it reached its end
  double t_end = 0;               // time reached [s]
  double wall_seconds = 0;
  long periods_integrated = 0;    // envelope: periods integrated; simulation: periods in windows
  long periods_covered = 0;
  std::vector<analysis::TrackRow> rows;
  PowerLaw spin_law, energy_law, growth_law;
  nlohmann::json summary;         // track.json
  std::optional<io::PlotResult> plot;
};

// The rows' laws (as TrackReport's).
PowerLaw fit_power_law(const std::vector<analysis::TrackRow>& rows, double (*value)(const analysis::TrackRow&));

// Runs the request into DIR: every output staged and committed together, or none. Throws
// ScenarioError, PoseError, io::Interrupted and OutputError.
TrackReport track_into(const TrackRequest& request, const std::filesystem::path& dir);
// The same from inputs already checked by track_inputs(REQUEST) (the command, which needs the
// scenario's name for its default folder, checks them once).
TrackReport track_into(const TrackInputs& inputs, const TrackRequest& request, const std::filesystem::path& dir);

// The same computation without files (the Python module): report.dir empty, no plot.
TrackReport track_run(const TrackRequest& request);

}  // namespace softpinch::app
