// The study file's reader: a TOML study file and the command's --set into a StudyDesign,
// every key checked (docs/studies.md). The [sensitivity] table is study_file_sensitivity.cpp's.
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>

#include "softpinch/io/input_text.hpp"
#include "softpinch/io/scenario_toml.hpp"
#include "softpinch/studies/sample_columns.hpp"
#include "softpinch/studies/study_checks.hpp"
#include "softpinch/studies/study_design.hpp"
#include "softpinch/studies/study_file_internal.hpp"

#ifndef SOFTPINCH_SOURCE_STUDY_DIR
#define SOFTPINCH_SOURCE_STUDY_DIR ""
#endif
#ifndef SOFTPINCH_INSTALL_STUDY_DIR
#define SOFTPINCH_INSTALL_STUDY_DIR ""
#endif

namespace softpinch::studies {

namespace detail {

RandomInput read_random_input(const StudyFileReader& rd, const toml::table& t, const io::Scenario& base, int index,
                              const std::string& kind) {
  std::string table = kind + " #" + std::to_string(index + 1);
  rd.only_keys(t, table, {"name", "distribution", "low", "high", "mean", "sd", "tied"});
  const toml::node* nn = t.get("name");
  if (!nn || !nn->is_string()) throw rd.error(table + ": needs name = \"SETTING\"");
  RandomInput in;
  in.name = *nn->value<std::string>();
  table = kind + " " + in.name;
  rd.variable(table, in.name);
  in.tied = rd.strings(t, table, "tied");
  for (const auto& n : in.tied) rd.variable(table + " tied", n);
  const std::string dist = rd.choice(t, table, "distribution", "uniform", {"uniform", "log-uniform", "normal"});
  auto any = [](double) { return true; };
  std::vector<std::string> names = {in.name};
  names.insert(names.end(), in.tied.begin(), in.tied.end());
  if (dist == "normal") {
    in.distribution = Distribution::normal;
    if (t.contains("low") || t.contains("high")) throw rd.error(table + ": a normal input takes mean and sd, not low/high");
    if (!t.contains("mean") || !t.contains("sd")) throw rd.error(table + ": a normal input needs mean and sd");
    in.a = rd.real(t, table, "mean", 0, "a finite number", any);
    in.b = rd.real(t, table, "sd", 1, "a finite number > 0", [](double v) { return v > 0; });
    rd.check_value(base, table, names, in.a);
  } else {
    in.distribution = dist == "log-uniform" ? Distribution::log_uniform : Distribution::uniform;
    if (t.contains("mean") || t.contains("sd")) throw rd.error(table + ": a " + dist + " input takes low and high");
    if (!t.contains("low") || !t.contains("high")) throw rd.error(table + ": a " + dist + " input needs low and high");
    in.a = rd.real(t, table, "low", 0, "a finite number", any);
    in.b = rd.real(t, table, "high", 1, "a finite number", any);
    if (!(in.a < in.b))
      throw rd.error(table + " low = " + io::format_number(in.a) + ", high = " + io::format_number(in.b) + ": allowed is low < high");
    if (in.distribution == Distribution::log_uniform && !(in.a > 0))
      throw rd.error(table + " low = " + io::format_number(in.a) + ": a log-uniform input needs low > 0");
    // Draws lie strictly inside (low, high): an open end at a bound of the setting is fine.
    rd.check_value(base, table, names, in.b);
    rd.check_value(base, table, names, in.value(0.5));
    if (in.a != 0) rd.check_value(base, table, names, in.a);
  }
  return in;
}

}  // namespace detail

namespace {

using detail::join;
using detail::StudyFileReader;

std::string leading_comment(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::string line, out;
  while (std::getline(in, line)) {
    if (line.rfind("#", 0) != 0) break;
    std::string text = line.substr(1);
    if (!text.empty() && text[0] == ' ') text.erase(0, 1);
    out += (out.empty() ? "" : "\n") + text;
  }
  return out;
}

GridAxis read_axis(const StudyFileReader& rd, const toml::table& t, const io::Scenario& base, int index) {
  std::string table = "[[axis]] #" + std::to_string(index + 1);
  rd.only_keys(t, table, {"name", "values", "from", "to", "n", "scale", "tied"});
  const toml::node* nn = t.get("name");
  if (!nn || !nn->is_string()) throw rd.error(table + ": needs name = \"SETTING\"");
  GridAxis ax;
  ax.name = *nn->value<std::string>();
  table = "[[axis]] " + ax.name;
  rd.variable(table, ax.name);
  ax.tied = rd.strings(t, table, "tied");
  for (const auto& n : ax.tied) rd.variable(table + " tied", n);

  std::vector<double> values;
  if (const toml::node* v = t.get("values")) {
    const toml::array* a = v->as_array();
    if (!a || a->empty()) throw rd.error(table + " values = " + io::toml_text(*v) + ": allowed is a non-empty array of numbers");
    for (const toml::node& e : *a) {
      if (!(e.is_floating_point() || e.is_integer()) || !std::isfinite(*e.value<double>()))
        throw rd.error(table + " values: element " + io::toml_text(e) + " is not a finite number");
      values.push_back(*e.value<double>());
    }
  }
  const bool has_range = t.contains("from") || t.contains("to") || t.contains("n");
  if (has_range) {
    if (!(t.contains("from") && t.contains("to") && t.contains("n")))
      throw rd.error(table + ": a range needs all of from, to and n");
    auto any = [](double) { return true; };
    const double from = rd.real(t, table, "from", 0, "a finite number", any);
    const double to = rd.real(t, table, "to", 0, "a finite number", any);
    const std::int64_t n = rd.integer(t, table, "n", 0, 1, 1000000);
    const std::string scale = rd.choice(t, table, "scale", "lin", {"lin", "log"});
    ax.scale = scale == "log" ? AxisScale::log : AxisScale::lin;
    if (ax.scale == AxisScale::log && !(from > 0 && to > 0))
      throw rd.error(table + " from = " + io::format_number(from) + ", to = " + io::format_number(to) +
                     ": a log scale needs from > 0 and to > 0 (add 0 with values = [0.0])");
    if (n == 1 && from != to) throw rd.error(table + " n = 1: from and to must then be equal");
    for (std::int64_t k = 0; k < n; ++k) {
      // Weighted sums of the end points (decimal exponents for log), exact at whole decades.
      const double a = n == 1 ? 1.0 : static_cast<double>(n - 1 - k), b = static_cast<double>(k);
      const double m = n == 1 ? 1.0 : static_cast<double>(n - 1);
      double v = ax.scale == AxisScale::log ? std::pow(10.0, (a * std::log10(from) + b * std::log10(to)) / m)
                                            : (a * from + b * to) / m;
      // To 15 significant digits, so that a decade lands on 1e-4 rather than
      // 1.0000000000000002e-4 and a listed value it meets is the same number.
      v = std::strtod(io::format_digits(v, 15).c_str(), nullptr);
      if (k == 0) v = from;
      if (k == n - 1) v = to;
      values.push_back(v);
    }
  } else if (t.contains("scale")) {
    throw rd.error(table + ": scale needs a range (from, to, n)");
  }
  if (values.empty()) throw rd.error(table + ": needs values = [...] or from, to and n");
  std::sort(values.begin(), values.end());
  values.erase(std::unique(values.begin(), values.end()), values.end());
  std::vector<std::string> names = {ax.name};
  names.insert(names.end(), ax.tied.begin(), ax.tied.end());
  for (double v : values) rd.check_value(base, table, names, v);
  ax.values = std::move(values);
  return ax;
}


void read_evaluate(const StudyFileReader& rd, const toml::table& t, StudyDesign& d) {
  const std::string table = "[evaluate]";
  rd.only_keys(t, table, {"stability", "equilibrium", "settle_c_phi", "settle_time", "settled_joint_rate",
                          "spin_sample_spacing"});
  EvaluationSpec& e = d.evaluate;
  e.stability = rd.boolean(t, table, "stability", e.stability);
  const std::string src = rd.choice(t, table, "equilibrium", "simulation", {"simulation", "ipopt", "nlopt"});
  e.equilibrium = src == "ipopt" ? EquilibriumSource::ipopt
                  : src == "nlopt" ? EquilibriumSource::nlopt
                                   : EquilibriumSource::simulation;
  auto positive = [](double v) { return v > 0; };
  e.settle_c_phi = rd.real(t, table, "settle_c_phi", e.settle_c_phi, "a number > 0 [N m s]", positive);
  e.settle_time = rd.real(t, table, "settle_time", e.settle_time, "a number of seconds > 0", positive);
  e.settled_joint_rate = rd.real(t, table, "settled_joint_rate", e.settled_joint_rate, "a number > 0 [rad/s]", positive);
  e.spin_sample_spacing =
      rd.real(t, table, "spin_sample_spacing", e.spin_sample_spacing, "a number of seconds > 0", positive);
  // Keys of the equilibrium's search, which a study without it would accept and ignore.
  for (const char* key : {"equilibrium", "settle_c_phi", "settle_time", "settled_joint_rate"}) {
    const bool settling = std::string_view(key) != "equilibrium";
    if (t.contains(key) && (!e.stability || (settling && e.equilibrium != EquilibriumSource::simulation)))
      throw rd.error(table + " " + key + ": used only with stability = true" +
                     (settling ? std::string(" and equilibrium = \"simulation\"") : std::string()) + "; remove it");
  }
  if (e.spin_sample_spacing > d.base.sim.t_end)
    throw rd.error(table + " spin_sample_spacing = " + io::format_number(e.spin_sample_spacing) +
                   ": allowed is at most the run's t_end = " + io::format_number(d.base.sim.t_end));
  if (d.base.sim.t_end / e.spin_sample_spacing > 1e7)
    throw rd.error(table + " spin_sample_spacing = " + io::format_number(e.spin_sample_spacing) + ": more than 1e7 spin samples "
                   "per run (t_end = " + io::format_number(d.base.sim.t_end) + " s); allowed is t_end / spacing <= 1e7");
}

void read_maps(const StudyFileReader& rd, const toml::table& t, StudyDesign& d) {
  const std::string table = "[maps]";
  rd.only_keys(t, table, {"metric", "scatter"});
  d.maps.metric = rd.choice(t, table, "metric", d.maps.metric, numeric_sample_columns());
  d.maps.scatter = rd.strings(t, table, "scatter");
}

// The study file NAME_OR_PATH names: a path, or a name of the study folder's NAME.toml.
std::filesystem::path study_file_path(const std::string& name_or_path) {
  const io::ShippedFile file = io::shipped_file(name_or_path, study_directory());
  if (file.folder)
    throw StudyError("study '" + io::shown(name_or_path, 120) + "' is a folder; allowed is a shipped study (" +
                     io::shipped_file("", study_directory()).names + ") or a .toml file");
  if (!file.found)
    throw StudyError("study '" + name_or_path + "' not found; allowed are " +
                     (file.names.empty() ? std::string() : file.names + " or ") + "a path to a .toml file");
  const std::filesystem::path& path = file.path;
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw StudyError("study file '" + path.string() + "' does not exist");
  // A FIFO (<(...)) would be read once: merge and --plot-only read the file again.
  if (!std::filesystem::is_regular_file(path, ec))
    throw StudyError("study file '" + io::shown(path.string(), 120) + "' is not a regular file (a FIFO such as "
                     "<(...), a device or a socket); allowed is a .toml file, which merge and --plot-only read again");
  return path;
}

toml::table parse_study_file(const std::filesystem::path& path) {
  try {
    return toml::parse_file(path.string());
  } catch (const toml::parse_error& e) {
    throw StudyError(path.string() + ":" + std::to_string(e.source().begin.line) + ":" +
                     std::to_string(e.source().begin.column) + ": " + std::string(e.description()));
  }
}

// The base scenario: scenario = NAME (paper unless given), then the file's [set], then the
// command's --set, validated together.
void read_base_scenario(const StudyFileReader& rd, const toml::table& root, const std::filesystem::path& path,
                        const std::vector<std::string>& sets, StudyDesign& d) {
  std::string base_name = "paper";
  if (const toml::node* n = root.get("scenario")) {
    if (!n->is_string()) throw rd.error("scenario = " + io::toml_text(*n) + ": allowed is a scenario name or a .toml path");
    base_name = *n->value<std::string>();
  }
  try {
    // A relative scenario path is taken beside the study file.
    const std::filesystem::path beside = path.parent_path() / base_name;
    const bool scenario_is_path = base_name.find('/') != std::string::npos || std::filesystem::path(base_name).has_extension();
    d.base = io::load_scenario(scenario_is_path && std::filesystem::is_regular_file(beside) ? beside.string() : base_name);
  } catch (const io::ScenarioError& e) {
    throw rd.error(std::string("scenario = \"") + base_name + "\": " + e.what());
  }
  if (const toml::node* n = root.get("set")) {
    const toml::table* t = n->as_table();
    if (!t) throw rd.error("set = " + io::toml_text(*n) + ": allowed is a table [set] of NAME = VALUE");
    for (auto&& [k, v] : *t) {
      if (!(v.is_string() || v.is_boolean() || v.is_integer() || v.is_floating_point()))
        throw rd.error("[set] " + std::string(k.str()) + " = " + io::toml_text(v) +
                       ": allowed is a number, a boolean or a choice's string, as in a scenario file");
      try {
        // Read as a scenario file reads it: "3e5" and "true" (strings) are refused.
        io::apply_toml_setting(d.base, k.str(), v, "[set] ");
      } catch (const io::ScenarioError& e) {
        throw rd.error(e.what());
      }
    }
  }
  for (const auto& s : sets) {
    try {
      io::apply_setting(d.base, s);
    } catch (const io::ScenarioError& e) {
      throw StudyError(e.what());
    }
  }
  try {
    io::validate_scenario(d.base);
  } catch (const io::ScenarioError& e) {
    throw rd.error(std::string("the base scenario with the study's settings: ") + e.what());
  }
}

void read_axes(const StudyFileReader& rd, const toml::table& root, StudyDesign& d) {
  const toml::node* n = root.get("axis");
  if (!n) return;
  const toml::array* a = n->as_array();
  if (!a || !a->is_array_of_tables()) throw rd.error("axis must be written as [[axis]] tables");
  int i = 0;
  for (const toml::node& e : *a) d.axes.push_back(read_axis(rd, *e.as_table(), d.base, i++));
}

void read_random(const StudyFileReader& rd, const toml::table& root, StudyDesign& d) {
  const toml::node* n = root.get("random");
  if (!n) return;
  const toml::table* t = n->as_table();
  if (!t) throw rd.error("random must be a table [random]");
  rd.only_keys(*t, "[random]", {"method", "samples", "seed", "input"});
  const std::string method =
      rd.choice(*t, "[random]", "method", "monte-carlo", {"monte-carlo", "latin-hypercube", "sobol"});
  d.method = method == "sobol"             ? DesignMethod::sobol
             : method == "latin-hypercube" ? DesignMethod::latin_hypercube
                                           : DesignMethod::monte_carlo;
  if (!t->contains("samples")) throw rd.error("[random] needs samples = N (random points per grid point)");
  d.replicates = rd.integer(*t, "[random]", "samples", 1, 1, 1000000000);
  if (!t->contains("seed")) throw rd.error("[random] needs seed = S (an integer >= 0; the outputs record it)");
  d.seed = static_cast<std::uint64_t>(rd.integer(*t, "[random]", "seed", 0, 0, INT64_MAX));
  const toml::node* in = t->get("input");
  const toml::array* a = in ? in->as_array() : nullptr;
  if (!a || a->empty() || !a->is_array_of_tables())
    throw rd.error("[random] needs at least one [[random.input]] table");
  int i = 0;
  for (const toml::node& e : *a) d.random.push_back(read_random_input(rd, *e.as_table(), d.base, i++));
  if (d.method == DesignMethod::sobol) {
    if (static_cast<int>(d.random.size()) > kMaxSobolDimensions)
      throw rd.error("[random] method = \"sobol\" with " + std::to_string(d.random.size()) +
                     " inputs: allowed is at most " + std::to_string(kMaxSobolDimensions));
    if (!is_power_of_two(static_cast<std::uint64_t>(d.replicates)))
      d.warnings.push_back("[random] samples = " + std::to_string(d.replicates) +
                           " is not a power of 2: a Sobol design is balanced only at powers of 2");
  }
}

// Each setting is varied by one input only.
void check_varied_once(const StudyFileReader& rd, const StudyDesign& d) {
  std::set<std::string> varied;
  auto claim = [&](const std::string& name) {
    if (!varied.insert(name).second) throw rd.error("setting '" + name + "' is varied by more than one axis, input or tie");
  };
  for (const auto& ax : d.axes) {
    claim(ax.name);
    for (const auto& n : ax.tied) claim(n);
  }
  for (const auto& in : d.random) {
    claim(in.name);
    for (const auto& n : in.tied) claim(n);
  }
}

// [evaluate] (its defaults when the file has none) and [maps].
void read_evaluate_and_maps(const StudyFileReader& rd, const toml::table& root, StudyDesign& d) {
  if (const toml::node* n = root.get("evaluate")) {
    if (!n->as_table()) throw rd.error("evaluate must be a table [evaluate]");
    read_evaluate(rd, *n->as_table(), d);
  } else {
    toml::table empty;
    read_evaluate(rd, empty, d);
  }
  if (const toml::node* n = root.get("maps")) {
    if (!n->as_table()) throw rd.error("maps must be a table [maps]");
    read_maps(rd, *n->as_table(), d);
  }
  if (!d.maps.scatter.empty()) {
    const auto names = d.input_names();
    if (d.maps.scatter.size() != 2) throw rd.error("[maps] scatter: allowed is two input names");
    for (const auto& s : d.maps.scatter)
      if (std::find(names.begin(), names.end(), s) == names.end())
        throw rd.error("[maps] scatter: '" + s + "' is not an input of the study; allowed are " + join(names, ", "));
  }
}
void check_sample_count(const StudyFileReader& rd, const StudyDesign& d) {
  constexpr std::int64_t kMaxSamples = 1000000000;
  if (d.grid_points() > kMaxSamples || d.sample_count() > kMaxSamples || d.sample_count() / d.replicates != d.grid_points())
    throw rd.error("the design has more than 1e9 samples; allowed is at most 1e9");
}

}  // namespace

std::filesystem::path study_directory() {
  return io::shipped_directory("SOFTPINCH_STUDY_DIR", SOFTPINCH_SOURCE_STUDY_DIR, SOFTPINCH_INSTALL_STUDY_DIR);
}

StudyDesign load_study(const std::string& name_or_path, const std::vector<std::string>& sets) {
  const std::filesystem::path path = study_file_path(name_or_path);
  const toml::table root = parse_study_file(path);
  const StudyFileReader rd(path.filename().string() + ": ");
  rd.only_keys(root, "the file", {"scenario", "set", "axis", "random", "sensitivity", "evaluate", "maps"});

  StudyDesign d;
  d.name = path.stem().string();
  d.source = path;
  d.description = leading_comment(path);
  read_base_scenario(rd, root, path, sets, d);
  read_axes(rd, root, d);
  read_random(rd, root, d);
  detail::read_sensitivity(rd, root, d);
  check_varied_once(rd, d);
  read_evaluate_and_maps(rd, root, d);
  detail::check_sensitivity_outputs(rd, d);
  check_sample_count(rd, d);
  check_study_design(d, sets, path.filename().string() + ": ");
  return d;
}

}  // namespace softpinch::studies
