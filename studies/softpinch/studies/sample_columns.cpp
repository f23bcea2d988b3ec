#include "softpinch/studies/sample_columns.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "softpinch/io/input_text.hpp"

namespace softpinch::studies {

namespace {

constexpr double kNone = std::numeric_limits<double>::quiet_NaN();

// A metric of the run: none when the run never started.
template <double SampleResult::*field>
double of_run(const SampleResult& r) {
  return r.simulated ? r.*field : kNone;
}
template <double SpinMetrics::*field>
double of_spin(const SampleResult& r) {
  return r.simulated ? r.spin.*field : kNone;
}
// A number of the linearisation: none without one.
template <double SampleResult::*field>
double of_stability(const SampleResult& r) {
  return r.has_stability ? r.*field : kNone;
}

std::string status(const SampleResult& r) { return std::string(r.status_text()); }
std::string failure(const SampleResult& r) { return std::string(sample_failure_name(r.failure)); }
std::string equilibrium_source(const SampleResult& r) { return r.equilibrium_source; }
std::string verdict(const SampleResult& r) {
  return r.has_stability ? std::string(analysis::verdict_name(r.verdict)) : std::string();
}
double balance_residual(const SampleResult& r) { return r.equilibrium_source.empty() ? kNone : r.balance_residual; }
std::string error(const SampleResult& r) { return r.error; }
std::string sobol_block(const SampleResult& r) { return r.inputs.sobol_block; }
std::string sobol_base(const SampleResult& r) { return std::to_string(r.inputs.sobol_base); }
std::string morris_trajectory(const SampleResult& r) { return std::to_string(r.inputs.morris_trajectory); }
std::string morris_step(const SampleResult& r) { return std::to_string(r.inputs.morris_step); }
std::string morris_input(const SampleResult& r) { return r.inputs.morris_input; }
// The closed sets of the text columns, from the names the run writes.
const std::vector<std::string>& status_words() {
  static const std::vector<std::string> w = [] {
    std::vector<std::string> v;
    for (Status s : {Status::held, Status::contact_lost, Status::tip_crushed, Status::off_face, Status::past_rim})
      v.emplace_back(status_name(s));
    v.emplace_back("failed");  // a run that never started, or whose integration failed
    return v;
  }();
  return w;
}
const std::vector<std::string>& failure_words() {
  static const std::vector<std::string> w = [] {
    std::vector<std::string> v;
    for (SampleFailure f : {SampleFailure::none, SampleFailure::bad_input, SampleFailure::pose_not_buildable,
                            SampleFailure::integration_failed, SampleFailure::equilibrium_not_converged})
      v.emplace_back(sample_failure_name(f));
    return v;
  }();
  return w;
}
const std::vector<std::string>& equilibrium_source_words() {
  static const std::vector<std::string> w = {"", "own_run", "settled",
                                             std::string(equilibrium_source_name(EquilibriumSource::ipopt)),
                                             std::string(equilibrium_source_name(EquilibriumSource::nlopt))};
  return w;
}
const std::vector<std::string>& verdict_words() {
  static const std::vector<std::string> w = {"", std::string(analysis::verdict_name(analysis::Verdict::stable_on_family)),
                                             std::string(analysis::verdict_name(analysis::Verdict::marginal)),
                                             std::string(analysis::verdict_name(analysis::Verdict::unstable))};
  return w;
}

constexpr SensitivityMethod kSobol = SensitivityMethod::sobol, kMorris = SensitivityMethod::morris;

using K = ColumnKind;
const SampleColumn kColumns[] = {
    {"status", "", "the simulator's (`held`, `contact_lost`, `tip_crushed`, `off_face`, `past_rim`) or `failed`",
     K::text, false, nullptr, status, SensitivityMethod::none, status_words},
    {"failure", "",
     "empty, or `bad_input` (a draw outside a setting's range), `pose_not_buildable`, `integration_failed`, "
     "`equilibrium_not_converged`",
     K::text, false, nullptr, failure, SensitivityMethod::none, failure_words},
    {"t_stop", "s", "end of the run (the failure time when the grasp failed)", K::number, false,
     of_run<&SampleResult::t_stop>, nullptr},
    {"spin_peak", "rad/s", "max of the frame spin rate's magnitude", K::number, false, of_spin<&SpinMetrics::peak>,
     nullptr},
    {"spin_rms_final", "rad/s", "RMS of the spin rate over the last second", K::number, false,
     of_spin<&SpinMetrics::rms_final>, nullptr},
    {"t_spin_settle", "s", "last time the spin rate's magnitude exceeds 1 % of its peak; empty if still above at the end",
     K::number, false, of_spin<&SpinMetrics::t_settle>, nullptr},
    {"dx1", "m", "tip compression 1 at the end of the run", K::number, false, of_run<&SampleResult::dx1>, nullptr},
    {"dx2", "m", "tip compression 2 at the end of the run", K::number, false, of_run<&SampleResult::dx2>, nullptr},
    {"dY", "m", "Y1 − Y2 at the end of the run", K::number, false, of_run<&SampleResult::dY>, nullptr},
    {"dZ", "m", "Z1 − Z2 at the end of the run", K::number, false, of_run<&SampleResult::dZ>, nullptr},
    {"M_hat", "kg", "the mass estimate at the end of the run", K::number, false, of_run<&SampleResult::M_hat>, nullptr},
    {"M_hat_error", "kg", "the mass estimate's error M̂ − M at the end of the run", K::number, false,
     of_run<&SampleResult::M_hat_error>, nullptr},
    {"energy_identity_error", "J", "the energy identity's error: the magnitude of E(end) − E(0) + ∫D", K::number, false,
     of_run<&SampleResult::energy_identity_error>, nullptr},
    {"max_constraint_residual", "m/s", "the largest rolling-constraint residual: max over the run of the magnitude of A v", K::number, false, of_run<&SampleResult::max_constraint_residual>,
     nullptr},
    {"equilibrium_source", "", "with stability: `own_run`, `settled`, `ipopt`, `nlopt`", K::text, true, nullptr,
     equilibrium_source, SensitivityMethod::none, equilibrium_source_words},
    {"verdict", "", "`stable_on_family`, `marginal` or `unstable`", K::text, true, nullptr, verdict,
     SensitivityMethod::none, verdict_words},
    {"spectral_abscissa", "1/s", "largest real part of the non-zero eigenvalues", K::number, true,
     of_stability<&SampleResult::spectral_abscissa>, nullptr},
    {"spin_frequency_hz", "Hz", "the spin mode's damped frequency", K::number, true,
     of_stability<&SampleResult::spin_frequency_hz>, nullptr},
    {"spin_zeta", "", "the spin mode's damping ratio", K::number, true, of_stability<&SampleResult::spin_zeta>,
     nullptr},
    {"balance_residual", "", "of the equilibrium used", K::number, true, balance_residual, nullptr},
    {"sobol_block", "", "with Sobol' sensitivity: `A`, `B`, or the input's name for AB_i (A with that column from B)",
     K::text, false, nullptr, sobol_block, kSobol},
    {"sobol_base", "", "with Sobol' sensitivity: the base row j", K::text, false, nullptr, sobol_base, kSobol},
    {"morris_trajectory", "", "with Morris sensitivity: the trajectory t", K::text, false, nullptr, morris_trajectory,
     kMorris},
    {"morris_step", "", "with Morris sensitivity: the step s along it, 0 at its base point", K::text, false, nullptr,
     morris_step, kMorris},
    {"morris_input", "", "with Morris sensitivity: the input step s moved; empty at step 0", K::text, false, nullptr,
     morris_input, kMorris},
    {"error", "", "one line, quoted, for a failed sample", K::quoted, false, nullptr, error},
};

}  // namespace

std::span<const SampleColumn> sample_columns() { return kColumns; }

bool has_sample_column(const StudyDesign& d, const SampleColumn& c) {
  return (d.evaluate.stability || !c.with_stability) &&
         (c.sensitivity == SensitivityMethod::none || c.sensitivity == d.sensitivity.method);
}

const SampleColumn* find_sample_column(std::string_view name) {
  for (const SampleColumn& c : kColumns)
    if (c.name == name) return &c;
  return nullptr;
}

const std::vector<std::string>& numeric_sample_columns() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const SampleColumn& c : kColumns)
      if (c.kind == ColumnKind::number) n.emplace_back(c.name);
    return n;
  }();
  return names;
}

std::string sample_field_refusal(const SampleColumn& c, const std::string& field, const SampleInputs& in) {
  switch (c.kind) {
    case ColumnKind::number: {
      if (field.empty()) return "";
      const std::optional<double> v = io::parse_number(field);
      if (v && std::isfinite(*v)) return "";
      return "allowed is a finite number, or empty for none";
    }
    case ColumnKind::text: {
      if (!c.words) {
        SampleResult r;
        r.inputs = in;
        const std::string want = c.text(r);
        return field == want ? "" : "the design gives this sample " + (want.empty() ? "none" : want);
      }
      const std::vector<std::string>& w = c.words();
      if (std::find(w.begin(), w.end(), field) != w.end()) return "";
      std::string list;
      for (const std::string& word : w)
        list += (list.empty() ? "" : ", ") + (word.empty() ? std::string("empty") : word);
      return "allowed is " + list;
    }
    case ColumnKind::quoted: return "";
  }
  return "";
}

}  // namespace softpinch::studies
