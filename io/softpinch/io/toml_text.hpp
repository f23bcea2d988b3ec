// A TOML value as a message shows it: what the file says, for errors that name the value.
#pragma once

#include <string>

#include <toml++/toml.h>

namespace softpinch::io {

// "a table", "an array", a string in double quotes, or the value as TOML writes it.
std::string toml_text(const toml::node& n);

}  // namespace softpinch::io
