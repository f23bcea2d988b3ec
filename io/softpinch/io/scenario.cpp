#include "softpinch/io/scenario.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "softpinch/desired_compression.hpp"
#include "softpinch/io/input_text.hpp"
#include "softpinch/io/toml_text.hpp"

#ifndef SOFTPINCH_SOURCE_SCENARIO_DIR
#define SOFTPINCH_SOURCE_SCENARIO_DIR ""
#endif
#ifndef SOFTPINCH_INSTALL_SCENARIO_DIR
#define SOFTPINCH_INSTALL_SCENARIO_DIR ""
#endif

namespace softpinch::io {

namespace {

std::string join(const std::vector<std::string_view>& items, std::string_view sep) {
  std::string out;
  for (size_t i = 0; i < items.size(); ++i) {
    if (i) out += sep;
    out += items[i];
  }
  return out;
}

Setting real_setting(std::string_view name, std::string_view table, std::string_view unit, std::string_view doc,
                     Bound bound, std::function<double&(Scenario&)> ref) {
  return Setting{name, table, unit, doc, SettingKind::Real, bound, {},
                 [ref](Scenario& s, const SettingValue& v) { ref(s) = std::get<double>(v); },
                 [ref](const Scenario& s) { return SettingValue(ref(const_cast<Scenario&>(s))); }};
}

std::vector<Setting> build_settings() {
  std::vector<Setting> out;
  for (const ParameterInfo& info : parameter_table()) {
    auto member = info.member;
    out.push_back(real_setting(info.name, info.group, info.unit, info.doc, info.bound,
                               [member](Scenario& s) -> double& { return s.params.*member; }));
  }
  out.push_back(Setting{"gravity_compensation", "controller", "", "add the fingers' own gravity torques to u",
                        SettingKind::Bool, Bound::Any, {},
                        [](Scenario& s, const SettingValue& v) { s.params.gravity_compensation = std::get<bool>(v); },
                        [](const Scenario& s) { return SettingValue(s.params.gravity_compensation); }});
  // Pose inputs of MODEL.md §15.
  auto pose_real = [&](std::string_view name, std::string_view doc, std::function<double&(Scenario&)> ref) {
    out.push_back(real_setting(name, "pose", "m", doc, Bound::Any, std::move(ref)));
  };
  for (int i = 0; i < 3; ++i) {
    static constexpr std::string_view names[] = {"rot0_x", "rot0_y", "rot0_z"};
    out.push_back(real_setting(names[i], "pose", "rad", "rotation vector of R(0), frame components", Bound::Any,
                               [i](Scenario& s) -> double& { return s.pose.rot0[i]; }));
  }
  for (int i = 0; i < 2; ++i) {
    static constexpr std::string_view names[] = {"dx1_0", "dx2_0"};
    out.push_back(Setting{names[i], "pose", "m", "initial tip compression, or \"desired\" for dx_di",
                          SettingKind::RealOrDesired, Bound::Positive, {},
                          [i](Scenario& s, const SettingValue& v) {
                            double& ref = i == 0 ? s.pose.dx1 : s.pose.dx2;
                            ref = std::holds_alternative<double>(v) ? std::get<double>(v) : std::nan("");
                          },
                          [i](const Scenario& s) {
                            const double v = i == 0 ? s.pose.dx1 : s.pose.dx2;
                            return std::isnan(v) ? SettingValue(std::string("desired")) : SettingValue(v);
                          }});
  }
  pose_real("dY0", "Y1(0) - Y2(0)", [](Scenario& s) -> double& { return s.pose.dY; });
  pose_real("dZ0", "Z1(0) - Z2(0)", [](Scenario& s) -> double& { return s.pose.dZ; });
  pose_real("mean_Y0", "(Y1(0) + Y2(0))/2", [](Scenario& s) -> double& { return s.pose.mean_Y; });
  pose_real("mean_Z0", "(Z1(0) + Z2(0))/2", [](Scenario& s) -> double& { return s.pose.mean_Z; });
  // Initial velocities, made consistent with the rolling constraints (pose.hpp).
  out.push_back(real_setting("spin_rate0", "initial_velocity", "rad/s",
                             "object's spin rate about the frame x-axis at t = 0", Bound::Any,
                             [](Scenario& s) -> double& { return s.velocity.spin_rate; }));
  for (int i = 0; i < 3; ++i) {
    static constexpr std::string_view names[] = {"dq11_0", "dq20_0", "dq21_0"};
    out.push_back(real_setting(names[i], "initial_velocity", "rad/s", "joint rate at t = 0", Bound::Any,
                               [i](Scenario& s) -> double& { return s.velocity.joint_rates[i]; }));
  }
  // Run settings.
  out.push_back(real_setting("t_end", "simulation", "s", "end time", Bound::Positive,
                             [](Scenario& s) -> double& { return s.sim.t_end; }));
  out.push_back(real_setting("dt_out", "simulation", "s", "trajectory sample spacing (0: no samples, as a study's runs; simulate refuses 0: its trajectory needs samples)", Bound::NonNegative,
                             [](Scenario& s) -> double& { return s.sim.dt_out; }));
  out.push_back(Setting{"method", "simulation", "", "integrator", SettingKind::Choice, Bound::Any, {"dopri5", "dop853", "rk4", "rodas4", "ros34pw2", "auto"},
                        [](Scenario& s, const SettingValue& v) {
                          const std::string& m = std::get<std::string>(v);
                          s.sim.method = m == "rk4"      ? Method::rk4
                                         : m == "dop853" ? Method::dop853
                                         : m == "rodas4" ? Method::rodas4
                                         : m == "ros34pw2" ? Method::ros34pw2
                                         : m == "auto"   ? Method::automatic
                                                         : Method::dopri5;
                        },
                        [](const Scenario& s) { return SettingValue(std::string(method_name(s.sim.method))); }});
  out.push_back(real_setting("rtol", "simulation", "", "relative tolerance (dopri5, dop853, rodas4, ros34pw2, auto)", Bound::Positive,
                             [](Scenario& s) -> double& { return s.sim.control.rtol; }));
  out.push_back(real_setting("atol", "simulation", "", "absolute tolerance (dopri5, dop853, rodas4, ros34pw2, auto)", Bound::Positive,
                             [](Scenario& s) -> double& { return s.sim.control.atol; }));
  out.push_back(real_setting("h_max", "simulation", "s", "largest step (dopri5, dop853, rodas4, ros34pw2, auto)", Bound::Positive,
                             [](Scenario& s) -> double& { return s.sim.control.h_max; }));
  out.push_back(real_setting("dt", "simulation", "s", "fixed step (rk4)", Bound::Positive,
                             [](Scenario& s) -> double& { return s.sim.dt_fixed; }));
  return out;
}

const std::vector<Setting>& setting_list() {
  static const std::vector<Setting> list = build_settings();
  return list;
}

std::string kind_text(const Setting& st) {
  switch (st.kind) {
    case SettingKind::Real: return std::string(bound_text(st.bound));
    case SettingKind::Bool: return "true or false";
    case SettingKind::Choice: return "one of " + join(st.choices, ", ");
    case SettingKind::RealOrDesired: return "a number > 0 or \"desired\"";
  }
  return "";
}

// Converts and checks one value; `where` prefixes the message (file or --set).
SettingValue convert(const Setting& st, const std::string& where, const std::string& text,
                     const toml::node* node) {
  auto bad = [&](const std::string& value_text) -> ScenarioError {
    return ScenarioError(where + std::string(st.name) + " = " + shown(value_text) + ": allowed is " + kind_text(st));
  };
  switch (st.kind) {
    case SettingKind::Bool: {
      if (node) {
        if (auto b = node->value<bool>(); b && node->is_boolean()) return *b;
        throw bad(text);
      }
      if (text == "true") return true;
      if (text == "false") return false;
      throw bad(text);
    }
    case SettingKind::Choice: {
      std::string s = text;
      if (node) {
        if (!node->is_string()) throw bad(text);
        s = *node->value<std::string>();
      }
      for (auto c : st.choices)
        if (s == c) return s;
      throw bad("\"" + s + "\"");
    }
    case SettingKind::Real:
    case SettingKind::RealOrDesired: {
      double v = 0;
      if (node) {
        if (node->is_string() && st.kind == SettingKind::RealOrDesired && *node->value<std::string>() == "desired")
          return std::string("desired");
        if (!(node->is_floating_point() || node->is_integer())) throw bad(text);
        v = *node->value<double>();
      } else {
        if (st.kind == SettingKind::RealOrDesired && text == "desired") return std::string("desired");
        // The number grammar of every option (input_text.hpp).
        const std::optional<double> parsed = parse_number(text);
        if (!parsed) throw bad("'" + text + "'");
        v = *parsed;
      }
      const bool ok = std::isfinite(v) && (st.bound == Bound::Any || (st.bound == Bound::Positive ? v > 0 : v >= 0));
      if (!ok) throw bad(format_number(v));
      return v;
    }
  }
  throw bad(text);
}

void load_into(Scenario& s, const std::filesystem::path& path, int depth) {
  if (depth > 8) throw ScenarioError(path.string() + ": 'extends' chain is too deep (a cycle?)");
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw ScenarioError("scenario file '" + path.string() + "' does not exist");
  if (!std::filesystem::is_regular_file(path, ec))
    throw ScenarioError("scenario file '" + shown(path.string(), 120) + "' is not a regular file (a FIFO such as "
                        "<(...), a device or a socket); allowed is a .toml file");
  toml::table root;
  try {
    root = toml::parse_file(path.string());
  } catch (const toml::parse_error& e) {
    const auto& src = e.source();
    throw ScenarioError(path.string() + ":" + std::to_string(src.begin.line) + ":" + std::to_string(src.begin.column) +
                        ": " + std::string(e.description()));
  }
  const std::string where = path.filename().string() + ": ";
  if (auto ext = root["extends"]) {
    if (!ext.is_string()) throw ScenarioError(where + "extends = " + toml_text(*ext.node()) + ": allowed is a scenario name");
    // The base is looked up beside this file first, then among the shipped scenarios;
    // "paper" and "paper.toml" name the same file.
    const std::string value = *ext.value<std::string>();
    const std::string base = value.size() > 5 && value.ends_with(".toml") ? value : value + ".toml";
    const std::filesystem::path beside = path.parent_path() / base;
    const std::filesystem::path shipped = scenario_directory() / base;
    if (!std::filesystem::is_regular_file(beside) && !std::filesystem::is_regular_file(shipped))
      throw ScenarioError(where + "extends = \"" + shown(value) + "\": no " + shown(base) + " beside " +
                          path.filename().string() + " or among the shipped scenarios in " +
                          scenario_directory().string() + "; write a scenario name such as \"paper\", or a path " +
                          "relative to this file");
    load_into(s, std::filesystem::is_regular_file(beside) ? beside : shipped, depth + 1);
  }
  std::set<std::string_view> tables;
  for (const auto& st : setting_list()) tables.insert(st.table);
  for (auto&& [key, node] : root) {
    const std::string k(key.str());
    if (k == "extends") continue;
    if (!node.is_table()) {
      const Setting* st = find_setting(k);
      throw ScenarioError(where + "key '" + k + "' outside a table" +
                          (st ? "; it belongs in [" + std::string(st->table) + "]" : std::string("; unknown key")));
    }
    if (!tables.count(k)) {
      std::vector<std::string_view> names(tables.begin(), tables.end());
      throw ScenarioError(where + "unknown table [" + k + "]; allowed are [" + join(names, "], [") + "]");
    }
    for (auto&& [subkey, value] : *node.as_table()) {
      const std::string name(subkey.str());
      const Setting* st = find_setting(name);
      if (!st) throw ScenarioError(where + "unknown key '" + name + "' in [" + k + "]; `softpinch parameters` lists them");
      if (st->table != k)
        throw ScenarioError(where + "key '" + name + "' is in [" + k + "] but belongs in [" + std::string(st->table) + "]");
      st->set(s, convert(*st, where, toml_text(value), &value));
    }
  }
}

}  // namespace

std::span<const Setting> settings() { return setting_list(); }

const Setting* find_setting(std::string_view name) {
  for (const auto& st : setting_list())
    if (st.name == name) return &st;
  return nullptr;
}

std::filesystem::path shipped_directory(const char* variable, const std::filesystem::path& source,
                                        const std::filesystem::path& installed) {
  if (const char* env = std::getenv(variable); env && *env) return env;
  if (!source.empty() && std::filesystem::is_directory(source)) return source;
  return installed;
}

std::filesystem::path scenario_directory() {
  return shipped_directory("SOFTPINCH_SCENARIO_DIR", SOFTPINCH_SOURCE_SCENARIO_DIR, SOFTPINCH_INSTALL_SCENARIO_DIR);
}

namespace {
constexpr std::string_view kDesiredCompressionInputs[] = {"f_d", "k1", "k2", "r1", "r2", "l1", "l2"};
}  // namespace

bool sets_desired_compression_input(const Scenario& s) {
  for (const std::string& o : s.overrides) {
    const std::string_view name = std::string_view(o).substr(0, o.find('='));
    for (std::string_view in : kDesiredCompressionInputs)
      if (name == in) return true;
  }
  return false;
}

std::string desired_compression_inputs(const Scenario& s) {
  const auto& inputs = kDesiredCompressionInputs;
  std::vector<std::string_view> named;
  for (const std::string& o : s.overrides) {
    const std::string_view name = std::string_view(o).substr(0, o.find('='));
    for (std::string_view in : inputs)
      if (name == in && std::find(named.begin(), named.end(), in) == named.end()) named.push_back(in);
  }
  if (named.empty()) named.assign(std::begin(inputs), std::end(inputs));
  std::string out;
  for (std::string_view n : named) {
    if (!out.empty()) out += ", ";
    out += std::string(n) + " = " + format_number(std::get<double>(find_setting(n)->get(s)));
  }
  return out;
}


ShippedFile shipped_file(const std::string& name_or_path, const std::filesystem::path& dir) {
  ShippedFile f{name_or_path};
  // A folder is never a scenario or a study (a shipped name comes first: out/paper is fine).
  const bool folder = !name_or_path.empty() && std::filesystem::is_directory(f.path);
  if (f.path.has_extension() || name_or_path.find('/') != std::string::npos) {
    f.found = f.found && !folder;
    f.folder = folder;
    return f;
  }
  f.path = dir / (name_or_path + ".toml");
  if (std::filesystem::is_regular_file(f.path)) return f;
  f.found = false;
  f.folder = folder;
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec))
    if (e.path().extension() == ".toml") names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  for (const auto& n : names) f.names += (f.names.empty() ? "" : ", ") + n;
  return f;
}

Scenario load_scenario(const std::string& name_or_path) {
  const ShippedFile file = shipped_file(name_or_path, scenario_directory());
  if (file.folder)
    throw ScenarioError("scenario '" + shown(name_or_path, 120) + "' is a folder; allowed is a scenario name (" +
                        shipped_file("", scenario_directory()).names + ") or a .toml file");
  if (!file.found)
    throw ScenarioError("scenario '" + shown(name_or_path) + "' not found in " + scenario_directory().string() +
                        "; allowed are " +
                        (file.names.empty() ? "a path to a .toml file" : file.names + " or a path to a .toml file"));
  const std::filesystem::path& path = file.path;
  Scenario s;
  s.name = path.stem().string();
  s.source = path;
  load_into(s, path, 0);
  return s;
}

void apply_setting(Scenario& s, std::string_view assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string_view::npos || eq == 0)
    throw ScenarioError("--set " + shown(assignment) + ": expected NAME=VALUE");
  const std::string name(assignment.substr(0, eq));
  const std::string value(assignment.substr(eq + 1));
  const Setting* st = find_setting(name);
  if (!st) throw ScenarioError("--set: unknown name '" + shown(name) + "'; `softpinch parameters` lists them");
  st->set(s, convert(*st, "--set ", value, nullptr));
  s.overrides.emplace_back(assignment);
}

void apply_toml_setting(Scenario& s, std::string_view name, const toml::node& value, const std::string& where) {
  const Setting* st = find_setting(name);
  if (!st) throw ScenarioError(where + "unknown name '" + shown(name) + "'; `softpinch parameters` lists them");
  st->set(s, convert(*st, where, toml_text(value), &value));
  std::string text;
  if (value.is_string()) text = *value.value<std::string>();
  else if (value.is_boolean()) text = *value.value<bool>() ? "true" : "false";
  else text = format_number(*value.value<double>());
  s.overrides.push_back(std::string(name) + "=" + text);
}

void validate_scenario(const Scenario& s) {
  try {
    validate(s.params);
  } catch (const InvalidValue& e) {
    throw ScenarioError(e.what());
  }
  const PoseSpec pose = resolved_pose(s);
  auto check_dx = [&](std::string_view key, double v, double r, std::string_view rname, bool desired, int i) {
    if (v > 0 && v < r) return;
    if (!desired)
      throw ScenarioError(std::string(key) + " = " + format_number(v) + ": allowed is 0 < " + std::string(key) + " < " +
                          std::string(rname) + " = " + format_number(r));
    // Δx_di is derived (Eq. 35): the message starts from the inputs that made it.
    const std::string dxd = "dx_d" + std::to_string(i);
    const std::string inputs = desired_compression_inputs(s);
    throw ScenarioError(inputs + (inputs.find(',') == std::string::npos ? " gives " : " give ") + dxd + " = " + format_number(v) +
                        " m (Eq. 35, the initial compression " + std::string(key) + " = \"desired\"): allowed is 0 < " +
                        dxd + " < " + std::string(rname) + " = " + format_number(r) + " m");
  };
  check_dx("dx1_0", pose.dx1, s.params.r1, "r1", std::isnan(s.pose.dx1), 1);
  check_dx("dx2_0", pose.dx2, s.params.r2, "r2", std::isnan(s.pose.dx2), 2);
  if (s.sim.dt_out > s.sim.t_end)
    throw ScenarioError("dt_out = " + format_number(s.sim.dt_out) + ": allowed is 0 <= dt_out <= t_end = " +
                        format_number(s.sim.t_end));
  if (s.sim.method == Method::rk4 && s.sim.dt_fixed > s.sim.t_end)
    throw ScenarioError("dt = " + format_number(s.sim.dt_fixed) + ": allowed is 0 < dt <= t_end");
}

PoseSpec resolved_pose(const Scenario& s) {
  PoseSpec p = s.pose;
  const DesiredCompression dxd = desired_compression(s.params);
  if (std::isnan(p.dx1)) p.dx1 = dxd.dx1;
  if (std::isnan(p.dx2)) p.dx2 = dxd.dx2;
  return p;
}

}  // namespace softpinch::io
