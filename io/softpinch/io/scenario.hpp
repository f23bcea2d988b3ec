// Scenarios: every parameter of MODEL.md §14, the pose inputs of §15 and the run
// settings, read from a TOML file and overridden by NAME=VALUE settings.
//
// A scenario file has the tables [environment], [finger1], [finger2], [tips], [object],
// [controller], [pose], [initial_velocity] and [simulation]; each key lives in exactly one of them and its
// name is unique, so `--set NAME=VALUE` needs no table. `extends = "paper"` at the top
// starts from another scenario of the same folder. studies/scenarios/paper.toml lists
// every key with its unit.
#pragma once

#include <filesystem>
#include <functional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "softpinch/parameters.hpp"
#include "softpinch/pose.hpp"
#include "softpinch/simulator.hpp"

namespace softpinch::io {

struct Scenario {
  std::string name;                 // file stem, e.g. "paper"
  std::filesystem::path source;     // file it was read from (empty for built-in defaults)
  Parameters params;
  PoseSpec pose;
  VelocitySpec velocity;            // initial velocities (at rest by default)
  SimulationOptions sim;
  std::vector<std::string> overrides;  // the NAME=VALUE settings applied, in order
};

// A bad file, key or value. what() is one line that names the key, the value and what is allowed.
class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

using SettingValue = std::variant<double, bool, std::string>;

enum class SettingKind { Real, Bool, Choice, RealOrDesired };

struct Setting {
  std::string_view name;
  std::string_view table;
  std::string_view unit;
  std::string_view doc;
  SettingKind kind;
  Bound bound;                              // for Real and RealOrDesired
  std::vector<std::string_view> choices;    // for Choice
  std::function<void(Scenario&, const SettingValue&)> set;
  std::function<SettingValue(const Scenario&)> get;
};

// Every setting, in the order of the reference file.
std::span<const Setting> settings();
const Setting* find_setting(std::string_view name);

// A folder of shipped files: $VARIABLE, else SOURCE (the source tree's, while it exists),
// else INSTALLED (under the install prefix).
std::filesystem::path shipped_directory(const char* variable, const std::filesystem::path& source,
                                        const std::filesystem::path& installed);

// NAME_OR_PATH as a file: a path (it has an extension or a '/'), or NAME.toml of DIR. When
// it is a name that DIR does not hold, found is false and names lists DIR's *.toml stems,
// sorted and joined by ", " (for the message that refuses it).
// NAME_OR_PATH that is a folder is not found, with folder = true.
struct ShippedFile {
  std::filesystem::path path;
  bool found = true;
  std::string names;
  bool folder = false;
};
ShippedFile shipped_file(const std::string& name_or_path, const std::filesystem::path& dir);

// The folder of the shipped scenarios: $SOFTPINCH_SCENARIO_DIR, else the source tree's
// studies/scenarios, else the installed share/softpinch/scenarios.
std::filesystem::path scenario_directory();

// NAME is a scenario of scenario_directory() ("paper", "centred") or a path to a .toml file.
Scenario load_scenario(const std::string& name_or_path);

// Applies "NAME=VALUE" (the text of one --set). Throws ScenarioError.
void apply_setting(Scenario& s, std::string_view assignment);

// Checks every bound and the cross-field rules; throws ScenarioError.
void validate_scenario(const Scenario& s);

// The inputs of Eq. 35 (f_d, k_i, r_i, l_i), as "NAME = VALUE, ...": those set with --set
// when there are any (what the user just changed), else all of them.
std::string desired_compression_inputs(const Scenario& s);
// Whether S's overrides set an input of Eq. 35.
bool sets_desired_compression_input(const Scenario& s);

// Δx_i(0) resolved ("desired" means Δx_di of §11).
PoseSpec resolved_pose(const Scenario& s);

}  // namespace softpinch::io
