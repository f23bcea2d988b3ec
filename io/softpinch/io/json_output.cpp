#include "softpinch/io/json_output.hpp"

#include <algorithm>
#include <cmath>

namespace softpinch::io {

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

nlohmann::json method_switches_json(const SimulationResult& r) {
  const char* names[] = {"dopri5", "rodas4", "ros34pw2"};
  const long steps[] = {r.steps - r.stiff_steps - r.ros34pw2_steps, r.stiff_steps, r.ros34pw2_steps};
  std::string used;
  for (int i = 0; i < 3; ++i) {
    if (steps[i] == 0) continue;
    if (!used.empty()) used += '+';
    used += names[i];
  }
  nlohmann::json switches = nlohmann::json::array();
  for (int i = 0; i < std::min(r.method_switches, kRecordedSwitches); ++i) {
    const MethodSwitch& s = r.recorded_switches[static_cast<size_t>(i)];
    switches.push_back({{"t", s.t}, {"to", names[static_cast<int>(s.to)]}});
  }
  return {{"method_used", used.empty() ? "dopri5" : used},
          {"stiff_steps", r.stiff_steps},
          {"ros34pw2_steps", r.ros34pw2_steps},
          {"switch_count", r.method_switches},
          {"switches", switches}};
}

nlohmann::json state_json(const Observables& o) {
  Vec9<double> v;
  v << o.qd, o.xd, o.omega;
  return {{"q", json_array(o.q)},
          {"x", json_array(o.x)},
          {"quaternion", json_array(o.quat)},
          {"v", json_array(v)},
          {"dx", {o.dx1, o.dx2}},
          {"dY", o.Y1 - o.Y2},
          {"dZ", o.Z1 - o.Z2},
          {"M_hat", o.M_hat},
          {"spin_rate", o.spin_rate}};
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

std::vector<std::string> flag_as_written(nlohmann::json& j) {
  std::vector<std::string> found = flag_non_finite(j);
  if (j.is_object()) j["non_finite"] = found;
  return found;
}

std::vector<std::string> write_json(AtomicFile& file, nlohmann::json j) {
  std::vector<std::string> found = flag_as_written(j);
  file << j.dump(2) << "\n";
  return found;
}

std::vector<std::string> write_json_file(const std::filesystem::path& path, const nlohmann::json& j) {
  AtomicFile file(path);
  std::vector<std::string> found = write_json(file, j);
  file.commit();
  return found;
}

}  // namespace softpinch::io
