// `softpinch simulate` as a library call: one closed-loop run of a checked scenario into a
// folder (trajectory.csv, summary.json, transients.png, view.html), and what it found.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "softpinch/desired_compression.hpp"
#include "softpinch/observables.hpp"
#include "softpinch/simulator.hpp"
#include "softpinch/app/view.hpp"
#include "softpinch/io/gnuplot.hpp"
#include "softpinch/io/output_file.hpp"
#include "softpinch/io/run_limits.hpp"
#include "softpinch/io/scenario.hpp"

namespace softpinch::app {

// The scenario NAME (or a .toml path) with the --set assignments SETS applied, checked.
// Throws ScenarioError.
io::Scenario resolve_scenario(const std::string& name, const std::vector<std::string>& sets);

// The scenario of a simulate run: SETS applied, then T_END and DT_OUT (the texts of --t-end
// and --dt-out; empty: the scenario's own), checked, and the run's size held against LIMITS.
// Errors name the option the user wrote. Throws ScenarioError.
io::Scenario simulate_scenario(const std::string& name, const std::vector<std::string>& sets,
                               const std::string& t_end, const std::string& dt_out, const io::RunLimits& limits);

struct SimulateOptions {
  bool plot = true;    // draw transients.png
  bool view = false;   // the caller writes view.html next (write_view): refused up front without the viewer
  bool quiet = false;  // no progress line on stderr
};

struct SimulateReport {
  std::filesystem::path dir;
  SimulationResult run;
  Observables final_state;          // observables at the end of the run
  DesiredCompression dxd;           // Δx_di of the run's model
  std::optional<io::PlotResult> plot;  // when a picture was asked for
  // Why the run is integration_failed (the command exits 3), or "": a failed check of the
  // run, or non-finite numbers in its outputs (written as nan/inf, listed in summary.json).
  std::string failure;
};

// summary.json of a run (docs/outputs.md).
nlohmann::json summary_json(const io::Scenario& s, const SimulationResult& r, const Observables& final_obs,
                            const Pose& pose, const DesiredCompression& dxd);

// The transient responses of a run, like the paper's Fig. 5: Y1 − Y2 and Z1 − Z2, Δx_i
// against Δx_di, the spin rate, M̂ against M, E beside the paper's ΔP + W, and the contact
// angles against the rim. OUT_DIR/transients.gp and OUT_DIR/transients.png in SET.
io::PlotResult plot_transients(io::OutputSet& set, io::AtomicFile& trajectory_csv, const std::filesystem::path& out_dir,
                               double dxd1, double dxd2, double mass, const std::string& title);

// Runs S into DIR: every output staged and committed together, or none (view.html is
// write_view's, after this, so that the run's report comes first). Throws io::Interrupted
// (a stop request, stop_request.hpp: outputs not committed), ScenarioError,
// PoseError, ViewError (view asked for in a build without the viewer) and OutputError.
SimulateReport simulate_into(const io::Scenario& s, const std::filesystem::path& dir, const SimulateOptions& options);

// A run held in memory (the Python module's simulate): the samples as trajectory.csv's rows
// at full precision (the file rounds them to 12 significant digits, t to 9), and summary.json's
// fields. Throws PoseError and io::Interrupted.
struct RecordedRun {
  SimulationResult run;
  Observables final_state;
  DesiredCompression dxd;
  Pose pose;                        // the initial pose
  std::vector<double> trajectory;   // row after row, io::kTrajectoryColumns values each
  nlohmann::json summary;           // summary.json as simulate_into writes it
};
RecordedRun record_run(const io::Scenario& s, bool quiet = true);

// The files simulate_into writes (trajectory.csv, summary.json, the picture), from a recorded
// run of S: the same bytes, but for summary.json's wall_seconds. Throws as simulate_into.
SimulateReport save_recorded_run(const io::Scenario& s, const RecordedRun& run, const std::filesystem::path& dir,
                                 const SimulateOptions& options);

}  // namespace softpinch::app
