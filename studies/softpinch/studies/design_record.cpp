// The design's record: design.json, the hash that identifies a study's results, and the
// description --dry-run prints (study_design.hpp).
#include <cstdint>
#include <cstdio>
#include <sstream>

#include "softpinch/io/json_output.hpp"
#include "softpinch/io/number_format.hpp"
#include "softpinch/studies/sensitivity_study.hpp"
#include "softpinch/studies/study_design.hpp"

#ifndef SOFTPINCH_VERSION
#define SOFTPINCH_VERSION "unknown"
#endif

namespace softpinch::studies {

std::string toolkit_version() { return SOFTPINCH_VERSION; }

nlohmann::json random_input_json(const RandomInput& in) {
  nlohmann::json j = {{"name", in.name}, {"tied", in.tied}, {"distribution", distribution_name(in.distribution)}};
  if (in.distribution == Distribution::normal) {
    j["mean"] = in.a;
    j["sd"] = in.b;
  } else {
    j["low"] = in.a;
    j["high"] = in.b;
  }
  return j;
}

nlohmann::json design_json(const StudyDesign& d) {
  nlohmann::json axes = nlohmann::json::array();
  for (const auto& ax : d.axes)
    axes.push_back({{"name", ax.name}, {"tied", ax.tied}, {"scale", axis_scale_name(ax.scale)}, {"values", ax.values}});
  nlohmann::json inputs = nlohmann::json::array();
  for (const auto& in : d.random) inputs.push_back(random_input_json(in));
  nlohmann::json j;
  j["study"] = d.name;
  j["scenario"] = d.base.name;
  j["overrides"] = d.base.overrides;
  j["parameters"] = io::parameters_json(d.base);
  j["velocity"] = {{"spin_rate0", d.base.velocity.spin_rate},
                   {"joint_rates0", {d.base.velocity.joint_rates[0], d.base.velocity.joint_rates[1],
                                     d.base.velocity.joint_rates[2]}}};
  j["axes"] = axes;
  j["random"] = d.random.empty() ? nlohmann::json(nullptr)
                                 : nlohmann::json{{"method", design_method_name(d.method)},
                                                  {"samples_per_grid_point", d.replicates},
                                                  {"seed", d.seed},
                                                  {"inputs", inputs}};
  j["evaluate"] = {{"stability", d.evaluate.stability},
                   {"equilibrium", equilibrium_source_name(d.evaluate.equilibrium)},
                   {"settle_c_phi", d.evaluate.settle_c_phi},
                   {"settle_time", d.evaluate.settle_time},
                   {"settled_joint_rate", d.evaluate.settled_joint_rate},
                   {"spin_sample_spacing", d.evaluate.spin_sample_spacing}};
  if (d.sensitivity.active()) j["sensitivity"] = sensitivity_design_json(d.sensitivity);
  j["grid_points"] = d.grid_points();
  j["sample_count"] = d.sample_count();
  return j;
}

nlohmann::json design_identity(nlohmann::json j) {
  if (!j.is_object()) return j;
  // A renamed copy of the same design is the same study; how it ran is not the design.
  for (const char* key : {"study", "design_hash", "version", "study_file", "sets", "shard"}) j.erase(key);
  // What is estimated from the rows is not what makes them: more resamples, another
  // confidence or other outputs reuse the rows (--plot-only recomputes).
  if (j.contains("sensitivity") && j["sensitivity"].is_object())
    for (const char* key : {"outputs", "bootstrap", "confidence"}) j["sensitivity"].erase(key);
  return j;
}

std::string design_hash(const StudyDesign& d) {
  const nlohmann::json j = design_identity(design_json(d));
  const std::string text = j.dump() + "\nsoftpinch " + toolkit_version();
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::string describe_design(const StudyDesign& d) {
  std::ostringstream os;
  os << "study " << d.name << " (" << d.source.string() << "), design " << design_hash(d) << ", softpinch "
     << toolkit_version() << "\n";
  if (!d.description.empty()) {
    std::istringstream lines(d.description);
    for (std::string l; std::getline(lines, l);) os << "  | " << l << "\n";
  }
  os << "  base          scenario " << d.base.name;
  for (const auto& o : d.base.overrides) os << ", " << o;
  os << "\n";
  if (d.sensitivity.active())
    os << describe_sensitivity(d);
  else
    os << "  samples       " << d.sample_count() << " = " << d.grid_points() << " grid point"
       << (d.grid_points() == 1 ? "" : "s") << " x " << d.replicates << " random sample"
       << (d.replicates == 1 ? "" : "s") << "\n";
  for (const auto& ax : d.axes) {
    os << "  axis          " << ax.name;
    for (const auto& t : ax.tied) os << " (= " << t << ")";
    os << ": " << ax.values.size() << " values, " << axis_scale_name(ax.scale) << ", from "
       << io::format_number(ax.values.front()) << " to " << io::format_number(ax.values.back());
    if (ax.values.size() <= 12) {
      os << " [";
      for (size_t k = 0; k < ax.values.size(); ++k) os << (k ? ", " : "") << io::format_number(ax.values[k]);
      os << "]";
    }
    os << "\n";
  }
  if (!d.random.empty()) {
    os << "  random        " << design_method_name(d.method) << ", seed " << d.seed << "\n";
    for (const auto& in : d.random) {
      os << "  input         " << in.name;
      for (const auto& t : in.tied) os << " (= " << t << ")";
      if (in.distribution == Distribution::normal)
        os << ": normal, mean " << io::format_number(in.a) << ", sd " << io::format_number(in.b) << "\n";
      else
        os << ": " << distribution_name(in.distribution) << " on (" << io::format_number(in.a) << ", " << io::format_number(in.b)
           << ")\n";
    }
  }
  os << "  evaluates     simulation of " << io::format_number(d.base.sim.t_end) << " s (spin sampled every "
     << io::format_number(d.evaluate.spin_sample_spacing) << " s)";
  if (d.evaluate.stability) {
    os << "; equilibrium from " << equilibrium_source_name(d.evaluate.equilibrium);
    if (d.evaluate.equilibrium == EquilibriumSource::simulation)
      os << " (unsettled runs continued " << io::format_number(d.evaluate.settle_time) << " s at c_phi = "
         << io::format_number(d.evaluate.settle_c_phi) << ", then polished)";
    os << "; linearised stability at the sample's own parameters";
  }
  os << "\n";
  for (const auto& w : d.warnings) os << "  warning       " << w << "\n";
  return os.str();
}


}  // namespace softpinch::studies
