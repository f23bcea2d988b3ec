// One continuation of X_d along a setting (`softpinch continuation`): the starting
// equilibrium, the branch (analysis/continuation.hpp on analysis/equilibrium_branch.hpp),
// and, at every branch point, the linearisation that says what the point is (the spin mode,
// the verdict) — with no I/O, so the command, the tests and other studies share it.
//
// The start. The scenario with the setting at START gives the initial pose, the model
// (whose controller references the pose's joint angles) and X_d by the minimising movement
// (equilibrium.hpp); the branch follows that model with only the setting changed.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "softpinch/analysis/continuation.hpp"
#include "softpinch/analysis/equilibrium.hpp"
#include "softpinch/analysis/equilibrium_branch.hpp"
#include "softpinch/analysis/stability.hpp"
#include "softpinch/io/scenario.hpp"

namespace softpinch::app {

struct ContinuationRequest {
  io::Scenario scenario;                  // checked, the setting not yet at START
  analysis::BranchParameter parameter;
  double start = 0, stop = 0;
  analysis::BranchPhase phase = analysis::BranchPhase::rolling;
  analysis::ContinuationOptions options;
  analysis::EquilibriumOptions equilibrium;
  // --at FILE: the branch starts at this stored equilibrium (polished at START) instead of
  // the one the minimising movement reaches from the pose; at_file names it.
  std::optional<Configuration<double>> at;
  std::string at_file;
};

// --at FILE for REQUEST (its scenario, parameter and START already set): reads the point
// (stability.hpp's formats) and refuses one whose balance residual at START exceeds
// kStoredEquilibriumResidual (check_stored_equilibrium). Throws ScenarioError naming --at,
// the residual and the limit.
void set_stored_start(const std::string& file, ContinuationRequest& request);

// NAME=START:STOP on scenario S: the setting, its range (START ≠ STOP, both finite and
// allowed for the setting on S). Throws ScenarioError naming --param, the text and the rule.
void parse_parameter_range(const std::string& spec, const io::Scenario& s, ContinuationRequest& request);

// What the linearisation says at one branch point.
struct BranchPointReport {
  analysis::StabilityReport stability;
  double balance_residual = 0;
  Vec3<double> q = Vec3<double>::Zero(), x = Vec3<double>::Zero();
  Vec4<double> quat = Vec4<double>::UnitX();
  double dx1 = 0, dx2 = 0, dY = 0, dZ = 0, M_hat_error = 0;  // Δx_i, Y1 − Y2, Z1 − Z2, M̂ − M
};

enum class ContinuationStatus { done, start_not_converged, start_not_physical, setting_not_in_balance, interrupted, failed };
std::string_view continuation_status_name(ContinuationStatus s);

struct ContinuationResult {
  ContinuationStatus status = ContinuationStatus::failed;
  std::string message;
  Model base_model{Parameters{}};             // the scenario at START
  analysis::Equilibrium start;               // X_d at START
  analysis::Branch<Configuration<double>> branch;
  std::vector<BranchPointReport> reports;    // one per branch point
  std::vector<BranchPointReport> special_reports;  // one per special point
  double wall_seconds = 0;                   // the whole run
  double branch_seconds = 0;                 // continue_branch alone
};

// The model at p and what its linearisation says at X.
BranchPointReport report_point(const analysis::EquilibriumBranchProblem& problem, const Configuration<double>& X,
                               double p);

// Runs REQUEST; ON_POINT sees every accepted point (returning false stops the branch, as an
// interrupt). No exception escapes.
ContinuationResult run_continuation(const ContinuationRequest& request,
                                    const std::function<bool(const analysis::BranchPoint<Configuration<double>>&)>&
                                        on_point = {}) noexcept;

}  // namespace softpinch::app
