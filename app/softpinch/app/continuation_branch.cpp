#include "softpinch/app/continuation_branch.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "softpinch/enum_names.hpp"
#include "softpinch/observables.hpp"
#include "softpinch/app/stability.hpp"
#include "softpinch/analysis/balance.hpp"
#include "softpinch/io/initial_state.hpp"
#include "softpinch/io/input_text.hpp"
#include "softpinch/stopwatch.hpp"

namespace softpinch::app {

namespace {

// The scenario with the setting at VALUE (every field it sets).
io::Scenario with_value(const io::Scenario& s, const analysis::BranchParameter& param, double value) {
  io::Scenario t = s;
  for (const std::string& f : param.fields) io::find_setting(f)->set(t, value);
  return t;
}

}  // namespace

constexpr Named<ContinuationStatus> kContinuationStatusNames[] = {
    {ContinuationStatus::done, "done"}, {ContinuationStatus::start_not_converged, "start_not_converged"},
    {ContinuationStatus::start_not_physical, "start_not_physical"},
    {ContinuationStatus::setting_not_in_balance, "setting_not_in_balance"},
    {ContinuationStatus::interrupted, "interrupted"}, {ContinuationStatus::failed, "failed"}};

std::string_view continuation_status_name(ContinuationStatus s) { return name_in(kContinuationStatusNames, s); }

namespace {
// STOP as the --param text wrote it.
std::string range_stop_text(const std::string& spec) { return spec.substr(spec.rfind(':') + 1); }
}  // namespace

void parse_parameter_range(const std::string& spec, const io::Scenario& s, ContinuationRequest& request) {
  const std::string shown_spec = "--param " + io::shown(spec);
  auto bad = [&](const std::string& why) {
    return io::ScenarioError(shown_spec + ": " + why + "; allowed is NAME=START:STOP with START != STOP");
  };
  const auto eq = spec.find('=');
  if (eq == std::string::npos) throw bad("no '='");
  try {
    request.parameter = analysis::parse_branch_parameter(spec.substr(0, eq));
  } catch (const InvalidValue& e) {
    throw io::ScenarioError(e.what());
  }
  // START replaces the scenario's value of the setting: an override of it would be ignored.
  for (const std::string& o : s.overrides) {
    const std::string name = o.substr(0, o.find('='));
    if (std::find(request.parameter.fields.begin(), request.parameter.fields.end(), name) != request.parameter.fields.end())
      throw io::ScenarioError("--set " + io::shown(o) + " beside " + shown_spec + ": the branch starts at " + name +
                              " = START, which replaces it; remove the --set (or start the branch there)");
  }
  const std::string range = spec.substr(eq + 1);
  const auto colon = range.find(':');
  if (colon == std::string::npos || range.find(':', colon + 1) != std::string::npos)
    throw bad("expected START:STOP after '='");
  const std::optional<double> start = io::parse_number(range.substr(0, colon)), stop = io::parse_number(range.substr(colon + 1));
  if (!start || !std::isfinite(*start)) throw bad("START '" + io::shown(range.substr(0, colon)) + "' is not a finite number");
  if (!stop || !std::isfinite(*stop)) throw bad("STOP '" + io::shown(range.substr(colon + 1)) + "' is not a finite number");
  if (*start == *stop) throw bad("START = STOP");
  // Steps are scaled by |START|, and where a setting vanishes the rest point may be degenerate
  // (at g = 0 the balance has a fifth zero eigenvalue): such a branch reported folds at
  // g ~ 1e-30 that are not there. It may end at 0.
  if (*start == 0) {
    const std::string name = spec.substr(0, eq), small = io::format_digits(*stop / 1000, 2);
    throw io::ScenarioError(shown_spec + ": START = 0: a branch does not start where its setting vanishes (steps are "
                            "scaled by |START|, and the rest point may be degenerate there); start near 0 (" + name +
                            "=" + small + ":" + range_stop_text(spec) + ") or end there (" + name + "=" +
                            range_stop_text(spec) + ":0)");
  }
  // START builds the initial pose, so the whole scenario must hold there; along the branch
  // and at STOP only the parameters' own ranges apply (the §4 conditions end the branch).
  try {
    io::validate_scenario(with_value(s, request.parameter, *start));
  } catch (const io::ScenarioError& e) {
    throw io::ScenarioError(shown_spec + ": START, " + e.what());
  }
  try {
    validate(with_value(s, request.parameter, *stop).params);
  } catch (const InvalidValue& e) {
    throw io::ScenarioError(shown_spec + ": STOP, " + e.what());
  }
  request.start = *start;
  request.stop = *stop;
}

void set_stored_start(const std::string& file, ContinuationRequest& req) {
  const Configuration<double> X = read_configuration(file);
  const io::Scenario s = with_value(req.scenario, req.parameter, req.start);
  const io::InitialState init = io::initial_state(s);
  check_stored_equilibrium(file, s, init.model, X,
                           "the scenario at " + req.parameter.name + " = " + io::format_number(req.start));
  req.at = X;
  req.at_file = file;
}

BranchPointReport report_point(const analysis::EquilibriumBranchProblem& problem, const Configuration<double>& X,
                               double p) {
  BranchPointReport r;
  const Model m = problem.model_at(p);
  r.stability = analysis::analyse_stability(m, X);
  r.balance_residual = analysis::balance_residual(m, X);
  Workspace<double> ws;
  const Observables o = observe(m, make_state(X, Vec5<double>(Vec5<double>::Zero())), ws);
  r.q = X.q;
  r.x = X.x;
  r.quat = X.quat;
  r.dx1 = o.dx1;
  r.dx2 = o.dx2;
  r.dY = o.Y1 - o.Y2;
  r.dZ = o.Z1 - o.Z2;
  r.M_hat_error = o.M_hat - m.p.M;
  return r;
}

ContinuationResult run_continuation(
    const ContinuationRequest& request,
    const std::function<bool(const analysis::BranchPoint<Configuration<double>>&)>& on_point) noexcept {
  const auto t0 = std::chrono::steady_clock::now();
  ContinuationResult out;
  try {
    const io::Scenario s = with_value(request.scenario, request.parameter, request.start);
    std::optional<io::InitialState> init;
    try {
      init.emplace(io::initial_state(s));
    } catch (const std::exception& e) {
      out.status = ContinuationStatus::start_not_physical;
      out.message = std::string("the initial pose at ") + request.parameter.name + " = " +
                    io::format_number(request.start) + ": " + e.what();
      return out;
    }
    out.base_model = init->model;
    out.start = request.at ? analysis::polish_equilibrium(init->model, *request.at, request.equilibrium)
                           : analysis::find_equilibrium(init->model, init->pose.X, request.equilibrium);
    // A stored point outside the physical region is bad input, as stability --at says.
    if (request.at && out.start.failure == analysis::EquilibriumFailure::starting_point_not_physical) {
      out.status = ContinuationStatus::start_not_physical;
      out.message = "--at " + io::shown(request.at_file, 200) + ": " + out.start.message;
      out.wall_seconds = seconds_since(t0);
      return out;
    }
    if (!out.start.converged) {
      out.status = ContinuationStatus::start_not_converged;
      out.message = "the equilibrium at " + request.parameter.name + " = " + io::format_number(request.start) + ": " +
                    out.start.message;
      out.wall_seconds = seconds_since(t0);
      return out;
    }
    const analysis::EquilibriumBranchProblem problem(init->model, request.parameter, 0.01, request.phase);
    if (!analysis::parameter_moves_equilibrium(problem, out.start.X, request.start)) {
      out.status = ContinuationStatus::setting_not_in_balance;
      out.message = request.parameter.name +
                    " does not enter the balance N(X)^T grad V(X) = 0, so X_d does not move with it (a damping, an "
                    "inertia or a face size); `softpinch stability --sweep` follows such a setting at a fixed X_d";
      out.wall_seconds = seconds_since(t0);
      return out;
    }
    bool stopped = false;
    const auto t1 = std::chrono::steady_clock::now();
    out.branch = analysis::continue_branch(problem, out.start.X, request.start, request.stop, request.options,
                                           [&](const analysis::BranchPoint<Configuration<double>>& pt) {
                                             if (on_point && !on_point(pt)) {
                                               stopped = true;
                                               return false;
                                             }
                                             return true;
                                           });
    out.branch_seconds = seconds_since(t1);
    if (stopped || out.branch.end == analysis::BranchEnd::interrupted) {
      out.status = ContinuationStatus::interrupted;
      out.message = "stopped";
      out.wall_seconds = seconds_since(t0);
      return out;
    }
    for (const auto& pt : out.branch.points) out.reports.push_back(report_point(problem, pt.X, pt.p));
    for (const auto& sp : out.branch.special) out.special_reports.push_back(report_point(problem, sp.X, sp.p));
    out.status = ContinuationStatus::done;
    out.message = std::string(analysis::branch_end_name(out.branch.end)) +
                  (out.branch.end_detail.empty() ? "" : ": " + out.branch.end_detail);
  } catch (const std::exception& e) {
    out.status = ContinuationStatus::failed;
    out.message = e.what();
  }
  out.wall_seconds = seconds_since(t0);
  return out;
}

}  // namespace softpinch::app
