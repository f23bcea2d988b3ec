// What the study file's reader (study_file.cpp) shares with the reader of its [sensitivity]
// table (study_file_sensitivity.cpp): the checked reading of one key, and one input's table.
// Private to the studies library: not installed.
#pragma once

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

#include "softpinch/io/number_format.hpp"
#include "softpinch/io/toml_text.hpp"
#include "softpinch/studies/study_design.hpp"

namespace softpinch::studies::detail {

inline std::string join(const std::vector<std::string>& items, std::string_view sep) {
  std::string out;
  for (size_t i = 0; i < items.size(); ++i) out += (i ? std::string(sep) : std::string()) + items[i];
  return out;
}

// Reads one study file; `where` prefixes every message ("spin_map.toml: ").
class StudyFileReader {
 public:
  explicit StudyFileReader(std::string where) : where_(std::move(where)) {}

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

// One [[random.input]] table (KIND names the table in messages: [[sensitivity.input]] reads
// the same keys).
RandomInput read_random_input(const StudyFileReader& rd, const toml::table& t, const io::Scenario& base, int index,
                              const std::string& kind = "[[random.input]]");

// [sensitivity] (docs/studies.md, "Sensitivity analysis"), and the check of its outputs
// against samples.csv's columns once [evaluate] is known.
void read_sensitivity(const StudyFileReader& rd, const toml::table& root, StudyDesign& d);
void check_sensitivity_outputs(const StudyFileReader& rd, const StudyDesign& d);

}  // namespace softpinch::studies::detail
