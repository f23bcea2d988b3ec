#include "softpinch/app/continuation.hpp"

#include <algorithm>
#include <cmath>

#include "softpinch/io/input_text.hpp"
#include "softpinch/io/interrupt.hpp"
#include "softpinch/io/output_file.hpp"
#include "softpinch/io/output_folder.hpp"
#include "softpinch/io/progress.hpp"

namespace softpinch::app {

namespace {

// A positive number of an option, in the toolkit's number grammar.
double positive_option(const std::string& name, const std::string& text) {
  const std::optional<double> v = io::parse_number(text);
  if (!v || !std::isfinite(*v) || !(*v > 0))
    throw io::ScenarioError(name + " = " + io::shown(text) + ": allowed is a finite number > 0");
  return *v;
}

// --ds, --ds-max, --path-tol and --max-steps into OPTIONS.
void step_options(const ContinuationOptionsText& a, analysis::ContinuationOptions& options) {
  if (!a.ds_max.empty()) options.ds_max = positive_option("--ds-max", a.ds_max);
  // Below the smallest step the branch takes, it would end before its first point.
  if (!a.ds_max.empty() && options.ds_max < options.ds_min)
    throw io::ScenarioError("--ds-max = " + io::shown(a.ds_max) + ": allowed is at least the smallest step " +
                            io::format_number(options.ds_min));
  if (!a.ds.empty() && positive_option("--ds", a.ds) < options.ds_min)
    throw io::ScenarioError("--ds = " + io::shown(a.ds) + ": allowed is at least the smallest step " +
                            io::format_number(options.ds_min));
  if (!a.ds.empty()) {
    options.ds = positive_option("--ds", a.ds);
    if (!a.ds_max.empty() && options.ds > options.ds_max)
      throw io::ScenarioError("--ds = " + io::shown(a.ds) + ": allowed is at most --ds-max = " + io::shown(a.ds_max));
    options.ds_max = std::max(options.ds_max, options.ds);
  } else {
    options.ds = std::min(options.ds, options.ds_max);
  }
  if (!a.path_tol.empty()) options.path_tolerance = positive_option("--path-tol", a.path_tol);
  if (!a.max_steps.empty()) {
    const std::optional<long long> n = io::parse_count(a.max_steps);
    if (!n || *n < 1 || *n > 1000000)
      throw io::ScenarioError("--max-steps = " + io::shown(a.max_steps) +
                              ": allowed is a whole number from 1 to 1000000");
    options.max_steps = static_cast<int>(*n);
  }
}

// The branch's cost, bounded before it starts: a step moves the scaled parameter
// (p - START)/σ by at most its arclength, and no step is longer than --ds-max, so the range
// takes at least |STOP - START|/σ/ds_max steps; more than --max-steps never reaches STOP.
void check_branch_cost(const ContinuationOptionsText& a, const ContinuationRequest& req) {
  const analysis::ContinuationOptions& o = req.options;
  const double sigma = o.parameter_scale > 0 ? o.parameter_scale : req.start != 0 ? std::abs(req.start) : 1.0;
  const double scaled = std::abs(req.stop - req.start) / sigma;
  const double steps = std::ceil(scaled / o.ds_max);
  if (steps <= o.max_steps) return;
  const std::string ds_max = a.ds_max.empty() ? io::format_number(o.ds_max) + " (the default)" : io::shown(a.ds_max);
  const std::string max_steps =
      a.max_steps.empty() ? std::to_string(o.max_steps) + " (the default)" : io::shown(a.max_steps);
  throw io::ScenarioError("--param " + io::shown(a.param) + " with --ds-max " + ds_max + ": at least " +
                          io::count_text(steps) + " steps (|STOP - START|/|START| = " + io::format_digits(scaled, 3) +
                          " of scaled arclength, at most ds-max a step), more than --max-steps " + max_steps +
                          "; raise --ds-max, shorten the range, or raise --max-steps (at most 1000000, about "
                          "5 minutes)");
}

using BranchPoint = analysis::BranchPoint<Configuration<double>>;

// The point X at p, with E its estimated path error (scaled (u, π); empty: none) and the
// branch's tolerance, as a point of the Hopf curve: its estimate on the converged path moved
// by a factor that keeps rounding small against the move (analysis/continuation.hpp).
analysis::CurveInput curve_input(const analysis::EquilibriumBranchProblem& problem, const Configuration<double>& X,
                                 double p, const Eigen::VectorXd& E, const analysis::Branch<Configuration<double>>& br) {
  analysis::CurveInput in{p, problem.model_at(p), X, std::nullopt};
  const double norm = E.size() > 0 ? E.lpNorm<Eigen::Infinity>() : std::nan("");
  if (!(norm >= 0)) return in;
  const double factor = norm > 0 ? std::max(1.0, 1e-6 / norm) : 1.0;
  const int n = problem.dimension();
  const Eigen::VectorXd shift = -factor * E;
  const double pz = p + br.parameter_scale * shift[n];
  const Configuration<double> Z = problem.retract(X, Eigen::VectorXd(br.scales.cwiseProduct(shift.head(n))));
  in.converged = analysis::CurveShift{pz, problem.model_at(pz), Z, factor, norm <= br.path_tolerance};
  return in;
}

// The branch point at p between two of RESULT's points: the continuation's own step from the
// point before p (its arclength the original step's), which ends exactly at p with the
// branch's phase conditions, as a branch ends at STOP; its path error interpolated in the
// segment as the branch's own special points'. The step is not controlled again: it is
// shorter than the accepted one.
analysis::BranchPointAt branch_point_at(const analysis::EquilibriumBranchProblem& problem, const ContinuationRequest& req,
                                        const ContinuationResult& result) {
  return [&problem, &req, &result](double p) -> std::optional<analysis::CurveInput> {
    const auto& pts = result.branch.points;
    for (size_t k = 0; k + 1 < pts.size(); ++k) {
      if (!(std::min(pts[k].p, pts[k + 1].p) <= p && p <= std::max(pts[k].p, pts[k + 1].p))) continue;
      if (p == pts[k].p) return curve_input(problem, pts[k].X, p, pts[k].path_error_vector, result.branch);
      analysis::ContinuationOptions o = req.options;
      o.parameter_scale = result.branch.parameter_scale;
      o.ds = o.ds_max = std::max(pts[k + 1].arclength - pts[k].arclength, o.ds_min);
      o.max_steps = 8;
      o.path_tolerance = 0;
      const auto br = analysis::continue_branch(problem, pts[k].X, pts[k].p, p, o,
                                                [](const BranchPoint&) { return !io::interrupted(); });
      if (br.points.empty() || br.end != analysis::BranchEnd::reached_end || br.points.back().p != p) return std::nullopt;
      const Eigen::VectorXd E = analysis::path_error_at(pts[k], pts[k + 1], br.points.back().arclength, o.phase);
      return curve_input(problem, br.points.back().X, p, E, result.branch);
    }
    return std::nullopt;
  };
}

}  // namespace

ContinuationRequest continuation_request(const io::Scenario& s, const ContinuationOptionsText& a,
                                         ContinuationOutputOptions& outputs) {
  ContinuationRequest req;
  req.scenario = s;
  if (a.param.empty()) throw io::ScenarioError("--param: missing; allowed is NAME=START:STOP, e.g. k=3e5:2e4");
  parse_parameter_range(a.param, req.scenario, req);
  step_options(a, req.options);
  check_branch_cost(a, req);
  if (!a.at.empty()) set_stored_start(a.at, req);
  req.equilibrium.solver = analysis::parse_solver(a.solver);
  req.phase = analysis::parse_branch_phase(a.phase);
  const std::optional<analysis::PhaseCondition> phase_at = analysis::parse_phase_condition(a.phase_at);
  if (!phase_at)
    throw io::ScenarioError("--phase-at = " + io::shown(a.phase_at) + ": allowed is midpoint or previous");
  req.options.phase = *phase_at;
  const auto& obs = branch_observables();
  if (std::find(obs.begin(), obs.end(), a.observable) == obs.end()) {
    std::string list;
    for (const auto& o : obs) list += (list.empty() ? "" : ", ") + o;
    throw io::ScenarioError("--observable = " + io::shown(a.observable) + ": allowed is one of " + list);
  }
  if (!a.hopf_curve.empty() && a.hopf_curve != "c_phi")
    throw io::ScenarioError("--hopf-curve " + io::shown(a.hopf_curve) +
                            ": no Hopf curve is located in it; allowed is c_phi");
  if (!a.over.empty() && a.hopf_curve.empty())
    throw io::ScenarioError("--over " + io::shown(a.over) + ": draws the Hopf curve over a study; it needs "
                            "--hopf-curve c_phi");
  // The study is read (and its axes checked) before anything runs.
  if (!a.over.empty()) read_stiffness_damping_map(a.over, req.parameter.name);
  outputs.observable = a.observable;
  outputs.hopf_curve = !a.hopf_curve.empty();
  outputs.over = a.over.empty() ? std::nullopt : std::optional<std::filesystem::path>(a.over);
  return req;
}

bool ContinuationReport::ended_early() const {
  using analysis::BranchEnd;
  const BranchEnd end = result.branch.end;
  return end == BranchEnd::corrector_failed || end == BranchEnd::step_too_small || end == BranchEnd::error;
}

ContinuationReport continuation_into(const ContinuationRequest& req, const ContinuationOutputOptions& opt,
                                     const std::filesystem::path& dir) {
  const io::OutputFolder folder(dir);  // held through the writing (write_continuation shares it)
  const double span = std::abs(req.stop - req.start);
  io::Progress progress("continuation " + req.scenario.name + " along " + req.parameter.name, 100, "% of the range",
                        io::Progress::style_for(opt.quiet));
  ContinuationResult result = run_continuation(req, [&](const analysis::BranchPoint<Configuration<double>>& pt) {
    progress.update(std::min(100.0, 100.0 * std::abs(pt.p - req.start) / span));
    return true;
  });
  progress.finish();
  io::throw_if_interrupted();
  if (result.status != ContinuationStatus::done) {
    ContinuationReport report;
    report.dir = dir;
    report.result = std::move(result);
    return report;
  }
  return write_continuation(req, opt, std::move(result), dir);
}

ContinuationReport write_continuation(const ContinuationRequest& req, const ContinuationOutputOptions& opt,
                                      ContinuationResult result, const std::filesystem::path& dir) {
  const io::OutputFolder folder(dir);
  ContinuationReport report;
  report.dir = dir;
  report.result = std::move(result);
  io::OutputSet outputs;
  report.files = write_continuation_files(outputs, dir, req, report.result);
  if (opt.plot) report.plot = plot_bifurcation(outputs, report.files, dir, req, report.result, opt.observable);
  else io::retire_picture(outputs, dir / "bifurcation.gp", dir / "bifurcation.png");
  // The two-parameter curve c_φ*(p): the Hopf point in c_φ at every branch point (the
  // branch does not depend on c_φ, which V does not contain).
  if (opt.hopf_curve) {
    const analysis::EquilibriumBranchProblem problem(report.result.base_model, req.parameter, 0.01, req.phase);
    std::vector<analysis::CurveInput> inputs;
    for (const auto& pt : report.result.branch.points)
      inputs.push_back({pt.p, problem.model_at(pt.p), pt.X, std::nullopt});
    report.curve = analysis::damping_hopf_curve(inputs);
    io::throw_if_interrupted();  // the curve ended early
    report.zeros = analysis::hopf_curve_zeros(report.curve, branch_point_at(problem, req, report.result),
                                              kHopfZeroTolerance);
    report.curve_files = stage_hopf_curve(outputs, dir, req.parameter.name, report.curve, report.zeros, opt.over,
                                          opt.plot,
                                          "softpinch continuation " + req.scenario.name + ": c_phi*(" +
                                              req.parameter.name + ")");
  }
  io::throw_if_interrupted();
  outputs.commit();
  return report;
}

}  // namespace softpinch::app
