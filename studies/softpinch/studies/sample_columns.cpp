#include "softpinch/studies/sample_columns.hpp"

#include <cmath>
#include <vector>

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
constexpr SensitivityMethod kSobol = SensitivityMethod::sobol, kMorris = SensitivityMethod::morris;

using K = ColumnKind;
const SampleColumn kColumns[] = {
    {"status", "", "the simulator's (`held`, `contact_lost`, `tip_crushed`, `off_face`, `past_rim`) or `failed`",
     K::text, false, nullptr, status},
    {"failure", "",
     "empty, or `bad_input` (a draw outside a setting's range), `pose_not_buildable`, `integration_failed`, "
     "`equilibrium_not_converged`",
     K::text, false, nullptr, failure},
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
     equilibrium_source},
    {"verdict", "", "`stable_on_family`, `marginal` or `unstable`", K::text, true, nullptr, verdict},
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

}  // namespace softpinch::studies
