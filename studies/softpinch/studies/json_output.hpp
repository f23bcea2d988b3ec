// JSON pieces shared by the commands' outputs, and writing a file in one piece.
#pragma once

#include <filesystem>

#include <nlohmann/json.hpp>

#include "softpinch/observables.hpp"
#include "softpinch/simulator.hpp"
#include "softpinch/studies/scenario.hpp"

namespace softpinch::studies {

// Every setting of the scenario as used ("desired" compressions resolved to numbers).
nlohmann::json parameters_json(const Scenario& s);

// The state block shared by summary.json and equilibrium.json: q, x, quaternion [w, x, y, z]
// body to frame, v (MODEL.md §8 order, ω in body components), dx, dY, dZ, M_hat, spin_rate.
nlohmann::json state_json(const Observables& o);

nlohmann::json summary_json(const Scenario& s, const SimulationResult& r, const Observables& final_obs,
                            const Pose& pose, const DesiredCompression& dxd);

// Writes to PATH.partial, then renames: a reader never sees half a file.
void write_json_file(const std::filesystem::path& path, const nlohmann::json& j);

}  // namespace softpinch::studies
