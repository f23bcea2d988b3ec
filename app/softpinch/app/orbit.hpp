// `softpinch orbit` as a library call: a periodic orbit of the spin, or the return map's
// drift per period where none closes (analysis/orbit_shooting.hpp, closed_loop_orbit.hpp;
// docs/spin_fate.md, "Periodic orbits and the return map's drift"), into orbit.json,
// orbit.csv (one period), orbit_multipliers.csv and orbit.png.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "softpinch/analysis/closed_loop_orbit.hpp"
#include "softpinch/analysis/family_member.hpp"
#include "softpinch/io/gnuplot.hpp"
#include "softpinch/io/run_limits.hpp"
#include "softpinch/io/scenario.hpp"

namespace softpinch::app {

struct OrbitRequest {
  std::string scenario = "paper";
  std::vector<std::string> sets;
  // Texts of the options as the user gave them; empty: the default.
  std::string from_simulation;  // --from-simulation T [s]: the scenario's run to T, then its next turning point
  std::string at;               // --at FILE: a run's summary.json (its final state), or with --amplitude an equilibrium
  std::string amplitude;        // --amplitude A [rad]: a swing of A along the spin mode of --at or of X_d
  std::string tolerance;        // --tolerance E: Newton's, scaled coordinates (default 1e-10)
  bool plot = true;
  bool quiet = false;
  io::RunLimits limits;
};

// The request's inputs, checked (every error names the option). Throws ScenarioError.
struct OrbitInputs {
  io::Scenario scenario;
  double from_simulation = 0;  // [s]
  std::string at;              // empty: the scenario's own state, or its X_d with an amplitude
  std::optional<double> amplitude;
  double tolerance = 1e-10;
};
OrbitInputs orbit_inputs(const OrbitRequest& r);

struct OrbitReport {
  std::filesystem::path dir;
  std::string start;  // where it started, in words
  std::optional<Model> model;  // the scenario's
  analysis::OrbitSolve<StateVector<double>> solve;
  // The same solve from its result at integration tolerances 100 times tighter: the errors
  // are the differences.
  double period_error = 0;
  Eigen::VectorXd pin_change_error;
  double multiplier_error = 0;  // largest |Δλ| over the multipliers sorted by modulus
  double energy = 0, energy_above = 0, swing = 0;  // E, E − V(member), |φ − φ(member)| at the point
  analysis::FamilyMember member;
  analysis::MemberSpin member_spin;
  std::vector<std::pair<double, StateVector<double>>> period;  // one period from the point
  double wall_seconds = 0;
  nlohmann::json summary;  // orbit.json
  std::optional<io::PlotResult> plot;
};

// Runs the request into DIR: every output staged and committed together, or none. Throws
// ScenarioError, PoseError, io::Interrupted and OutputError.
OrbitReport orbit_into(const OrbitRequest& request, const std::filesystem::path& dir);
OrbitReport orbit_into(const OrbitInputs& inputs, const OrbitRequest& request, const std::filesystem::path& dir);

// The same computation without files (the Python module): report.dir empty, no plot.
OrbitReport orbit_run(const OrbitRequest& request);

// orbit.json of a finished solve.
nlohmann::json orbit_json(const OrbitInputs& in, const OrbitReport& rep);

}  // namespace softpinch::app
