#include "softpinch/studies/sensitivity_study.hpp"

#include <sstream>
#include <vector>

#include "softpinch/io/number_format.hpp"

namespace softpinch::studies {

std::int64_t SensitivitySpec::runs() const {
  const int d = static_cast<int>(inputs.size());
  switch (method) {
    case SensitivityMethod::sobol: return sobol_run_count(samples, d);
    case SensitivityMethod::morris: return morris_run_count(samples, d);
    case SensitivityMethod::none: break;
  }
  return 0;
}

void sensitivity_sample_inputs(const StudyDesign& d, std::int64_t i, SampleInputs& out) {
  const SensitivitySpec& s = d.sensitivity;
  const int n = static_cast<int>(s.inputs.size());
  std::vector<double> u(static_cast<size_t>(n));
  if (s.method == SensitivityMethod::sobol) {
    sobol_run_coordinates(s.seed, i, n, u);
    const SobolRun run = sobol_run(i, n);
    out.sobol_base = run.base;
    out.sobol_block = run.block == kSobolBlockA   ? std::string("A")
                      : run.block == kSobolBlockB ? std::string("B")
                                                  : s.inputs[static_cast<size_t>(run.block - 2)].name;
  } else {
    morris_run_coordinates(s.seed, s.levels, i, n, u);
    const MorrisRun run = morris_run(s.seed, s.levels, i, n);
    out.morris_trajectory = run.trajectory;
    out.morris_step = run.step;
    out.morris_input = run.input >= 0 ? s.inputs[static_cast<size_t>(run.input)].name : std::string();
  }
  for (int k = 0; k < n; ++k) out.values.push_back(s.inputs[static_cast<size_t>(k)].value(u[static_cast<size_t>(k)]));
}

nlohmann::json sensitivity_design_json(const SensitivitySpec& s) {
  nlohmann::json inputs = nlohmann::json::array();
  for (size_t k = 0; k < s.inputs.size(); ++k) {
    nlohmann::json j = random_input_json(s.inputs[k]);
    if (static_cast<int>(k) == s.dummy) j["dummy"] = true;
    inputs.push_back(j);
  }
  nlohmann::json j = {{"method", sensitivity_method_name(s.method)},
                      {"samples", s.samples},
                      {"seed", s.seed},
                      {"outputs", s.outputs},
                      {"bootstrap", s.bootstrap},
                      {"confidence", s.confidence},
                      {"runs", s.runs()},
                      {"inputs", inputs}};
  if (s.method == SensitivityMethod::morris) j["levels"] = s.levels;
  return j;
}

std::string describe_sensitivity(const StudyDesign& d) {
  const SensitivitySpec& s = d.sensitivity;
  const auto n = static_cast<std::int64_t>(s.inputs.size());
  std::ostringstream os;
  if (s.method == SensitivityMethod::sobol)
    os << "  samples       " << s.runs() << " runs = N (d + 2) = " << s.samples << " base rows x (" << n
       << " inputs + 2)\n"
       << "  sensitivity   Sobol' first-order (Saltelli 2010) and total (Jansen 1999) indices, seed " << s.seed << "\n";
  else
    os << "  samples       " << s.runs() << " runs = r (d + 1) = " << s.samples << " trajectories x (" << n
       << " inputs + 1)\n"
       << "  sensitivity   Morris elementary effects on " << s.levels << " levels, step "
       << io::format_number(morris_delta(s.levels)) << ", seed " << s.seed << "\n";
  os << "  intervals     " << (s.bootstrap > 0 ? std::to_string(s.bootstrap) + " bootstrap resamples, " +
                                                   io::format_number(100 * s.confidence) + " % percentile"
                                             : std::string("none (bootstrap = 0)"))
     << "\n  outputs      ";
  for (const auto& o : s.outputs) os << " " << o;
  os << "\n";
  for (size_t k = 0; k < s.inputs.size(); ++k) {
    const RandomInput& in = s.inputs[k];
    os << "  input         " << in.name;
    for (const auto& t : in.tied) os << " (= " << t << ")";
    if (in.distribution == Distribution::normal)
      os << ": normal, mean " << io::format_number(in.a) << ", sd " << io::format_number(in.b);
    else
      os << ": " << distribution_name(in.distribution) << " on " << (s.method == SensitivityMethod::morris ? "[" : "(")
         << io::format_number(in.a) << ", " << io::format_number(in.b)
         << (s.method == SensitivityMethod::morris ? "]" : ")");
    if (static_cast<int>(k) == s.dummy) os << " (dummy: varies no setting; the estimator's noise floor)";
    os << "\n";
  }
  return os.str();
}

}  // namespace softpinch::studies
