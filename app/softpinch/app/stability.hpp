// `softpinch stability` as a library call: the linearised closed loop at an equilibrium
// (MODEL.md §13), a sweep of a setting that leaves the equilibrium where it is, and the
// Hopf point c_φ* of the spin mode (analysis/hopf.hpp); written to DIR/stability.json and
// the sweep's CSV files and picture.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "softpinch/analysis/equilibrium.hpp"
#include "softpinch/analysis/hopf.hpp"
#include "softpinch/analysis/stability.hpp"
#include "softpinch/io/gnuplot.hpp"
#include "softpinch/io/scenario.hpp"

namespace softpinch::app {

// A sweep NAME=START:STOP:N[:log] of one setting at the fixed equilibrium.
struct Sweep {
  std::string name;
  double start = 0, stop = 0;
  int count = 0;
  bool log = false;
  double value(int k) const;  // the k-th of the N values
};

// The most values a sweep may have.
inline constexpr int kMaxSweepValues = 100000;

// The settings a sweep may vary: those that enter the dynamics but not V, so that sweeping
// them leaves X_d where it is (analysis::settings_at_fixed_equilibrium), in the parameter
// table's order.
const std::vector<std::string>& sweepable_settings();

// Parses NAME=START:STOP:N[:log] and checks every value it will use against NAME's bounds
// (on the scenario S), so a bad range is refused before anything is written. Throws
// ScenarioError naming --sweep, the text and the rule.
Sweep parse_sweep(const std::string& spec, const io::Scenario& s);

// The settings whose Hopf point is located (--hopf NAME): c_phi. Throws ScenarioError.
void check_hopf_parameter(const std::string& name);

// The "hopf" block of stability.json: every field of H, null where it does not apply (c_φ*
// of a spin that is stable without damping).
nlohmann::json hopf_json(const analysis::DampingHopf& h);

// A stored equilibrium: q, x, quaternion at the top (equilibrium.json), under "final" (a
// simulation's summary.json), or a branch.json's start ("start"."state"); PATH#K is the K-th
// special point of a branch.json. Throws ScenarioError naming --at and the file.
Configuration<double> read_configuration(const std::filesystem::path& path);

// The largest balance residual a stored equilibrium (stability --at, continuation --at) may
// have where it is used: it must be an equilibrium of the scenario there, to rounding of its
// stored digits and a polish (which would otherwise move it to another point, silently).
inline constexpr double kStoredEquilibriumResidual = 1e-6;

// X, read from SOURCE (the --at file), is an equilibrium of MODEL (of scenario S): its balance
// residual is at most kStoredEquilibriumResidual. SETTINGS says where ("the scenario", "the
// scenario at k = 3e5"). Throws ScenarioError naming --at, the residual, the limit and what
// to do (for a branch's point under "desired" compressions: the --set that fix them as the
// branch started with).
void check_stored_equilibrium(const std::string& source, const io::Scenario& s, const Model& model,
                              const Configuration<double>& X, const std::string& settings);

struct StabilityRequest {
  io::Scenario scenario;               // checked
  analysis::EquilibriumOptions options;
  std::string at;                      // a stored equilibrium to polish (--at), or "": the scenario's X_d
  std::optional<Configuration<double>> at_point;  // or one given in memory (polished the same way)
  std::optional<Sweep> sweep;          // parse_sweep's
  bool hopf = false;                   // locate c_phi*
  bool plot = true;                    // draw the sweep's picture
  bool quiet = false;                  // no progress line on stderr
};

struct StabilityResult {
  std::filesystem::path dir;
  analysis::Equilibrium equilibrium;
  std::string equilibrium_source;      // "minimising movement (ipopt)", or the --at file
  // Set when the equilibrium converged; otherwise nothing is written and the command says so.
  std::optional<analysis::StabilityReport> report;
  std::optional<analysis::DampingHopf> hopf;
  std::optional<io::PlotResult> plot;  // the sweep's picture, when drawn or tried
  std::vector<std::filesystem::path> sweep_files;  // stability_sweep.csv and _eigenvalues.csv
  std::vector<std::string> json_non_finite;       // pointers of non-finite numbers in stability.json
  long sweep_non_finite = 0;                      // non-finite numbers in the sweep's CSVs
  nlohmann::json json;                            // stability.json as written
};

// stability.json's block of one linearisation.
nlohmann::json stability_json(const analysis::StabilityReport& r);

// Finds the equilibrium, linearises there and writes the outputs, all committed together.
// Inputs are checked first (the pose, the --at file, the folder). Throws ScenarioError,
// PoseError, OutputError and io::Interrupted (a stop request, stop_request.hpp).
StabilityResult stability_into(const StabilityRequest& request, const std::filesystem::path& dir);

// The same result without the sweep, nothing written (dir empty, json as stability.json
// would hold it). Throws as stability_into.
StabilityResult analyse_request(const StabilityRequest& request);

// The linearisation at X of MODEL with setting NAME (one of sweepable_settings) at each of
// VALUES, in order; every value checked against NAME's bounds first. Throws ScenarioError,
// InvalidValue and io::Interrupted.
std::vector<analysis::StabilityReport> sweep_reports(const Model& model, const Configuration<double>& X,
                                                     const std::string& name, const std::vector<double>& values);

}  // namespace softpinch::app
