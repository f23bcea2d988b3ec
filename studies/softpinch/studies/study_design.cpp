#include "softpinch/studies/study_design.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "softpinch/enum_names.hpp"
#include "softpinch/io/input_text.hpp"
#include "softpinch/io/toml_text.hpp"
#include "softpinch/io/json_output.hpp"
#include "softpinch/studies/sample_columns.hpp"
#include "softpinch/studies/sensitivity_study.hpp"
#include "softpinch/studies/study_checks.hpp"

#ifndef SOFTPINCH_SOURCE_STUDY_DIR
#define SOFTPINCH_SOURCE_STUDY_DIR ""
#endif
#ifndef SOFTPINCH_INSTALL_STUDY_DIR
#define SOFTPINCH_INSTALL_STUDY_DIR ""
#endif
#ifndef SOFTPINCH_VERSION
#define SOFTPINCH_VERSION "unknown"
#endif

namespace softpinch::studies {

namespace {

std::string join(const std::vector<std::string>& items, std::string_view sep) {
  std::string out;
  for (size_t i = 0; i < items.size(); ++i) out += (i ? std::string(sep) : std::string()) + items[i];
  return out;
}

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// The key of grid point g's random design.
std::uint64_t grid_seed(std::uint64_t seed, std::int64_t g) {
  return splitmix64(seed ^ splitmix64(static_cast<std::uint64_t>(g) + 1));
}

// Reads one study file; `where` prefixes every message ("spin_map.toml: ").
class Reader {
 public:
  explicit Reader(std::string where) : where_(std::move(where)) {}

  StudyError error(const std::string& what) const { return StudyError(where_ + what); }

  void only_keys(const toml::table& t, const std::string& table, std::initializer_list<std::string_view> allowed) const {
    for (auto&& [k, v] : t) {
      if (std::find(allowed.begin(), allowed.end(), k.str()) != allowed.end()) continue;
      std::vector<std::string> names(allowed.begin(), allowed.end());
      throw error("unknown key '" + std::string(k.str()) + "' in " + table + "; allowed are " + join(names, ", "));
    }
  }

  double real(const toml::table& t, const std::string& table, std::string_view key, double fallback,
              const char* allowed, bool (*ok)(double)) const {
    const toml::node* n = t.get(key);
    if (!n) return fallback;
    if (!(n->is_floating_point() || n->is_integer()))
      throw error(table + " " + std::string(key) + " = " + io::toml_text(*n) + ": allowed is " + allowed);
    const double v = *n->value<double>();
    if (!std::isfinite(v) || !ok(v))
      throw error(table + " " + std::string(key) + " = " + io::format_number(v) + ": allowed is " + allowed);
    return v;
  }

  std::int64_t integer(const toml::table& t, const std::string& table, std::string_view key, std::int64_t fallback,
                       std::int64_t lo, std::int64_t hi) const {
    const toml::node* n = t.get(key);
    if (!n) return fallback;
    const std::string allowed = "an integer from " + std::to_string(lo) + " to " + std::to_string(hi);
    if (!n->is_integer()) throw error(table + " " + std::string(key) + " = " + io::toml_text(*n) + ": allowed is " + allowed);
    const std::int64_t v = *n->value<std::int64_t>();
    if (v < lo || v > hi) throw error(table + " " + std::string(key) + " = " + std::to_string(v) + ": allowed is " + allowed);
    return v;
  }

  std::string choice(const toml::table& t, const std::string& table, std::string_view key, std::string fallback,
                     const std::vector<std::string>& choices) const {
    const toml::node* n = t.get(key);
    if (!n) return fallback;
    const std::string allowed = "one of \"" + join(choices, "\", \"") + "\"";
    if (!n->is_string()) throw error(table + " " + std::string(key) + " = " + io::toml_text(*n) + ": allowed is " + allowed);
    const std::string v = *n->value<std::string>();
    if (std::find(choices.begin(), choices.end(), v) == choices.end())
      throw error(table + " " + std::string(key) + " = \"" + v + "\": allowed is " + allowed);
    return v;
  }

  bool boolean(const toml::table& t, const std::string& table, std::string_view key, bool fallback) const {
    const toml::node* n = t.get(key);
    if (!n) return fallback;
    if (!n->is_boolean()) throw error(table + " " + std::string(key) + " = " + io::toml_text(*n) + ": allowed is true or false");
    return *n->value<bool>();
  }

  std::vector<std::string> strings(const toml::table& t, const std::string& table, std::string_view key) const {
    std::vector<std::string> out;
    const toml::node* n = t.get(key);
    if (!n) return out;
    const toml::array* a = n->as_array();
    if (!a) throw error(table + " " + std::string(key) + " = " + io::toml_text(*n) + ": allowed is an array of names");
    for (const toml::node& e : *a) {
      if (!e.is_string()) throw error(table + " " + std::string(key) + ": element " + io::toml_text(e) + " is not a name");
      out.push_back(*e.value<std::string>());
    }
    return out;
  }

  // A real-valued setting a study may vary.
  const io::Setting& variable(const std::string& table, const std::string& name) const {
    const io::Setting* st = io::find_setting(name);
    if (!st) throw error(table + " name = \"" + name + "\": unknown setting; `softpinch parameters` lists them");
    if (!(st->kind == io::SettingKind::Real || st->kind == io::SettingKind::RealOrDesired))
      throw error(table + " name = \"" + name + "\": not a number setting; allowed are the real-valued settings");
    return *st;
  }

  // Checks that NAME (and its ties) accept v in the base scenario.
  void check_value(const io::Scenario& base, const std::string& table, const std::vector<std::string>& names,
                   double v) const {
    for (const auto& n : names) {
      io::Scenario tmp = base;
      try {
        io::apply_setting(tmp, n + "=" + io::format_number(v));
      } catch (const io::ScenarioError&) {
        const io::Setting* st = io::find_setting(n);
        throw error(table + " " + n + " takes the value " + io::format_number(v) + ": allowed is " +
                    std::string(bound_text(st ? st->bound : Bound::Any)));
      }
    }
  }

 private:
  std::string where_;
};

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

GridAxis read_axis(const Reader& rd, const toml::table& t, const io::Scenario& base, int index) {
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

RandomInput read_random_input(const Reader& rd, const toml::table& t, const io::Scenario& base, int index,
                              const std::string& kind = "[[random.input]]") {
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

void read_evaluate(const Reader& rd, const toml::table& t, StudyDesign& d) {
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

void read_maps(const Reader& rd, const toml::table& t, StudyDesign& d) {
  const std::string table = "[maps]";
  rd.only_keys(t, table, {"metric", "scatter"});
  d.maps.metric = rd.choice(t, table, "metric", d.maps.metric, numeric_sample_columns());
  d.maps.scatter = rd.strings(t, table, "scatter");
}

}  // namespace

constexpr Named<AxisScale> kAxisScaleNames[] = {
    {AxisScale::list, "list"}, {AxisScale::lin, "lin"}, {AxisScale::log, "log"}};

std::string_view axis_scale_name(AxisScale s) { return name_in(kAxisScaleNames, s, "list"); }

constexpr Named<Distribution> kDistributionNames[] = {
    {Distribution::uniform, "uniform"}, {Distribution::log_uniform, "log-uniform"}, {Distribution::normal, "normal"}};

std::string_view distribution_name(Distribution d) { return name_in(kDistributionNames, d, "uniform"); }

constexpr Named<EquilibriumSource> kEquilibriumSourceNames[] = {
    {EquilibriumSource::simulation, "simulation"}, {EquilibriumSource::ipopt, "ipopt"},
    {EquilibriumSource::nlopt, "nlopt"}};

std::string_view equilibrium_source_name(EquilibriumSource s) { return name_in(kEquilibriumSourceNames, s, "simulation"); }

double RandomInput::value(double u) const {
  switch (distribution) {
    case Distribution::uniform: return a + (b - a) * u;
    case Distribution::log_uniform: return std::exp(std::log(a) + (std::log(b) - std::log(a)) * u);
    case Distribution::normal: return a + b * normal_quantile(u);
  }
  return a;
}

std::int64_t StudyDesign::grid_points() const {
  std::int64_t g = 1;
  for (const auto& ax : axes) g *= static_cast<std::int64_t>(ax.values.size());
  return g;
}

std::vector<std::string> StudyDesign::input_names() const {
  std::vector<std::string> out;
  for (const auto& ax : axes) out.push_back(ax.name);
  for (const auto& in : random) out.push_back(in.name);
  for (const auto& in : sensitivity.inputs) out.push_back(in.name);
  return out;
}

std::filesystem::path study_directory() {
  return io::shipped_directory("SOFTPINCH_STUDY_DIR", SOFTPINCH_SOURCE_STUDY_DIR, SOFTPINCH_INSTALL_STUDY_DIR);
}

std::string toolkit_version() { return SOFTPINCH_VERSION; }

namespace {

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
  if (!std::filesystem::is_regular_file(path)) throw StudyError("study file '" + path.string() + "' does not exist");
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
void read_base_scenario(const Reader& rd, const toml::table& root, const std::filesystem::path& path,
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
      std::string text;
      if (v.is_string()) text = *v.value<std::string>();
      else if (v.is_boolean()) text = *v.value<bool>() ? "true" : "false";
      else if (v.is_integer() || v.is_floating_point()) text = io::format_number(*v.value<double>());
      else throw rd.error("[set] " + std::string(k.str()) + " = " + io::toml_text(v) + ": allowed is a number, string or boolean");
      try {
        io::apply_setting(d.base, std::string(k.str()) + "=" + text);
      } catch (const io::ScenarioError& e) {
        throw rd.error(std::string("[set] ") + e.what());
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

void read_axes(const Reader& rd, const toml::table& root, StudyDesign& d) {
  const toml::node* n = root.get("axis");
  if (!n) return;
  const toml::array* a = n->as_array();
  if (!a || !a->is_array_of_tables()) throw rd.error("axis must be written as [[axis]] tables");
  int i = 0;
  for (const toml::node& e : *a) d.axes.push_back(read_axis(rd, *e.as_table(), d.base, i++));
}

void read_random(const Reader& rd, const toml::table& root, StudyDesign& d) {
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
void check_varied_once(const Reader& rd, const StudyDesign& d) {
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
void read_evaluate_and_maps(const Reader& rd, const toml::table& root, StudyDesign& d) {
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

// ---- [sensitivity] (docs/studies.md, "Sensitivity analysis") --------------------------

// One [[sensitivity.input]]: a [[random.input]], or the dummy (dummy = true), which names no
// setting and is uniform on (low, high), (0, 1) unless given.
RandomInput read_sensitivity_input(const Reader& rd, const toml::table& t, const io::Scenario& base, int index,
                                   bool morris, bool& dummy) {
  const std::string kind = "[[sensitivity.input]]";
  dummy = false;
  if (const toml::node* n = t.get("dummy")) {
    if (!n->is_boolean()) throw rd.error(kind + " #" + std::to_string(index + 1) + " dummy = " + io::toml_text(*n) +
                                         ": allowed is true or false");
    dummy = *n->value<bool>();
  }
  toml::table rest = t;
  rest.erase("dummy");
  if (!dummy) {
    RandomInput in = read_random_input(rd, rest, base, index, kind);
    const std::string table = kind + " " + in.name;
    if (morris && in.distribution == Distribution::normal)
      throw rd.error(table + " distribution = \"normal\": a Morris grid needs ends; allowed are \"uniform\" and "
                     "\"log-uniform\"");
    // A Morris grid takes the ends themselves.
    std::vector<std::string> names = {in.name};
    names.insert(names.end(), in.tied.begin(), in.tied.end());
    if (morris) rd.check_value(base, table, names, in.a);
    return in;
  }
  rd.only_keys(rest, kind + " #" + std::to_string(index + 1), {"name", "low", "high"});
  const toml::node* nn = rest.get("name");
  if (!nn || !nn->is_string()) throw rd.error(kind + " #" + std::to_string(index + 1) + ": needs name = \"NAME\"");
  RandomInput in;
  in.name = *nn->value<std::string>();
  const std::string table = kind + " " + in.name;
  if (io::find_setting(in.name))
    throw rd.error(table + " dummy = true: '" + in.name + "' is a setting, and a dummy varies none; allowed is a name "
                   "that is no setting (e.g. \"dummy\")");
  if (in.name == "sample" || find_sample_column(in.name) || in.name.empty() ||
      in.name.find_first_of(",\"\n ") != std::string::npos)
    throw rd.error(table + " dummy = true: '" + in.name + "' is a column of samples.csv or not a plain name; allowed "
                   "is another name (e.g. \"dummy\")");
  auto any = [](double) { return true; };
  in.a = rd.real(rest, table, "low", 0, "a finite number", any);
  in.b = rd.real(rest, table, "high", 1, "a finite number", any);
  if (!(in.a < in.b))
    throw rd.error(table + " low = " + io::format_number(in.a) + ", high = " + io::format_number(in.b) +
                   ": allowed is low < high");
  return in;  // uniform on (low, high), (0, 1) unless given
}

void read_sensitivity(const Reader& rd, const toml::table& root, StudyDesign& d) {
  const toml::node* n = root.get("sensitivity");
  if (!n) return;
  const toml::table* t = n->as_table();
  if (!t) throw rd.error("sensitivity must be a table [sensitivity]");
  const std::string table = "[sensitivity]";
  if (!d.axes.empty() || !d.random.empty())
    throw rd.error(table + " with " + (d.axes.empty() ? "[random]" : "[[axis]]") +
                   ": a sensitivity study varies its own inputs only; allowed is [sensitivity] alone (fix the other "
                   "settings with [set], or run the grid as a study of its own)");
  rd.only_keys(*t, table, {"method", "samples", "levels", "seed", "outputs", "bootstrap", "confidence", "input"});
  SensitivitySpec& s = d.sensitivity;
  if (!t->contains("method")) throw rd.error(table + " needs method = \"sobol\" or \"morris\"");
  s.method = rd.choice(*t, table, "method", "sobol", {"sobol", "morris"}) == "morris" ? SensitivityMethod::morris
                                                                                       : SensitivityMethod::sobol;
  const bool morris = s.method == SensitivityMethod::morris;
  if (!t->contains("samples"))
    throw rd.error(table + " needs samples = N (" + (morris ? "Morris trajectories" : "Sobol' base rows") + ")");
  s.samples = rd.integer(*t, table, "samples", 2, 2, 100000000);
  if (!t->contains("seed")) throw rd.error(table + " needs seed = S (an integer >= 0; the outputs record it)");
  s.seed = static_cast<std::uint64_t>(rd.integer(*t, table, "seed", 0, 0, INT64_MAX));
  if (morris) {
    s.levels = static_cast<int>(rd.integer(*t, table, "levels", 4, 2, 1000));
    if (s.levels % 2 != 0)
      throw rd.error(table + " levels = " + std::to_string(s.levels) +
                     ": allowed is an even number from 2 to 1000 (so that the step p / (2(p - 1)) lands on the grid)");
  } else if (t->contains("levels")) {
    throw rd.error(table + " levels: only method = \"morris\" has levels");
  }
  s.bootstrap = rd.integer(*t, table, "bootstrap", s.bootstrap, 0, 100000);
  s.confidence = rd.real(*t, table, "confidence", s.confidence, "a number in (0, 1)",
                         [](double v) { return v > 0 && v < 1; });
  s.outputs = rd.strings(*t, table, "outputs");
  if (s.outputs.empty())
    throw rd.error(table + " needs outputs = [\"held\", ...] (numeric columns of samples.csv, or \"held\")");

  const toml::node* in = t->get("input");
  const toml::array* a = in ? in->as_array() : nullptr;
  if (!a || a->empty() || !a->is_array_of_tables())
    throw rd.error(table + " needs at least one [[sensitivity.input]] table");
  std::set<std::string> names;
  int i = 0;
  for (const toml::node& e : *a) {
    bool dummy = false;
    RandomInput input = read_sensitivity_input(rd, *e.as_table(), d.base, i, morris, dummy);
    std::vector<std::string> claimed = {input.name};
    claimed.insert(claimed.end(), input.tied.begin(), input.tied.end());
    for (const auto& c : claimed)
      if (!names.insert(c).second)
        throw rd.error("[[sensitivity.input]] " + input.name + ": '" + c +
                       "' is varied twice; allowed is each setting (and name) once");
    if (dummy) {
      if (s.dummy >= 0)
        throw rd.error("[[sensitivity.input]] " + input.name + " dummy = true: '" + s.inputs[static_cast<size_t>(s.dummy)].name +
                       "' is the dummy already; allowed is one dummy");
      s.dummy = i;
    }
    s.inputs.push_back(std::move(input));
    ++i;
  }
  const int inputs = static_cast<int>(s.inputs.size());
  if (!morris && inputs > kMaxSobolSensitivityInputs)
    throw rd.error(table + " method = \"sobol\" with " + std::to_string(inputs) + " inputs: allowed is at most " +
                   std::to_string(kMaxSobolSensitivityInputs) + " (A and B take 2d of the " +
                   std::to_string(kMaxSobolDimensions) + " Sobol' coordinates)");
  if (!morris && !is_power_of_two(static_cast<std::uint64_t>(s.samples)))
    d.warnings.push_back(table + " samples = " + std::to_string(s.samples) +
                         " is not a power of 2: Sobol' base rows are balanced only at powers of 2");
  if (s.runs() > 1000000000)
    throw rd.error(table + " samples = " + std::to_string(s.samples) + " gives " + std::to_string(s.runs()) +
                   " runs; allowed is at most 1e9");
  d.replicates = s.runs();  // one grid point of every run
}

// The outputs name numeric columns of this design's samples.csv, or held.
void check_sensitivity_outputs(const Reader& rd, const StudyDesign& d) {
  std::set<std::string> seen;
  for (const auto& o : d.sensitivity.outputs) {
    const std::string table = "[sensitivity] outputs: \"" + o + "\"";
    if (!seen.insert(o).second) throw rd.error(table + " is given twice; allowed is each output once");
    if (o == "held") continue;
    const SampleColumn* c = find_sample_column(o);
    std::string allowed = "held";
    for (const auto& n : numeric_sample_columns()) {
      const SampleColumn* nc = find_sample_column(n);
      if (d.evaluate.stability || !nc->with_stability) allowed += ", " + n;
    }
    if (!c) throw rd.error(table + " is not a column of samples.csv; allowed are " + allowed);
    if (c->kind != ColumnKind::number) throw rd.error(table + " is not a numeric column; allowed are " + allowed);
    if (c->with_stability && !d.evaluate.stability)
      throw rd.error(table + " needs [evaluate] stability = true; allowed are " + allowed);
  }
}

void check_sample_count(const Reader& rd, const StudyDesign& d) {
  constexpr std::int64_t kMaxSamples = 1000000000;
  if (d.grid_points() > kMaxSamples || d.sample_count() > kMaxSamples || d.sample_count() / d.replicates != d.grid_points())
    throw rd.error("the design has more than 1e9 samples; allowed is at most 1e9");
}

}  // namespace

StudyDesign load_study(const std::string& name_or_path, const std::vector<std::string>& sets) {
  const std::filesystem::path path = study_file_path(name_or_path);
  const toml::table root = parse_study_file(path);
  const Reader rd(path.filename().string() + ": ");
  rd.only_keys(root, "the file", {"scenario", "set", "axis", "random", "sensitivity", "evaluate", "maps"});

  StudyDesign d;
  d.name = path.stem().string();
  d.source = path;
  d.description = leading_comment(path);
  read_base_scenario(rd, root, path, sets, d);
  read_axes(rd, root, d);
  read_random(rd, root, d);
  read_sensitivity(rd, root, d);
  check_varied_once(rd, d);
  read_evaluate_and_maps(rd, root, d);
  check_sensitivity_outputs(rd, d);
  check_sample_count(rd, d);
  check_study_design(d, sets, path.filename().string() + ": ");
  return d;
}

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

std::string design_hash(const StudyDesign& d) {
  nlohmann::json j = design_json(d);
  j.erase("study");  // a renamed copy of the same design is the same study
  // What is estimated from the rows is not what makes them: more resamples, another
  // confidence or other outputs reuse the rows (--plot-only recomputes).
  if (j.contains("sensitivity"))
    for (const char* key : {"outputs", "bootstrap", "confidence"}) j["sensitivity"].erase(key);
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

std::vector<double> grid_values(const StudyDesign& d, std::int64_t g) {
  std::vector<double> out(d.axes.size());
  for (size_t a = d.axes.size(); a-- > 0;) {
    const auto n = static_cast<std::int64_t>(d.axes[a].values.size());
    out[a] = d.axes[a].values[static_cast<size_t>(g % n)];
    g /= n;
  }
  return out;
}

void sample_inputs(const StudyDesign& d, std::int64_t i, SampleInputs& out) {
  out.index = i;
  out.grid_point = i / d.replicates;
  out.replicate = i % d.replicates;
  out.values = grid_values(d, out.grid_point);
  const std::uint64_t key = grid_seed(d.seed, out.grid_point);
  for (size_t k = 0; k < d.random.size(); ++k) {
    const double u = design_coordinate(d.method, key, static_cast<std::uint64_t>(out.replicate),
                                       static_cast<std::uint64_t>(d.replicates), static_cast<int>(k));
    out.values.push_back(d.random[k].value(u));
  }
  if (d.sensitivity.active()) sensitivity_sample_inputs(d, i, out);
}

io::Scenario sample_scenario(const StudyDesign& d, const SampleInputs& in) {
  io::Scenario s = d.base;
  auto set_all = [&](const std::string& name, const std::vector<std::string>& tied, double v) {
    const std::string text = io::format_number(v);
    io::apply_setting(s, name + "=" + text);
    for (const auto& t : tied) io::apply_setting(s, t + "=" + text);
  };
  size_t k = 0;
  for (const auto& ax : d.axes) set_all(ax.name, ax.tied, in.values[k++]);
  for (const auto& r : d.random) set_all(r.name, r.tied, in.values[k++]);
  for (size_t m = 0; m < d.sensitivity.inputs.size(); ++m, ++k)
    if (static_cast<int>(m) != d.sensitivity.dummy)
      set_all(d.sensitivity.inputs[m].name, d.sensitivity.inputs[m].tied, in.values[k]);
  return s;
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
