#include "softpinch/io/toml_text.hpp"

#include <sstream>

namespace softpinch::io {

std::string toml_text(const toml::node& n) {
  std::ostringstream os;
  if (n.is_table()) os << "a table";
  else if (n.is_array()) os << "an array";
  else if (n.is_string()) os << '"' << *n.value<std::string>() << '"';
  else n.visit([&](auto&& v) { os << v; });
  return os.str();
}

}  // namespace softpinch::io
