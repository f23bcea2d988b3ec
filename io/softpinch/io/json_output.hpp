// JSON pieces shared by the commands' outputs, and writing a file in one piece.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "softpinch/observables.hpp"
#include "softpinch/simulator.hpp"
#include "softpinch/io/output_file.hpp"
#include "softpinch/io/scenario.hpp"

namespace softpinch::io {

// An Eigen vector (or any sized, indexable one) as a JSON array.
template <class V>
nlohmann::json json_array(const V& v) {
  nlohmann::json a = nlohmann::json::array();
  for (int i = 0; i < static_cast<int>(v.size()); ++i) a.push_back(v[i]);
  return a;
}

// Every setting of the scenario as used ("desired" compressions resolved to numbers).
nlohmann::json parameters_json(const Scenario& s);

// The state block shared by summary.json and equilibrium.json: q, x, quaternion [w, x, y, z]
// body to frame, v (MODEL.md §8 order, ω in body components), dx, dY, dZ, M_hat, spin_rate.
nlohmann::json state_json(const Observables& o);

// What method = "auto" did in a run: method_used (the methods that took steps, joined by
// '+' in the order dopri5, rodas4, ros34pw2: "dopri5", "dopri5+rodas4+ros34pw2", ...),
// stiff_steps (rodas4's), ros34pw2_steps, switch_count, and switches: the first
// kRecordedSwitches as {t, to}.
nlohmann::json method_switches_json(const SimulationResult& r);

// JSON has no NaN or infinity (nlohmann would write null). Every non-finite number of J
// becomes the string "nan", "inf" or "-inf"; returns their JSON pointers ("/final/energy").
std::vector<std::string> flag_non_finite(nlohmann::json& j);

// J as write_json writes it (for results handed out in memory, e.g. to Python): its
// non-finite numbers flagged, and for an object the key "non_finite" listing them.
std::vector<std::string> flag_as_written(nlohmann::json& j);

// J into a staged file of the command's OutputSet, with its non-finite numbers flagged:
// the key "non_finite" lists their pointers (empty when every number is finite). Returns
// that list, so the command can say so and set its exit code.
std::vector<std::string> write_json(AtomicFile& file, nlohmann::json j);

// J written on its own, whole (AtomicFile committed at once), flagged as write_json does.
std::vector<std::string> write_json_file(const std::filesystem::path& path, const nlohmann::json& j);

}  // namespace softpinch::io
