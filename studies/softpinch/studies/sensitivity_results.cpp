#include "softpinch/studies/sensitivity_results.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "softpinch/io/csv.hpp"
#include "softpinch/io/input_text.hpp"
#include "softpinch/io/number_format.hpp"
#include "softpinch/studies/parallel_for.hpp"
#include "softpinch/studies/sensitivity_indices.hpp"
#include "softpinch/studies/study_checks.hpp"
#include "softpinch/studies/study_run.hpp"

namespace softpinch::studies {

namespace fs = std::filesystem;

namespace {

constexpr double kMissing = std::numeric_limits<double>::quiet_NaN();

nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }
nlohmann::json interval_json(const Interval& ci) { return {number_or_null(ci.low), number_or_null(ci.high)}; }

// Every output's value at every sample, by sample (NaN where the field is empty): "held" is
// 1 when the status is held, else 0.
std::vector<std::vector<double>> read_outputs(const StudyDesign& d, const fs::path& samples) {
  std::ifstream in(samples);
  const std::vector<std::string> header = read_samples_header(in, d);
  if (header.empty())
    throw StudyError(samples.string() + ": missing, or not the samples of this design; run the study first");
  const auto& outputs = d.sensitivity.outputs;
  std::vector<int> column;
  for (const auto& o : outputs) column.push_back(column_index(header, o == "held" ? "status" : o));
  const auto n = static_cast<size_t>(d.sample_count());
  std::vector<std::vector<double>> values(outputs.size(), std::vector<double>(n, kMissing));
  std::vector<std::uint8_t> seen(n, 0);
  std::int64_t rows = 0;
  std::string line;
  for (long lineno = 2; std::getline(in, line); ++lineno) {
    if (in.eof()) break;  // a last row cut short by a kill: not a finished sample
    const std::int64_t i = check_sample_row(d, line, samples, lineno, "run the study again (--fresh starts over)");
    const std::vector<std::string> f = io::split_csv_line(line);
    if (seen[static_cast<size_t>(i)]) continue;
    seen[static_cast<size_t>(i)] = 1;
    ++rows;
    for (size_t o = 0; o < outputs.size(); ++o) {
      const std::string& field = f[static_cast<size_t>(column[o])];
      double& v = values[o][static_cast<size_t>(i)];
      if (outputs[o] == "held") v = field == "held" ? 1.0 : 0.0;
      else if (!field.empty()) v = io::parse_number(field).value_or(kMissing);  // checked: a finite number
    }
  }
  if (rows != d.sample_count())
    throw StudyError(samples.string() + " holds " + std::to_string(rows) + " of " + std::to_string(d.sample_count()) +
                     " samples; finish the study (run it again) before its sensitivity indices");
  return values;
}

nlohmann::json sobol_json(const StudyDesign& d, const std::vector<std::vector<double>>& values,
                          const BootstrapOptions& bootstrap) {
  const SensitivitySpec& s = d.sensitivity;
  const int n_in = static_cast<int>(s.inputs.size());
  const auto N = static_cast<size_t>(s.samples);
  std::vector<SobolOutputValues> outputs(values.size());
  for (size_t o = 0; o < values.size(); ++o) {
    SobolOutputValues& v = outputs[o];
    v.f_A.resize(N);
    v.f_B.resize(N);
    v.f_AB.resize(N * static_cast<size_t>(n_in));
    for (size_t i = 0; i < values[o].size(); ++i) {
      const SobolRun run = sobol_run(static_cast<std::int64_t>(i), n_in);
      const auto j = static_cast<size_t>(run.base);
      if (run.block == kSobolBlockA) v.f_A[j] = values[o][i];
      else if (run.block == kSobolBlockB) v.f_B[j] = values[o][i];
      else v.f_AB[static_cast<size_t>(run.block - 2) * N + j] = values[o][i];
    }
  }
  const std::vector<SobolOutputIndices> r = sobol_indices(outputs, n_in, bootstrap);
  nlohmann::json out = nlohmann::json::object();
  for (size_t o = 0; o < r.size(); ++o) {
    nlohmann::json inputs = nlohmann::json::object();
    for (size_t k = 0; k < s.inputs.size(); ++k) {
      const SobolInputIndices& x = r[o].inputs[k];
      inputs[s.inputs[k].name] = {{"S1", number_or_null(x.S1)},
                                  {"S1_ci", interval_json(x.S1_ci)},
                                  {"ST", number_or_null(x.ST)},
                                  {"ST_ci", interval_json(x.ST_ci)}};
    }
    out[s.outputs[o]] = {{"n_used", r[o].n_used}, {"variance", number_or_null(r[o].variance)}, {"inputs", inputs}};
  }
  return out;
}

nlohmann::json morris_json(const StudyDesign& d, const std::vector<std::vector<double>>& values,
                           const BootstrapOptions& bootstrap) {
  const SensitivitySpec& s = d.sensitivity;
  const int n_in = static_cast<int>(s.inputs.size());
  nlohmann::json out = nlohmann::json::object();
  for (size_t o = 0; o < values.size(); ++o) {
    const std::vector<double> ee = morris_elementary_effects(s.seed, s.levels, n_in, s.samples, values[o]);
    const MorrisOutputIndices m = morris_indices(ee, n_in, bootstrap);
    nlohmann::json inputs = nlohmann::json::object();
    for (size_t k = 0; k < s.inputs.size(); ++k) {
      const MorrisInputIndices& x = m.inputs[k];
      inputs[s.inputs[k].name] = {{"mu", number_or_null(x.mu)},
                                  {"mu_star", number_or_null(x.mu_star)},
                                  {"mu_star_ci", interval_json(x.mu_star_ci)},
                                  {"sigma", number_or_null(x.sigma)}};
    }
    out[s.outputs[o]] = {{"n_used", m.n_used}, {"inputs", inputs}};
  }
  return out;
}

std::string field(const nlohmann::json& v) {
  return v.is_number() ? io::format_number(v.get<double>()) : std::string();
}

}  // namespace

nlohmann::json sensitivity_results(const StudyDesign& d, const fs::path& samples) {
  const SensitivitySpec& s = d.sensitivity;
  const std::vector<std::vector<double>> values = read_outputs(d, samples);
  // The intervals do not depend on the threads: every core.
  const BootstrapOptions bootstrap{s.bootstrap, s.confidence, s.seed, default_thread_count()};
  nlohmann::json j;
  j["method"] = sensitivity_method_name(s.method);
  j["samples"] = s.samples;
  j["seed"] = s.seed;
  j["bootstrap"] = s.bootstrap;
  j["confidence"] = s.confidence;
  j["dummy"] = s.dummy >= 0 ? nlohmann::json(s.inputs[static_cast<size_t>(s.dummy)].name) : nlohmann::json(nullptr);
  j["runs"] = s.runs();
  if (s.method == SensitivityMethod::morris) {
    j["levels"] = s.levels;
    j["delta"] = morris_delta(s.levels);
  }
  j["outputs"] = s.method == SensitivityMethod::sobol ? sobol_json(d, values, bootstrap) : morris_json(d, values, bootstrap);
  return j;
}

void stage_sensitivity_files(const StudyDesign& d, const nlohmann::json& results, const fs::path& dir,
                             io::OutputSet& out) {
  const SensitivitySpec& s = d.sensitivity;
  out.add(dir / "sensitivity.json") << results.dump(2) << "\n";
  io::AtomicFile& csv = out.add(dir / "sensitivity.csv");
  const bool sobol = s.method == SensitivityMethod::sobol;
  csv << (sobol ? "output,input,dummy,n_used,variance,S1,S1_low,S1_high,ST,ST_low,ST_high\n"
                : "output,input,dummy,n_used,mu,mu_star,mu_star_low,mu_star_high,sigma\n");
  for (const auto& o : s.outputs) {
    const nlohmann::json& r = results["outputs"][o];
    for (size_t k = 0; k < s.inputs.size(); ++k) {
      const nlohmann::json& x = r["inputs"][s.inputs[k].name];
      std::string row = o + "," + s.inputs[k].name + "," + (static_cast<int>(k) == s.dummy ? "1" : "0") + "," +
                        std::to_string(r["n_used"].get<std::int64_t>());
      auto put = [&row](const nlohmann::json& v) {
        row += ',';
        row += field(v);
      };
      if (sobol) {
        put(r["variance"]);
        for (const char* key : {"S1", "ST"}) {
          put(x[key]);
          put(x[std::string(key) + "_ci"][0]);
          put(x[std::string(key) + "_ci"][1]);
        }
      } else {
        put(x["mu"]);
        put(x["mu_star"]);
        put(x["mu_star_ci"][0]);
        put(x["mu_star_ci"][1]);
        put(x["sigma"]);
      }
      csv << row << "\n";
    }
  }
}

}  // namespace softpinch::studies
