// A setting given as a TOML value (a study's [set] table): read as a scenario file reads it,
// so that a quoted number ("3e5") or a quoted boolean ("true") is refused there as it is in
// a scenario file.
#pragma once

#include <string>
#include <string_view>

#include <toml++/toml.h>

#include "softpinch/io/scenario.hpp"

namespace softpinch::io {

// Sets NAME to VALUE in S as a scenario file would (a number, a boolean, a choice's string,
// "desired"), and records it as the override NAME=TEXT. WHERE prefixes the message
// ("spin_map.toml: [set] "). Throws ScenarioError naming the key, the value and what is allowed.
void apply_toml_setting(Scenario& s, std::string_view name, const toml::node& value, const std::string& where);

}  // namespace softpinch::io
