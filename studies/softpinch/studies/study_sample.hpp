// One sample of a study: its simulation, spin metrics, and optionally its equilibrium and
// linearised stability. evaluate_sample is a pure library call: no I/O, no exception escapes
// (a failure is a status of the result), and everything it writes lives in the caller's
// SampleWorkspace, so threads evaluate samples side by side with one workspace each.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "softpinch/analysis/stability.hpp"
#include "softpinch/simulator.hpp"
#include "softpinch/studies/study_design.hpp"

namespace softpinch::studies {

// Why a sample has no (complete) result. A sample whose run never started (bad input, pose,
// integration) has status "failed"; one whose equilibrium did not converge keeps its run's
// status and has no stability columns.
enum class SampleFailure { none, bad_input, pose_not_buildable, integration_failed, equilibrium_not_converged };
std::string_view sample_failure_name(SampleFailure f);  // "" for none

// The spin-rate record of a run, sampled every spin_sample_spacing seconds.
//   spin_peak      max |s(t)|
//   spin_rms_final RMS of s over the last second of the run (all of it if shorter)
//   t_spin_settle  the last sample time with |s| > 1 % of spin_peak; NaN when the last
//                  sample itself is above (the spin has not died down); 0 if never above
struct SpinMetrics {
  double peak = 0, rms_final = 0, t_settle = 0;
  bool settled() const { return !(t_settle != t_settle); }
};
SpinMetrics spin_metrics(const std::vector<double>& t, const std::vector<double>& spin);

struct SampleResult {
  SampleInputs inputs;
  bool simulated = false;           // the run started (status is the simulator's)
  Status status = Status::held;
  SampleFailure failure = SampleFailure::none;
  double t_stop = 0;
  SpinMetrics spin;
  double dx1 = 0, dx2 = 0, dY = 0, dZ = 0, M_hat = 0;  // at the end of the run
  double M_hat_error = 0;           // M̂ − M at the end of the run
  double energy_identity_error = 0, max_constraint_residual = 0;
  StateVector<double> final_state = StateVector<double>::Zero();
  // With stability.
  bool has_stability = false;
  std::string equilibrium_source;   // "own_run", "settled", "ipopt" or "nlopt"
  analysis::Verdict verdict = analysis::Verdict::marginal;
  double spectral_abscissa = 0, spin_frequency_hz = 0, spin_zeta = 0, balance_residual = 0;
  std::string error;                // one line, for a failed sample
  // A stop was requested (stop_request.hpp) before the sample ended: its result is not the
  // sample's and is never recorded (samples_csv_row refuses it); a resumed run evaluates it.
  bool interrupted = false;

  std::string_view status_text() const;  // the simulator's status, or "failed"
  bool held() const { return simulated && status == Status::held; }
  bool held_and_stable() const { return held() && has_stability && verdict == analysis::Verdict::stable_on_family; }
};

// Per-thread scratch: reused from sample to sample.
struct SampleWorkspace {
  Workspace<double> ws;
  std::vector<double> spin_t, spin_v;
  // A run of an explicit method whose stable step needs more steps than this fails as
  // bad_input before it starts (io::check_stable_steps; study --max-steps).
  double max_steps = 1e8;
};

// Receives the states the run samples (every spin_sample_spacing seconds), for a replay's
// trajectory. Called from the evaluating thread.
using SampleObserver = std::function<void(const Model&, double t, const StateVector<double>& y)>;

// Evaluates sample i of the design. Never throws; a stop request ends it early, interrupted.
SampleResult evaluate_sample(const StudyDesign& d, std::int64_t i, SampleWorkspace& w,
                             const SampleObserver& observer = {}) noexcept;

// samples.csv: the header, and one row of a result (numbers in shortest round-trip form,
// empty for none or non-finite; the error quoted). An interrupted result throws
// std::logic_error: it has no row.
std::string samples_csv_header(const StudyDesign& d);
std::string samples_csv_row(const StudyDesign& d, const SampleResult& r);

}  // namespace softpinch::studies
