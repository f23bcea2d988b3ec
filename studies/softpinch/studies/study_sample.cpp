#include "softpinch/studies/study_sample.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <optional>
#include <stdexcept>

#include "softpinch/enum_names.hpp"
#include "softpinch/analysis/equilibrium.hpp"
#include "softpinch/observables.hpp"
#include "softpinch/stop_request.hpp"
#include "softpinch/io/initial_state.hpp"
#include "softpinch/io/input_text.hpp"
#include "softpinch/io/run_limits.hpp"
#include "softpinch/studies/sample_columns.hpp"

namespace softpinch::studies {

namespace {

// The frame spin rate e_xᵀ R ω at y (as Observables::spin_rate), without the dynamics.
double spin_rate_at(const Model& m, const StateVector<double>& y, Workspace<double>& ws) {
  const Configuration<double> X = configuration_of(y);
  compute_finger_kinematics(m.p, X.q, ws.kin);
  compute_contact_geometry(m.p, ws.kin, X, ws.geo);
  const Vec9<double> v = admissible_velocity(m.p, ws.kin, ws.geo, Vec5<double>(y.segment<5>(StateIndex::nu)));
  return ws.geo.R.row(0).dot(v.tail<3>());
}

void put_number(std::string& out, double v) {
  out += ',';
  if (std::isfinite(v)) out += io::format_number(v);
}

void put_text(std::string& out, std::string_view s) {
  out += ',';
  out.append(s);
}

// A CSV field in double quotes, on one line.
void put_quoted(std::string& out, std::string_view s) {
  out += ",\"";
  for (char c : s) {
    if (c == '"') out += "\"\"";
    else if (c == '\n' || c == '\r') out += ' ';
    else out += c;
  }
  out += '"';
}

void fail(SampleResult& r, SampleFailure f, std::string message) {
  r.failure = f;
  r.error = std::move(message);
}

}  // namespace

constexpr Named<SampleFailure> kSampleFailureNames[] = {
    {SampleFailure::none, ""}, {SampleFailure::bad_input, "bad_input"},
    {SampleFailure::pose_not_buildable, "pose_not_buildable"},
    {SampleFailure::integration_failed, "integration_failed"},
    {SampleFailure::equilibrium_not_converged, "equilibrium_not_converged"}};

std::string_view sample_failure_name(SampleFailure f) { return name_in(kSampleFailureNames, f, ""); }

std::string_view SampleResult::status_text() const { return simulated ? status_name(status) : "failed"; }

SpinMetrics spin_metrics(const std::vector<double>& t, const std::vector<double>& s) {
  SpinMetrics m;
  if (s.empty()) return m;
  for (double v : s) m.peak = std::max(m.peak, std::abs(v));
  const double t_last = t.back();
  double sum = 0;
  long n = 0;
  for (size_t k = 0; k < s.size(); ++k)
    if (t[k] >= t_last - 1.0) {
      sum += s[k] * s[k];
      ++n;
    }
  m.rms_final = n ? std::sqrt(sum / static_cast<double>(n)) : 0;
  const double threshold = 0.01 * m.peak;
  m.t_settle = 0;
  for (size_t k = s.size(); k-- > 0;)
    if (std::abs(s[k]) > threshold) {
      m.t_settle = k + 1 == s.size() ? std::nan("") : t[k];
      break;
    }
  return m;
}

namespace {

// The sample's equilibrium from its run (settled first where its motion has not died down)
// or from its pose; nullopt when it was not found (R says why).
std::optional<analysis::Equilibrium> sample_equilibrium(const StudyDesign& d, const io::Scenario& s,
                                                        const io::InitialState& init, const SimulationResult& run,
                                                        SampleResult& r) {
  const Model& model = init.model;
  analysis::EquilibriumOptions eq_opt;
  analysis::Equilibrium eq;
  if (d.evaluate.equilibrium == EquilibriumSource::simulation) {
    const bool joints_at_rest =
        run.final_state.segment<3>(StateIndex::nu).cwiseAbs().maxCoeff() < d.evaluate.settled_joint_rate;
    Configuration<double> X = configuration_of(run.final_state);
    r.equilibrium_source = "own_run";
    if (!(r.spin.settled() && joints_at_rest)) {
      Parameters settle = s.params;
      settle.c_phi = d.evaluate.settle_c_phi;
      const Model settle_model(settle, model.q0);  // the same controller reference q(0)
      SimulationOptions so = s.sim;
      so.t_end = d.evaluate.settle_time;
      so.dt_out = 0;
      const SimulationResult cont = simulate(settle_model, run.final_state, so);
      if (cont.status != Status::held) {
        fail(r, SampleFailure::equilibrium_not_converged,
             "the settling run (c_phi = " + std::to_string(d.evaluate.settle_c_phi) + ") ended with " +
                 std::string(status_name(cont.status)) + " at t = " + std::to_string(cont.t_end) + " s");
        return std::nullopt;
      }
      X = configuration_of(cont.final_state);
      r.equilibrium_source = "settled";
    }
    eq = analysis::polish_equilibrium(model, X, eq_opt);
  } else {
    eq_opt.solver = d.evaluate.equilibrium == EquilibriumSource::ipopt ? analysis::EquilibriumSolver::ipopt
                                                                        : analysis::EquilibriumSolver::nlopt;
    eq = analysis::find_equilibrium(model, init.pose.X, eq_opt);
    r.equilibrium_source = std::string(equilibrium_source_name(d.evaluate.equilibrium));
  }
  r.balance_residual = eq.balance_residual;
  if (!eq.converged) {
    const std::string how =
        eq.status == analysis::EquilibriumStatus::failed
            ? "equilibrium failed (" + std::string(analysis::equilibrium_failure_name(eq.failure)) + "): "
            : "equilibrium not converged: ";
    fail(r, SampleFailure::equilibrium_not_converged, how + eq.message);
    return std::nullopt;
  }
  return eq;
}

SampleResult evaluate(const StudyDesign& d, std::int64_t i, SampleWorkspace& w, const SampleObserver& observer) {
  SampleResult r;
  try {
    sample_inputs(d, i, r.inputs);
    io::Scenario s;
    try {
      s = sample_scenario(d, r.inputs);
    } catch (const std::exception& e) {
      fail(r, SampleFailure::bad_input, e.what());
      return r;
    }
    std::optional<io::InitialState> init;
    try {
      io::validate_scenario(s);  // e.g. Δx_d of a soft tip beyond its radius: no pose to start from
      init.emplace(io::initial_state(s));
    } catch (const std::exception& e) {
      fail(r, SampleFailure::pose_not_buildable, e.what());
      return r;
    }
    const Model& model = init->model;
    try {
      io::RunLimits limits;
      limits.max_steps = w.max_steps;
      io::check_stable_steps(model, init->y0, s.sim, io::run_inputs_as_settings(s.sim), limits);
    } catch (const io::ScenarioError& e) {
      fail(r, SampleFailure::bad_input, e.what());
      return r;
    }

    // The run, sampled for the spin metrics (sampling reads the dense output and does not
    // change the steps, so the end state is that of `simulate` with any dt_out).
    SimulationOptions opt = s.sim;
    opt.dt_out = d.evaluate.spin_sample_spacing;
    w.spin_t.clear();
    w.spin_v.clear();
    const SimulationResult run = simulate(model, init->y0, opt, [&](double t, const StateVector<double>& y) {
      w.spin_t.push_back(t);
      w.spin_v.push_back(spin_rate_at(model, y, w.ws));
      if (observer) observer(model, t, y);
    });
    r.t_stop = run.t_end;
    r.final_state = run.final_state;
    r.energy_identity_error = run.energy_identity_error;
    r.max_constraint_residual = run.max_constraint_residual;
    r.spin = spin_metrics(w.spin_t, w.spin_v);
    if (run.status == Status::integration_failed) {
      fail(r, SampleFailure::integration_failed, "integration failed at t = " + std::to_string(run.t_end) + " s");
      return r;
    }
    r.simulated = true;
    r.status = run.status;
    const Observables fin = observe(model, run.final_state, w.ws);
    r.dx1 = fin.dx1;
    r.dx2 = fin.dx2;
    r.dY = fin.Y1 - fin.Y2;
    r.dZ = fin.Z1 - fin.Z2;
    r.M_hat = fin.M_hat;
    r.M_hat_error = fin.M_hat - s.params.M;
    if (!d.evaluate.stability || (run.status != Status::held && d.evaluate.equilibrium == EquilibriumSource::simulation))
      return r;

    // The equilibrium (study_design.hpp, EquilibriumSource) and its linearisation.
    const std::optional<analysis::Equilibrium> eq = sample_equilibrium(d, s, *init, run, r);
    if (!eq) return r;
    const analysis::StabilityReport rep = analysis::analyse_stability(model, eq->X);
    r.has_stability = true;
    r.verdict = rep.verdict;
    r.spectral_abscissa = rep.spectral_abscissa;
    r.spin_frequency_hz = rep.spin.frequency_hz;
    r.spin_zeta = rep.spin.damping_ratio;
  } catch (const std::exception& e) {
    if (r.failure == SampleFailure::none) fail(r, SampleFailure::integration_failed, e.what());
  } catch (...) {
    if (r.failure == SampleFailure::none) fail(r, SampleFailure::integration_failed, "unknown error");
  }
  return r;
}

}  // namespace

SampleResult evaluate_sample(const StudyDesign& d, std::int64_t i, SampleWorkspace& w,
                             const SampleObserver& observer) noexcept {
  SampleResult r = evaluate(d, i, w, observer);
  // Whatever stage noticed the request (the run, the settling run, the equilibrium search),
  // and however it reported it, the result is not the sample's.
  r.interrupted = stop_requested();
  return r;
}

std::string samples_csv_header(const StudyDesign& d) {
  std::string h = "sample";
  for (const auto& n : d.input_names()) h += "," + n;
  for (const SampleColumn& c : sample_columns())
    if (has_sample_column(d, c)) h += "," + std::string(c.name);
  return h;
}

std::string samples_csv_row(const StudyDesign& d, const SampleResult& r) {
  if (r.interrupted) throw std::logic_error("sample " + std::to_string(r.inputs.index) + " was interrupted: it has no row");
  std::string out = std::to_string(r.inputs.index);
  for (double v : r.inputs.values) put_number(out, v);
  for (const SampleColumn& c : sample_columns()) {
    if (!has_sample_column(d, c)) continue;
    switch (c.kind) {
      case ColumnKind::number: put_number(out, c.number(r)); break;
      case ColumnKind::text: put_text(out, c.text(r)); break;
      case ColumnKind::quoted: {
        const std::string s = c.text(r);
        if (s.empty()) out += ',';
        else put_quoted(out, s);
        break;
      }
    }
  }
  out += '\n';
  return out;
}

}  // namespace softpinch::studies
