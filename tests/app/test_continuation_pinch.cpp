// Continuation of the pinch's X_d (app/continuation_branch.hpp on analysis/continuation.hpp
// and analysis/equilibrium_branch.hpp): branch points against independent polishes and the
// starting solve, the family's four zero eigenvalues, the Hopf point of the undamped spin
// along the stiffness against the linearisation, the c_φ*(k) curve and two simulations that
// straddle it, and a branch that ends, named, at a §4 condition.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "softpinch/analysis/hopf.hpp"
#include "softpinch/app/continuation.hpp"
#include "softpinch/app/continuation_branch.hpp"
#include "softpinch/io/initial_state.hpp"
#include "softpinch/io/input_text.hpp"
#include "spin_envelope.hpp"
#include "test_files.hpp"

namespace softpinch {
namespace {

using namespace softpinch::analysis;
using app::ContinuationRequest;
using app::ContinuationResult;

// Scaled size of δ: radians, and metres / 1 cm (the branch's own scales).
double scaled(const Vec9<double>& d) {
  return std::max({d.head<3>().cwiseAbs().maxCoeff(), d.segment<3>(3).cwiseAbs().maxCoeff() / 0.01,
                   d.tail<3>().cwiseAbs().maxCoeff()});
}

ContinuationRequest request(const std::string& spec, const std::vector<std::string>& sets = {}) {
  ContinuationRequest r;
  r.scenario = io::load_scenario("paper");
  for (const auto& s : sets) io::apply_setting(r.scenario, s);
  io::validate_scenario(r.scenario);
  app::parse_parameter_range(spec, r.scenario, r);
  r.equilibrium.solver = EquilibriumSolver::nlopt;
  r.options.ds_max = 0.05;
  return r;
}

// The undamped (rolling) stiffness branch from the paper's X_d down to k = 2e4: the spin mode
// turns from growing (Re λ ≈ +2e-3 /s at 3e5) to decaying on the way.
const ContinuationResult& stiffness_branch() {
  static const ContinuationResult r = app::run_continuation(request("k=3e5:2e4", {"c_phi=0"}));
  return r;
}

TEST(ContinuationPinch, BranchPointsAreEquilibriaThatPolishesKeep) {
  const ContinuationResult& r = stiffness_branch();
  ASSERT_EQ(r.status, app::ContinuationStatus::done) << r.message;
  ASSERT_EQ(r.branch.end, BranchEnd::reached_end) << r.branch.end_detail;
  ASSERT_GE(r.branch.points.size(), 5u);
  EXPECT_EQ(r.branch.points.back().p, 2e4);
  const EquilibriumBranchProblem problem(r.base_model, parse_branch_parameter("k"));
  // The first point is the starting solve.
  EXPECT_LT(scaled(local_difference(r.start.X, r.branch.points.front().X)), 1e-9);
  for (const auto& pt : r.branch.points) {
    const Model m = problem.model_at(pt.p);
    const Equilibrium e = polish_equilibrium(m, pt.X);
    EXPECT_TRUE(e.converged) << "k = " << pt.p;
    EXPECT_LT(scaled(local_difference(pt.X, e.X)), 1e-9) << "k = " << pt.p;
    EXPECT_LE(balance_residual(m, pt.X), 1e-10) << "k = " << pt.p;
    // The family's four zero eigenvalues, and the ten others away from zero.
    EXPECT_TRUE(pt.zeros_ok) << "k = " << pt.p << ": zero ratio " << pt.zero_ratio;
    EXPECT_EQ(pt.eigenvalues.size(), 10);
    const StabilityReport s = analyse_stability(m, pt.X);
    EXPECT_EQ(s.zero_count, 4) << "k = " << pt.p;
  }
}

TEST(ContinuationPinch, HopfPointWhereTheUndampedSpinModeCrosses) {
  const ContinuationResult& r = stiffness_branch();
  ASSERT_EQ(r.branch.special.size(), 1u);
  const auto& h = r.branch.special.front();
  EXPECT_EQ(h.type, SpecialPointType::hopf);
  EXPECT_TRUE(h.refined);
  EXPECT_LE(h.precision, 1e-10);
  const EquilibriumBranchProblem problem(r.base_model, parse_branch_parameter("k"));
  // The linearisation at the located point: the spin mode on the imaginary axis.
  const StabilityReport s = analyse_stability(problem.model_at(h.p), h.X);
  EXPECT_LT(std::abs(s.spin.eigenvalue.real()), 1e-8 * std::abs(s.spin.eigenvalue)) << s.spin.eigenvalue;
  EXPECT_NEAR(s.spin.eigenvalue.imag(), h.eigenvalue.imag(), 1e-8 * std::abs(h.eigenvalue));
  // Unstable above it, stable below (the branch runs downwards).
  for (const auto& pt : r.branch.points) EXPECT_EQ(pt.stable, pt.p < h.p) << "k = " << pt.p;
  // The two-parameter curve c_φ*(k) at the branch points reaches 0 exactly there.
  std::vector<CurveInput> inputs;
  for (const auto& pt : r.branch.points) inputs.push_back({pt.p, problem.model_at(pt.p), pt.X});
  const std::vector<HopfCurvePoint> curve = damping_hopf_curve(inputs);
  const std::vector<HopfCurveZero> zeros = hopf_curve_zeros(curve);
  ASSERT_EQ(zeros.size(), 1u);
  EXPECT_GT(h.p, zeros[0].low);
  EXPECT_LT(h.p, zeros[0].high);
  for (const auto& c : curve)
    EXPECT_EQ(c.hopf.status == HopfStatus::located, c.parameter > h.p) << "k = " << c.parameter;
}

// Two simulations at c_φ = 0 straddle the Hopf point: from the branch's X_d at k = 3e5 (above
// it) and at k = 2e4 (below), started along the spin mode. The spin grows above and decays
// below, at the rates of the linearisation (+2.2e-3 and −1.5e-4 /s: over 60 s the amplitude
// changes by +14 % and −0.9 %); the budget of the fitted rate is that of test_hopf (integration and peak fitting
// ~1e-7, the O(a²) nonlinearity ~2e-7 of the rate at a = 1e-3 rad/s): tolerance 1e-4 of it.
TEST(ContinuationPinch, SimulationsStraddlingTheHopfPointGrowAndDecayAtThePredictedRates) {
  const ContinuationResult& r = stiffness_branch();
  const EquilibriumBranchProblem problem(r.base_model, parse_branch_parameter("k"));
  const auto& above = r.branch.points.front();
  const auto& below = r.branch.points.back();
  for (const auto* pt : {&above, &below}) {
    const Model m = problem.model_at(pt->p);
    const double predicted = analyse_stability(m, pt->X).spin.eigenvalue.real();
    const test::SpinEnvelope env = test::spin_envelope(m, pt->X, 0.0, 1e-3, 60);
    ASSERT_EQ(env.status, Status::held);
    ASSERT_GT(env.t.size(), 100u);
    const double rate = test::slope(env.t, env.log_amplitude);
    EXPECT_NEAR(rate, predicted, 1e-4 * std::abs(predicted)) << "k = " << pt->p;
    if (pt == &above) EXPECT_GT(rate, 1e-4);
    else EXPECT_LT(rate, -1e-4);
  }
}

// The rolling branch is where the closed loop settles when the setting changes slowly: from
// X_d at k0, a closed-loop run at k0 (1 + ε) settles (and is polished) within O(ε²) of the
// rolling branch's point there, and O(ε) from the family-normal branch's. ε = 1e-3
// (measured: moved 4.6e-5, rolling off by 5.6e-10, family-normal by 4.5e-5).
TEST(ContinuationPinch, RollingBranchIsWhereTheClosedLoopSettles) {
  const double k0 = 3e5, k1 = k0 * (1 + 1e-3);
  ContinuationRequest rolling = request("k=3e5:" + io::format_number(k1));
  rolling.phase = BranchPhase::rolling;
  ContinuationRequest normal = rolling;
  normal.phase = BranchPhase::family_normal;
  const ContinuationResult rn = app::run_continuation(normal), rr = app::run_continuation(rolling);
  ASSERT_EQ(rn.branch.end, BranchEnd::reached_end) << rn.message;
  ASSERT_EQ(rr.branch.end, BranchEnd::reached_end) << rr.message;
  ASSERT_EQ(rr.branch.points.back().p, k1);
  // The steps satisfy the rolling constraints (at the step's midpoint, so at either end up to
  // second order in the step; a family-normal step breaks them at first order).
  const EquilibriumBranchProblem problem(rr.base_model, parse_branch_parameter("k"), 0.01, BranchPhase::rolling);
  for (size_t i = 1; i < rr.branch.points.size(); ++i) {
    const auto& a = rr.branch.points[i - 1];
    const Vec9<double> d = local_difference(a.X, rr.branch.points[i].X);
    const Eigen::MatrixXd A = problem.phase_rows(a.X, a.p);
    EXPECT_LT((A * d).cwiseAbs().maxCoeff(), 1e-6 * d.norm()) << "step " << i;
  }
  // The closed loop at k1 from X_d(k0) at rest, to rest.
  const Model m1 = problem.model_at(k1);
  SimulationOptions o;
  o.t_end = 60;
  o.dt_out = 0;
  const SimulationResult run = simulate(m1, make_state(rr.start.X, Vec5<double>(Vec5<double>::Zero())), o);
  ASSERT_EQ(run.status, Status::held);
  const Equilibrium settled = polish_equilibrium(m1, configuration_of(run.final_state));
  ASSERT_TRUE(settled.converged);
  const double moved = scaled(local_difference(rr.start.X, settled.X));
  const double err_rolling = scaled(local_difference(rr.branch.points.back().X, settled.X));
  const double err_normal = scaled(local_difference(rn.branch.points.back().X, settled.X));
  RecordProperty("moved", io::format_number(moved));
  RecordProperty("rolling_error", io::format_number(err_rolling));
  RecordProperty("family_normal_error", io::format_number(err_normal));
  EXPECT_GT(moved, 1e-6);
  EXPECT_LT(err_rolling, 1e-3 * moved) << "moved " << moved << ", rolling " << err_rolling << ", normal " << err_normal;
  EXPECT_GT(err_normal, 0.5 * moved) << "moved " << moved << ", rolling " << err_rolling << ", normal " << err_normal;
}

TEST(ContinuationPinch, BranchEndsNamedAtAPhysicalCondition) {
  // Heavier and heavier objects: the grip lets go (a tip's compression reaches 0).
  ContinuationRequest req = request("M=0.04:2");
  req.options.max_steps = 2000;
  const ContinuationResult r = app::run_continuation(req);
  ASSERT_EQ(r.status, app::ContinuationStatus::done) << r.message;
  EXPECT_EQ(r.branch.end, BranchEnd::stopped_at_condition);
  EXPECT_EQ(r.branch.end_detail, "contact_lost");
  const auto& last = r.branch.points.back();
  EXPECT_GT(last.p, 0.04);
  EXPECT_LT(last.p, 2);
  const EquilibriumBranchProblem problem(r.base_model, parse_branch_parameter("M"));
  const Model m = problem.model_at(last.p);
  Workspace<double> ws;
  compute_positions(m, last.X, ws);
  const Margins mg = physical_margins(m, ws.geo);
  const double smallest = *std::min_element(mg.value.begin(), mg.value.end());
  EXPECT_GT(smallest, 0);     // still physical ...
  EXPECT_LT(smallest, 1e-9);  // ... at the boundary, to the refinement's precision [m]
}

// The undamped stiffness branch k = 3e5 → 3e4 with the default steps and path tolerance, from
// the paper's X_d (found at its c_φ = 1e-3) and from X_d found at c_φ = 0 (docs/continuation.md,
// "Path error"): the Hopf point's k_error and that of the zero of c_φ*(k) cover the difference
// to a run at 1/8 of the step, by at most 10 times it. The steps vary thirtyfold along this
// branch, so the finer run is the same control at 1/64 of the tolerance (second order: 1/8
// of each step); what is compared is where the two runs put the point, not their estimates.
TEST(ContinuationPinch, HopfPointErrorsCoverTheRunAtAnEighthOfTheStep) {
  const io::Scenario paper = io::load_scenario("paper");
  const io::InitialState init = io::initial_state(paper);
  const Equilibrium paper_eq = find_equilibrium(init.model, init.pose.X);
  ASSERT_TRUE(paper_eq.converged) << paper_eq.message;
  for (const bool from_paper : {true, false}) {
    SCOPED_TRACE(from_paper ? "the paper's X_d" : "X_d found at c_phi = 0");
    ContinuationRequest req = request("k=3e5:3e4", {"c_phi=0"});
    req.options = ContinuationOptions{};
    req.equilibrium.solver = EquilibriumSolver::ipopt;
    if (from_paper) req.at = paper_eq.X;
    app::ContinuationOutputOptions outputs;
    outputs.hopf_curve = true;
    outputs.plot = false;
    outputs.quiet = true;
    const app::ContinuationReport r =
        app::continuation_into(req, outputs, test::fresh_dir(from_paper ? "path_error_paper" : "path_error_zero"));
    const auto& br = r.result.branch;
    ASSERT_EQ(br.end, BranchEnd::reached_end) << br.end_detail;
    EXPECT_LE(br.max_path_error, br.path_tolerance);
    ASSERT_EQ(br.special.size(), 1u);
    const auto& h = br.special[0];
    EXPECT_TRUE(h.refined);
    ASSERT_EQ(r.zeros.size(), 1u);
    EXPECT_TRUE(r.zeros[0].refined) << r.zeros[0].message;

    ContinuationRequest fine = req;
    fine.options.path_tolerance = req.options.path_tolerance / 64;
    fine.options.max_steps = 100000;
    const ContinuationResult f = app::run_continuation(fine);
    ASSERT_EQ(f.branch.special.size(), 1u);
    EXPECT_GT(f.branch.steps, 6 * br.steps);
    const double k_fine = f.branch.special[0].p;
    const double d = std::abs(h.p - k_fine), dz = std::abs(r.zeros[0].parameter - k_fine);
    EXPECT_GE(h.error, d) << "k_H = " << h.p << ", at 1/8 of the step " << k_fine;
    EXPECT_LE(h.error, 10 * d) << "k_H = " << h.p << ", at 1/8 of the step " << k_fine;
    EXPECT_GE(r.zeros[0].error, dz) << "zero at " << r.zeros[0].parameter;
    EXPECT_LE(r.zeros[0].error, 10 * dz) << "zero at " << r.zeros[0].parameter;
    // Good to 1e-5 of k with the defaults.
    EXPECT_LE(d, 1e-5 * k_fine);
    RecordProperty(from_paper ? "paper_k_hopf" : "zero_k_hopf", std::to_string(h.p) + " +- " + std::to_string(h.error) +
                                                                    ", 1/8 step: " + std::to_string(k_fine));
  }
}

TEST(ContinuationPinch, SettingsOutsideTheBalanceAreRefused) {
  const ContinuationResult r = app::run_continuation(request("c_phi=1e-3:1"));
  EXPECT_EQ(r.status, app::ContinuationStatus::setting_not_in_balance);
  EXPECT_TRUE(r.branch.points.empty());
}

TEST(ContinuationPinch, RangesAreChecked) {
  io::Scenario s = io::load_scenario("paper");
  ContinuationRequest req;
  EXPECT_THROW(app::parse_parameter_range("k=3e5", s, req), io::ScenarioError);
  EXPECT_THROW(app::parse_parameter_range("k=3e5:3e5", s, req), io::ScenarioError);
  EXPECT_THROW(app::parse_parameter_range("k=3e5:-1", s, req), io::ScenarioError);
  EXPECT_THROW(app::parse_parameter_range("stiffness=1:2", s, req), io::ScenarioError);
  // START builds the pose: a stiffness whose Δx_d exceeds the tip radius is refused there.
  EXPECT_THROW(app::parse_parameter_range("k=1e3:3e5", s, req), io::ScenarioError);
  app::parse_parameter_range("k=3e5:1e3", s, req);  // ... but may be aimed at
  EXPECT_EQ(req.start, 3e5);
  EXPECT_EQ(req.stop, 1e3);
}

}  // namespace
}  // namespace softpinch
