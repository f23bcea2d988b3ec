// The study file's [sensitivity] table (docs/studies.md, "Sensitivity analysis"): the method,
// its sizes and seed, the outputs, and the inputs with at most one dummy.
#include <cstdint>
#include <set>

#include "softpinch/studies/sample_columns.hpp"
#include "softpinch/studies/sensitivity_study.hpp"
#include "softpinch/studies/study_file_internal.hpp"

namespace softpinch::studies::detail {

namespace {

// One [[sensitivity.input]]: a [[random.input]], or the dummy (dummy = true), which names no
// setting and is uniform on (low, high), (0, 1) unless given.
RandomInput read_sensitivity_input(const StudyFileReader& rd, const toml::table& t, const io::Scenario& base, int index,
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


}  // namespace

void read_sensitivity(const StudyFileReader& rd, const toml::table& root, StudyDesign& d) {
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
  if (inputs == 1 && s.dummy == 0)
    throw rd.error("[[sensitivity.input]] " + s.inputs[0].name + " dummy = true is the only input: a dummy varies no "
                   "setting, so the study would vary nothing; allowed is at least one input that is a setting");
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
void check_sensitivity_outputs(const StudyFileReader& rd, const StudyDesign& d) {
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

void check_sample_count(const StudyFileReader& rd, const StudyDesign& d) {
  constexpr std::int64_t kMaxSamples = 1000000000;
  if (d.grid_points() > kMaxSamples || d.sample_count() > kMaxSamples || d.sample_count() / d.replicates != d.grid_points())
    throw rd.error("the design has more than 1e9 samples; allowed is at most 1e9");
}

}  // namespace softpinch::studies::detail
