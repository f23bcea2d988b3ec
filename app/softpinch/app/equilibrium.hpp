// `softpinch equilibrium` as a library call: X_d, the rest point the closed loop reaches from
// the scenario's pose (MODEL.md §12), the paper's claims there (analysis/paper_claims.hpp),
// and how far it lies from the end of a long simulation; written to DIR/equilibrium.json.
#pragma once

#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "softpinch/analysis/equilibrium.hpp"
#include "softpinch/analysis/paper_claims.hpp"
#include "softpinch/observables.hpp"
#include "softpinch/io/run_limits.hpp"
#include "softpinch/io/scenario.hpp"

namespace softpinch::app {

struct EquilibriumRequest {
  io::Scenario scenario;                  // checked
  analysis::EquilibriumOptions options;
  // The texts of --from-simulation T (polish the end of a T-second run instead of the
  // minimising movement) and --compare-simulation T (compare with it); empty: not asked.
  std::string from_simulation, compare_simulation;
  io::RunLimits limits;
  bool quiet = false;                     // no progress line on stderr
};

// X_d against the polished end of a simulation (--compare-simulation).
struct SimulationComparison {
  double t_end = 0;
  double sample_spacing = 0;              // [s] of the run's samples
  analysis::Equilibrium polished;         // the simulation's end state, polished
  double joint_angle = 0, position = 0, rotation = 0;  // largest differences [rad, m, rad]
  analysis::DecreaseAlongRun decrease;    // ΔP + W and E along the run
};

struct EquilibriumReport {
  std::filesystem::path dir;
  analysis::Equilibrium equilibrium;
  std::string starting_point;             // what X_d was computed from
  Observables at_rest;                    // the observables at X_d, at rest
  DesiredCompression dxd;
  analysis::RestPointClaims claims;
  std::optional<SimulationComparison> comparison;
  std::vector<std::string> non_finite;    // JSON pointers of non-finite numbers written
  nlohmann::json json;                    // equilibrium.json as written
};

// A simulation of --from-simulation or --compare-simulation ended before its end: the run's
// own checks failed (integration_failed; the command exits 3), or the grasp failed (no rest
// point was reached that way; exit 1). Nothing is written.
class RunNotHeld : public std::runtime_error {
 public:
  RunNotHeld(const std::string& what, bool integration_failed)
      : std::runtime_error(what), integration_failed(integration_failed) {}
  bool integration_failed;
};

// Checks every input first (the simulations' settings, the pose, the folder), then computes
// and writes DIR/equilibrium.json. Throws ScenarioError (bad input, or a starting point
// outside the physical region), RunNotHeld, PoseError, OutputError and io::Interrupted (a
// stop request, stop_request.hpp).
EquilibriumReport equilibrium_into(const EquilibriumRequest& request, const std::filesystem::path& dir);

// The same report, computed and written nothing (dir empty, non_finite empty); and its
// equilibrium.json written into DIR afterwards (setting dir and non_finite). Throw as above.
EquilibriumReport compute_equilibrium(const EquilibriumRequest& request);
void write_equilibrium(EquilibriumReport& report, const std::filesystem::path& dir);

}  // namespace softpinch::app
