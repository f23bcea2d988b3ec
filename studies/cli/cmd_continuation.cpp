// softpinch continuation: X_d followed along one setting, with its folds and Hopf points
// (studies/continuation_run.hpp; the method in analysis/continuation.hpp).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>

#include "commands.hpp"
#include "softpinch/studies/continuation_outputs.hpp"
#include "softpinch/studies/continuation_run.hpp"
#include "softpinch/analysis/hopf.hpp"
#include "softpinch/studies/exit_codes.hpp"
#include "softpinch/studies/hopf_outputs.hpp"
#include "softpinch/studies/input_text.hpp"
#include "softpinch/studies/interrupt.hpp"
#include "softpinch/studies/output_file.hpp"
#include "softpinch/studies/progress.hpp"

namespace softpinch::cli {

namespace {

struct ContinuationArgs {
  ScenarioArgs scenario;
  std::string param, ds, ds_max, max_steps, out, solver = "ipopt", observable = "dx1", hopf_curve, over,
              phase = "rolling", phase_at = "midpoint";
  bool no_plot = false, quiet = false;
};

// A positive number of an option, in the toolkit's number grammar.
double positive_option(const std::string& name, const std::string& text) {
  const std::optional<double> v = studies::parse_number(text);
  if (!v || !std::isfinite(*v) || !(*v > 0))
    throw studies::ScenarioError(name + " = " + studies::shown(text) + ": allowed is a finite number > 0");
  return *v;
}

int run_continuation_command(const ContinuationArgs& a) {
  studies::install_interrupt_handlers();
  // Every input is checked before anything is computed or written.
  studies::ContinuationRequest req;
  req.scenario = resolve_scenario(a.scenario);
  if (a.param.empty()) throw studies::ScenarioError("--param: missing; allowed is NAME=START:STOP, e.g. k=3e5:2e4");
  studies::parse_parameter_range(a.param, req.scenario, req);
  if (!a.ds_max.empty()) req.options.ds_max = positive_option("--ds-max", a.ds_max);
  if (!a.ds.empty()) {
    req.options.ds = positive_option("--ds", a.ds);
    if (!a.ds_max.empty() && req.options.ds > req.options.ds_max)
      throw studies::ScenarioError("--ds = " + studies::shown(a.ds) + ": allowed is at most --ds-max = " +
                                   studies::shown(a.ds_max));
    req.options.ds_max = std::max(req.options.ds_max, req.options.ds);
  } else {
    req.options.ds = std::min(req.options.ds, req.options.ds_max);
  }
  if (!a.max_steps.empty()) {
    const std::optional<long long> n = studies::parse_count(a.max_steps);
    if (!n || *n < 1 || *n > 1000000)
      throw studies::ScenarioError("--max-steps = " + studies::shown(a.max_steps) +
                                   ": allowed is a whole number from 1 to 1000000");
    req.options.max_steps = static_cast<int>(*n);
  }
  req.equilibrium.solver = analysis::parse_solver(a.solver);
  req.phase = analysis::parse_branch_phase(a.phase);
  req.options.phase = *analysis::parse_phase_condition(a.phase_at);  // CLI::IsMember checked it
  const auto& obs = studies::branch_observables();
  if (std::find(obs.begin(), obs.end(), a.observable) == obs.end()) {
    std::string list;
    for (const auto& o : obs) list += (list.empty() ? "" : ", ") + o;
    throw studies::ScenarioError("--observable = " + studies::shown(a.observable) + ": allowed is one of " + list);
  }
  if (!a.hopf_curve.empty() && a.hopf_curve != "c_phi")
    throw studies::ScenarioError("--hopf-curve " + studies::shown(a.hopf_curve) +
                                 ": no Hopf curve is located in it; allowed is c_phi");
  if (!a.over.empty() && a.hopf_curve.empty())
    throw studies::ScenarioError("--over " + studies::shown(a.over) + ": draws the Hopf curve over a study; it needs "
                                 "--hopf-curve c_phi");
  // The study is read (and its axes checked) before anything runs.
  if (!a.over.empty()) studies::read_stiffness_damping_map(a.over, req.parameter.name);
  const std::filesystem::path dir = output_directory(a.out, req.scenario);
  studies::ensure_writable_directory(dir);

  const double span = std::abs(req.stop - req.start);
  studies::Progress progress("continuation " + req.scenario.name + " along " + req.parameter.name, 100, "% of the range",
                             studies::Progress::style_for(a.quiet));
  const studies::ContinuationResult result =
      studies::run_continuation(req, [&](const analysis::BranchPoint<Configuration<double>>& pt) {
        progress.update(std::min(100.0, 100.0 * std::abs(pt.p - req.start) / span));
        return !studies::interrupted();
      });
  progress.finish();
  studies::throw_if_interrupted();
  using studies::ContinuationStatus;
  if (result.status == ContinuationStatus::setting_not_in_balance) {
    std::fprintf(stderr, "softpinch: --param %s: %s; nothing written\n", studies::shown(a.param).c_str(),
                 result.message.c_str());
    return studies::kExitBadInput;
  }
  if (result.status == ContinuationStatus::start_not_physical) {
    std::fprintf(stderr, "softpinch: %s; nothing written\n", result.message.c_str());
    return studies::kExitBadInput;
  }
  if (result.status != ContinuationStatus::done) {
    std::fprintf(stderr, "softpinch: not converged: %s; nothing written\n", result.message.c_str());
    return studies::kExitNotConverged;
  }

  studies::OutputSet outputs;
  studies::ContinuationFiles files = studies::write_continuation_files(outputs, dir, req, result);
  std::optional<studies::PlotResult> plot;
  if (a.no_plot) studies::retire_picture(outputs, dir / "bifurcation.gp", dir / "bifurcation.png");
  else plot = studies::plot_bifurcation(outputs, files, dir, req, result, a.observable);
  // The two-parameter curve c_φ*(p): the Hopf point in c_φ at every branch point (the
  // branch does not depend on c_φ, which V does not contain).
  std::vector<analysis::HopfCurvePoint> curve;
  std::vector<analysis::HopfCurveZero> zeros;
  std::optional<studies::HopfCurveFiles> curve_files;
  if (!a.hopf_curve.empty()) {
    const analysis::EquilibriumBranchProblem problem(result.base_model, req.parameter);
    std::vector<analysis::CurveInput> inputs;
    for (const auto& pt : result.branch.points) inputs.push_back({pt.p, problem.model_at(pt.p), pt.X});
    curve = analysis::damping_hopf_curve(inputs);
    zeros = analysis::hopf_curve_zeros(curve);
    curve_files = studies::stage_hopf_curve(
        outputs, dir, req.parameter.name, curve, zeros,
        a.over.empty() ? std::nullopt : std::optional<std::filesystem::path>(a.over), !a.no_plot,
        "softpinch continuation " + req.scenario.name + ": c_phi*(" + req.parameter.name + ")");
  }
  studies::throw_if_interrupted();
  outputs.commit();

  const auto& br = result.branch;
  std::printf("softpinch continuation  %s  (%s)\n", req.scenario.name.c_str(), req.scenario.source.string().c_str());
  std::printf("  start         X_d at %s = %s (%s, %.3g s), balance residual %.3g\n", req.parameter.name.c_str(),
              studies::format_number(req.start).c_str(), result.start.solver.c_str(), result.start.wall_seconds,
              result.start.balance_residual);
  std::printf("  branch        %zu points, %d steps (%d rejected), %.3g s; ended: %s\n", br.points.size(), br.steps,
              br.rejected_steps, result.branch_seconds, result.message.c_str());
  if (!br.points.empty())
    std::printf("  reached       %s = %s\n", req.parameter.name.c_str(), studies::format_number(br.points.back().p).c_str());
  for (size_t i = 0; i < br.special.size(); ++i) {
    const auto& sp = br.special[i];
    std::printf("  %-13s %s = %.12g (precision %.2g), eigenvalue %.6g %+.6gi 1/s\n",
                std::string(analysis::special_point_type_name(sp.type)).c_str(), req.parameter.name.c_str(), sp.p,
                sp.precision, sp.eigenvalue.real(), sp.eigenvalue.imag());
  }
  if (br.special.empty()) std::printf("  special       none (no fold, no Hopf crossing)\n");
  std::printf("  wrote         %s, %s, %s, %s\n", (dir / "branch.csv").string().c_str(),
              (dir / "branch_eigenvalues.csv").string().c_str(), (dir / "special_points.csv").string().c_str(),
              (dir / "branch.json").string().c_str());
  if (plot && plot->drawn) std::printf("  picture       %s\n", plot->image.string().c_str());
  else if (plot) std::printf("  picture       not drawn: %s\n", plot->message.c_str());
  if (curve_files) {
    int located = 0;
    for (const auto& c : curve) located += c.hopf.status == analysis::HopfStatus::located ? 1 : 0;
    std::printf("  hopf curve    c_phi* located at %d of %zu branch points\n", located, curve.size());
    for (const auto& z : zeros)
      std::printf("  c_phi* = 0    between %s = %s and %s (secant estimate %s); the branch at c_phi = 0 has its Hopf "
                  "point there\n",
                  req.parameter.name.c_str(), studies::format_number(z.low).c_str(),
                  studies::format_number(z.high).c_str(), studies::format_number(z.parameter).c_str());
    for (const auto& f : curve_files->written) std::printf("  wrote         %s\n", f.string().c_str());
    if (!curve_files->message.empty()) std::printf("  picture       not drawn: %s\n", curve_files->message.c_str());
  }
  if (!files.json_non_finite.empty() || files.csv_non_finite > 0) {
    std::fprintf(stderr, "softpinch: not converged: non-finite numbers in the outputs, written as nan/inf\n");
    return studies::kExitNotConverged;
  }
  using analysis::BranchEnd;
  if (br.end == BranchEnd::corrector_failed || br.end == BranchEnd::step_too_small || br.end == BranchEnd::error) {
    std::fprintf(stderr, "softpinch: not converged: the branch ended early (%s); what it reached is written\n",
                 result.message.c_str());
    return studies::kExitNotConverged;
  }
  return studies::kExitDone;
}

}  // namespace

Command add_continuation_command(CLI::App& app) {
  auto args = std::make_shared<ContinuationArgs>();
  CLI::App* sub = app.add_subcommand(
      "continuation", "follow X_d along one setting: the branch, its stability, folds and Hopf points");
  add_scenario_args(sub, args->scenario);
  sub->add_option("--param", args->param,
                  "the setting and its range, NAME=START:STOP (START above STOP runs downwards); NAME is a parameter "
                  "or k (k1 = k2), e.g. k=3e5:2e4")
      ->type_name("SPEC");
  sub->add_option("--ds", args->ds, "first step, in scaled arclength (setting / |START|, angles in rad, lengths / 1 cm)")
      ->type_name("S");
  sub->add_option("--ds-max", args->ds_max, "largest step, same units")->type_name("S");
  sub->add_option("--max-steps", args->max_steps, "most accepted steps (default 200)")->type_name("N");
  sub->add_option("--phase", args->phase,
                  "which member of the equilibrium family the branch follows: rolling (steps the rolling constraints "
                  "allow: where the closed loop settles as the setting changes slowly) or family-normal (steps "
                  "orthogonal to the family's tangent)")
      ->check(CLI::IsMember({"family-normal", "rolling"}))
      ->capture_default_str();
  sub->add_option("--phase-at", args->phase_at,
                  "where a step's phase conditions are taken: midpoint (of the predicted step; second order in the "
                  "step) or previous (the point before it; first order)")
      ->check(CLI::IsMember({"midpoint", "previous"}))
      ->capture_default_str();
  sub->add_option("--solver", args->solver, "solver of the starting equilibrium")
      ->check(CLI::IsMember({"ipopt", "nlopt"}))
      ->capture_default_str();
  sub->add_option("--observable", args->observable, "what the bifurcation picture shows of X_d (a column of branch.csv)")
      ->capture_default_str();
  sub->add_option("--hopf-curve", args->hopf_curve,
                  "also locate the Hopf point in c_phi at every branch point: the two-parameter curve c_phi*(setting) "
                  "(hopf_curve.csv, hopf_curve.png)")
      ->type_name("c_phi");
  sub->add_option("--over", args->over,
                  "draw the Hopf curve over this stiffness_damping_map study result (its folder); needs --hopf-curve")
      ->type_name("STUDY_DIR");
  add_out_option(sub, args->out);
  sub->add_flag("--no-plot", args->no_plot, "do not draw the bifurcation picture");
  sub->add_flag("--quiet", args->quiet, "no progress on stderr");
  return {sub, [args] { return run_continuation_command(*args); }};
}

}  // namespace softpinch::cli
