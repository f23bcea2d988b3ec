#include "softpinch/studies/json_output.hpp"

#include <cmath>

namespace softpinch::studies {

namespace {
template <class V>
nlohmann::json array_of(const V& v) {
  nlohmann::json a = nlohmann::json::array();
  for (int i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}
}  // namespace

nlohmann::json parameters_json(const Scenario& s) {
  nlohmann::json j = nlohmann::json::object();
  const PoseSpec pose = resolved_pose(s);
  for (const Setting& st : settings()) {
    if (st.name == "dx1_0") { j["dx1_0"] = pose.dx1; continue; }
    if (st.name == "dx2_0") { j["dx2_0"] = pose.dx2; continue; }
    std::visit([&](const auto& v) { j[std::string(st.name)] = v; }, st.get(s));
  }
  return j;
}

nlohmann::json state_json(const Observables& o) {
  Vec9<double> v;
  v << o.qd, o.xd, o.omega;
  return {{"q", array_of(o.q)},
          {"x", array_of(o.x)},
          {"quaternion", array_of(o.quat)},
          {"v", array_of(v)},
          {"dx", {o.dx1, o.dx2}},
          {"dY", o.Y1 - o.Y2},
          {"dZ", o.Z1 - o.Z2},
          {"M_hat", o.M_hat},
          {"spin_rate", o.spin_rate}};
}

nlohmann::json summary_json(const Scenario& s, const SimulationResult& r, const Observables& final_obs,
                            const Pose& pose, const DesiredCompression& dxd) {
  nlohmann::json j;
  j["scenario"] = s.name;
  j["scenario_file"] = s.source.string();
  j["overrides"] = s.overrides;
  j["status"] = std::string(status_name(r.status));
  j["failed_check"] = std::string(check_name(r.failed_check));  // "none" unless integration_failed
  j["failure_message"] = r.failure_message;
  j["t_end"] = r.t_end;
  j["steps"] = r.steps;
  j["rejected_steps"] = r.rejected_steps;
  j["rhs_evaluations"] = r.rhs_evaluations;
  j["wall_seconds"] = r.wall_seconds;
  j["energy_initial"] = r.energy_initial;
  j["energy_final"] = r.energy_final;
  j["dissipated"] = r.dissipated;
  j["energy_identity_error"] = r.energy_identity_error;
  j["max_energy_increase"] = r.max_energy_increase;
  j["max_constraint_residual"] = r.max_constraint_residual;
  j["max_rim_angle_deg"] = r.max_rim_angle_deg;
  j["desired_compression"] = {dxd.dx1, dxd.dx2};
  j["desired_force"] = dxd.F;
  j["integrator"] = {{"method", std::string(method_name(s.sim.method))},
                     {"rtol", s.sim.control.rtol},
                     {"atol", s.sim.control.atol},
                     {"dt", s.sim.dt_fixed}};
  j["initial_pose"] = {{"q", array_of(pose.X.q)},
                       {"x", array_of(pose.X.x)},
                       {"quaternion", array_of(pose.X.quat)},
                       {"newton_iterations", pose.iterations},
                       {"newton_residual", pose.residual}};
  j["parameters"] = parameters_json(s);
  j["final"] = state_json(final_obs);
  j["final"]["energy"] = final_obs.energy;
  j["final"]["paper_dP_W"] = final_obs.paper_potential;
  return j;
}

namespace {
std::string pointer_token(const std::string& key) {  // RFC 6901: ~ is ~0, / is ~1
  std::string t;
  for (char c : key) t += c == '~' ? "~0" : c == '/' ? "~1" : std::string(1, c);
  return t;
}

void flag_into(nlohmann::json& j, const std::string& pointer, std::vector<std::string>& found) {
  if (j.is_number_float()) {
    const double v = j.get<double>();
    if (!std::isfinite(v)) {
      j = std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");
      found.push_back(pointer.empty() ? "/" : pointer);
    }
  } else if (j.is_object()) {
    for (auto& [key, value] : j.items()) flag_into(value, pointer + "/" + pointer_token(key), found);
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i) flag_into(j[i], pointer + "/" + std::to_string(i), found);
  }
}
}  // namespace

std::vector<std::string> flag_non_finite(nlohmann::json& j) {
  std::vector<std::string> found;
  flag_into(j, "", found);
  return found;
}

std::vector<std::string> write_json(AtomicFile& file, nlohmann::json j) {
  std::vector<std::string> found = flag_non_finite(j);
  if (j.is_object()) j["non_finite"] = found;
  file << j.dump(2) << "\n";
  return found;
}

std::vector<std::string> write_json_file(const std::filesystem::path& path, const nlohmann::json& j) {
  AtomicFile file(path);
  std::vector<std::string> found = write_json(file, j);
  file.commit();
  return found;
}

}  // namespace softpinch::studies
