#include "softpinch/studies/study_checks.hpp"

#include <algorithm>
#include <fstream>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "softpinch/number_text.hpp"
#include "softpinch/io/csv.hpp"
#include "softpinch/io/input_text.hpp"
#include "softpinch/io/output_file.hpp"
#include "softpinch/studies/sample_columns.hpp"
#include "softpinch/studies/study_run.hpp"

namespace softpinch::studies {

namespace fs = std::filesystem;

namespace {

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "" : ", ") + s;
  return out;
}

std::string unit_text(std::string_view unit) { return unit.empty() ? std::string("no unit") : std::string(unit); }

// What varies each setting the design varies: "[[axis]] k1", "[[random.input]] rot0_x (tie)".
std::map<std::string, std::string> varied_settings(const StudyDesign& d) {
  std::map<std::string, std::string> by;
  auto claim = [&](const std::string& table, const std::string& name, const std::vector<std::string>& tied) {
    by.emplace(name, table + " " + name);
    for (const auto& t : tied) by.emplace(t, table + " " + name + " (tied = " + t + ")");
  };
  for (const auto& ax : d.axes) claim("[[axis]]", ax.name, ax.tied);
  for (const auto& in : d.random) claim("[[random.input]]", in.name, in.tied);
  for (int k = 0; k < static_cast<int>(d.sensitivity.inputs.size()); ++k)
    if (k != d.sensitivity.dummy)
      claim("[[sensitivity.input]]", d.sensitivity.inputs[k].name, d.sensitivity.inputs[k].tied);
  return by;
}

void check_ties(const std::string& table, const std::string& name, const std::vector<std::string>& tied,
                const std::string& where) {
  const io::Setting* lead = io::find_setting(name);
  for (const auto& t : tied) {
    const io::Setting* other = io::find_setting(t);
    if (!lead || !other || lead->unit == other->unit) continue;
    throw StudyError(where + table + " " + name + " tied = [\"" + t + "\"]: " + t + " is in " + unit_text(other->unit) +
                     " and " + name + " in " + unit_text(lead->unit) +
                     "; allowed is a tie of settings of one unit (they take the same number)");
  }
}

// The fields of this design's samples.csv header, counted.
std::size_t header_fields(const StudyDesign& d) {
  std::size_t n = 1 + d.input_names().size();
  for (const SampleColumn& c : sample_columns()) n += has_sample_column(d, c) ? 1 : 0;
  return n;
}

}  // namespace

void check_study_design(const StudyDesign& d, const std::vector<std::string>& command_sets, const std::string& where) {
  if (d.axes.empty() && d.random.empty() && !d.sensitivity.active())
    throw StudyError(where + "the study varies nothing: a study needs an axis ([[axis]]), a random design "
                     "([random] with [[random.input]]) or a sensitivity design ([sensitivity] with "
                     "[[sensitivity.input]]); docs/studies.md");
  // The map's metric: a numeric column of the samples.csv this design writes.
  if (const SampleColumn* c = find_sample_column(d.maps.metric); !c || c->kind != ColumnKind::number)
    throw StudyError(where + "[maps] metric = \"" + d.maps.metric + "\": allowed is a numeric column of samples.csv");
  else if (c->with_stability && !d.evaluate.stability)
    throw StudyError(where + "[maps] metric = \"" + d.maps.metric +
                     "\": a stability column, which this study does not write; set [evaluate] stability = true, or "
                     "choose a column of the simulation (spin_rms_final, spin_peak, t_stop, ...)");
  else if (!has_sample_column(d, *c))
    throw StudyError(where + "[maps] metric = \"" + d.maps.metric +
                     "\": a column of another kind of sensitivity design, which this study does not write; choose a "
                     "column of the simulation (spin_rms_final, spin_peak, t_stop, ...)");
  if (!d.maps.scatter.empty()) {
    if (d.random.empty())
      throw StudyError(where + "[maps] scatter: a scatter shows the samples of a random design, and this study has no "
                       "[random] inputs; remove scatter");
    if (d.maps.scatter[0] == d.maps.scatter[1])
      throw StudyError(where + "[maps] scatter = [\"" + d.maps.scatter[0] + "\", \"" + d.maps.scatter[1] +
                       "\"]: allowed is two different inputs of the study (" + join(d.input_names()) + ")");
  }
  for (const auto& ax : d.axes) check_ties("[[axis]]", ax.name, ax.tied, where);
  for (const auto& in : d.random) check_ties("[[random.input]]", in.name, in.tied, where);
  for (const auto& in : d.sensitivity.inputs) check_ties("[[sensitivity.input]]", in.name, in.tied, where);
  // An override of a varied setting would be replaced in every sample, silently.
  const std::map<std::string, std::string> varied = varied_settings(d);
  const std::vector<std::string>& overrides = d.base.overrides;
  const std::size_t first_command = overrides.size() - std::min(overrides.size(), command_sets.size());
  for (std::size_t k = 0; k < overrides.size(); ++k) {
    const std::string name = overrides[k].substr(0, overrides[k].find('='));
    const auto it = varied.find(name);
    if (it == varied.end()) continue;
    const std::string origin = k >= first_command ? "--set " + io::shown(overrides[k]) : "[set] " + io::shown(overrides[k]);
    throw StudyError(where + origin + ": " + name + " is varied by " + it->second +
                     ", which gives it its value in every sample; remove the override (or the axis)");
  }
}

nlohmann::json read_design_record(const fs::path& file, const std::string& remedy) {
  if (const auto why = io::special_file_refusal(file)) throw StudyError(*why + ", not a study's design.json; " + remedy);
  std::ifstream in(file);
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception&) {
    throw StudyError(file.string() + " is not readable JSON; " + remedy);
  }
}

void check_design_record(const nlohmann::json& recorded, const StudyDesign& d, const fs::path& file,
                         const std::string& remedy) {
  const std::string hash = design_hash(d);
  const std::string other = recorded.is_object() ? recorded.value("design_hash", std::string()) : std::string();
  if (other != hash)
    throw StudyError(file.parent_path().string() + " holds results of another design (study '" +
                     (recorded.is_object() ? recorded.value("study", std::string("?")) : std::string("?")) +
                     "', design " + other + "; this one is " + hash + "): " + remedy);
  // Through text, as it was written: a NaN is null on both sides.
  const nlohmann::json want = design_identity(nlohmann::json::parse(design_json(d).dump()));
  const nlohmann::json held = design_identity(recorded);
  if (held == want) return;
  std::string key = "?";
  for (const auto& [k, v] : want.items())
    if (!held.contains(k) || held[k] != v) {
      key = k;
      break;
    }
  if (key == "?")
    for (const auto& [k, v] : held.items())
      if (!want.contains(k)) {
        key = k;
        break;
      }
  throw StudyError(file.string() + " does not record design " + hash + " it names (key '" + key +
                   "' differs): the file was changed after the run wrote it; " + remedy);
}

namespace {

// The extreme values a design gives setting NAME: the base's, each axis value, each random
// input's range (a normal one to 8 standard deviations).
std::pair<double, double> design_range(const StudyDesign& d, const std::string& name, double base) {
  double lo = base, hi = base;
  auto take = [&](double v) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  };
  for (const auto& ax : d.axes)
    if (ax.name == name || std::count(ax.tied.begin(), ax.tied.end(), name))
      for (double v : ax.values) take(v);
  for (const auto& in : d.random)
    if (in.name == name || std::count(in.tied.begin(), in.tied.end(), name)) {
      if (in.distribution == Distribution::normal) {
        take(in.a - 8 * in.b);
        take(in.a + 8 * in.b);
      } else {
        take(in.a);
        take(in.b);
      }
    }
  return {lo, hi};
}


}  // namespace

void check_study_cost(const StudyDesign& d, const StudyLimits& limits) {
  const double samples = static_cast<double>(d.sample_count());
  if (samples > limits.max_samples)
    throw StudyError("the design has " + count_text(samples) + " samples (" + std::to_string(d.grid_points()) +
                     " grid points x " + std::to_string(d.replicates) +
                     " random samples), more than the limit of " + count_text(limits.max_samples) +
                     "; lower the axes' n or [random] samples, or raise the limit with --max-samples");
  const SimulationOptions& sim = d.base.sim;
  const bool rk4 = sim.method == Method::rk4;
  const double t_end = design_range(d, "t_end", sim.t_end).second;
  const double step = rk4 ? design_range(d, "dt", sim.dt_fixed).first : design_range(d, "h_max", sim.control.h_max).first;
  const std::string step_name = rk4 ? "dt" : "h_max";
  const std::string per = rk4 ? "rk4, t_end/dt" : std::string(method_name(sim.method)) + ", t_end/h_max";
  auto refuse = [&](const std::string& what, double steps) {
    throw StudyError(what + " with " + step_name + " = " + io::format_number(step) + " s: " + (rk4 ? "" : "at least ") +
                     count_text(steps) + " integration steps (" + per + "), more than the limit of " +
                     count_text(limits.max_steps) + " per sample; lower it, or raise the limit with --max-steps");
  };
  if (!(step > 0)) return;  // a draw of no step is the sample's own error (bad_input)
  if (const double steps = std::ceil(t_end / step); !(steps <= limits.max_steps))
    refuse("a sample's run of t_end = " + io::format_number(t_end) + " s", steps);
  if (d.evaluate.stability && d.evaluate.equilibrium == EquilibriumSource::simulation)
    if (const double steps = std::ceil(d.evaluate.settle_time / step); !(steps <= limits.max_steps))
      refuse("[evaluate] settle_time = " + io::format_number(d.evaluate.settle_time) + " s (a sample's settling run)",
             steps);
}

void check_samples_file(const fs::path& file, const std::string& remedy) {
  if (const auto why = io::special_file_refusal(file)) throw StudyError(*why + ", not a study's samples.csv; " + remedy);
}

std::int64_t check_sample_row(const StudyDesign& d, std::string_view row, const fs::path& file, long lineno,
                              const std::string& remedy) {
  if (!row.empty() && row.back() == '\n') row.remove_suffix(1);
  const std::string at = file.string() + ":" + std::to_string(lineno) + ": ";
  const std::int64_t n = d.sample_count();
  const std::int64_t i = samples_csv_index(row);
  if (i < 0 || i >= n)
    throw StudyError(at + "not a row of this design (sample " + (i < 0 ? std::string("?") : std::to_string(i)) +
                     " of 0.." + std::to_string(n - 1) + "); " + remedy);
  const std::vector<std::string> f = io::split_csv_line(row);
  if (f.size() != header_fields(d))
    throw StudyError(at + "sample " + std::to_string(i) + " has " + std::to_string(f.size()) + " fields, the header " +
                     std::to_string(header_fields(d)) + "; " + remedy);
  SampleInputs in;
  sample_inputs(d, i, in);
  const std::vector<std::string> names = d.input_names();
  for (std::size_t k = 0; k < names.size(); ++k) {
    const double v = in.values[k];
    const std::string want = std::isfinite(v) ? io::format_number(v) : std::string();
    if (f[1 + k] != want)
      throw StudyError(at + "sample " + std::to_string(i) + " has " + names[k] + " = " + io::shown(f[1 + k]) +
                       ", but the design gives it " + (want.empty() ? "none" : want) +
                       ": a row of another design; " + remedy);
  }
  // The results: each column's field of the kind the run writes.
  std::size_t k = 1 + names.size();
  for (const SampleColumn& c : sample_columns()) {
    if (!has_sample_column(d, c)) continue;
    const std::string why = sample_field_refusal(c, f[k], in);
    if (!why.empty())
      throw StudyError(at + "sample " + std::to_string(i) + ", column " + std::string(c.name) + " = '" +
                       io::shown(f[k]) + "': " + why + "; " + remedy);
    ++k;
  }
  return i;
}

}  // namespace softpinch::studies
