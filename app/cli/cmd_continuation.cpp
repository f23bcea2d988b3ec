// softpinch continuation: X_d followed along one setting, with its folds and Hopf points
// (app/continuation.hpp; the method in analysis/continuation.hpp).
#include <cstdio>
#include <memory>

#include "commands.hpp"
#include "softpinch/app/continuation.hpp"
#include "softpinch/io/exit_codes.hpp"
#include "softpinch/io/input_text.hpp"
#include "softpinch/io/number_format.hpp"

namespace softpinch::cli {

namespace {

struct ContinuationArgs {
  ScenarioArgs scenario;
  app::ContinuationOptionsText text;
  std::string out;
  bool no_plot = false, quiet = false;
};

void print_report(const app::ContinuationRequest& req, const app::ContinuationReport& r) {
  const app::ContinuationResult& result = r.result;
  const auto& br = result.branch;
  std::printf("softpinch continuation  %s  (%s)\n", req.scenario.name.c_str(), req.scenario.source.string().c_str());
  std::printf("  start         X_d at %s = %s (%s, %.3g s), balance residual %.3g\n", req.parameter.name.c_str(),
              io::format_number(req.start).c_str(), req.at ? ("--at " + req.at_file + ", polished").c_str()
                                                           : result.start.solver.c_str(),
              result.start.wall_seconds, result.start.balance_residual);
  std::printf("  branch        %zu points, %d steps (%d rejected), %.3g s; ended: %s\n", br.points.size(), br.steps,
              br.rejected_steps, result.branch_seconds, result.message.c_str());
  std::printf("  path error    %.2g at most (estimated; --path-tol %.3g)\n", br.max_path_error, br.path_tolerance);
  if (!br.points.empty())
    std::printf("  reached       %s = %s\n", req.parameter.name.c_str(), io::format_number(br.points.back().p).c_str());
  for (size_t i = 0; i < br.special.size(); ++i) {
    const auto& sp = br.special[i];
    std::printf("  %-13s %s = %.12g +- %.2g (%s), eigenvalue %.6g %+.6gi 1/s\n",
                std::string(analysis::special_point_type_name(sp.type)).c_str(), req.parameter.name.c_str(), sp.p,
                sp.error, sp.refined ? "refined" : sp.located ? "located on a path not within --path-tol" : "not refined",
                sp.eigenvalue.real(), sp.eigenvalue.imag());
  }
  if (br.special.empty()) std::printf("  special       none (no fold, no Hopf crossing)\n");
  std::printf("  wrote         %s, %s, %s, %s\n", (r.dir / "branch.csv").string().c_str(),
              (r.dir / "branch_eigenvalues.csv").string().c_str(), (r.dir / "special_points.csv").string().c_str(),
              (r.dir / "branch.json").string().c_str());
  if (r.plot && r.plot->drawn) std::printf("  picture       %s\n", r.plot->image.string().c_str());
  else if (r.plot) std::printf("  picture       not drawn: %s\n", r.plot->message.c_str());
  if (r.curve_files) {
    int located = 0;
    for (const auto& c : r.curve) located += c.hopf.status == analysis::HopfStatus::located ? 1 : 0;
    std::printf("  hopf curve    c_phi* located at %d of %zu branch points\n", located, r.curve.size());
    for (const auto& z : r.zeros) {
      if (z.located)
        std::printf("  c_phi* = 0    at %s = %s +- %s (%s along the branch, bracket %s relative, %d branch points); "
                    "the branch at c_phi = 0 has its Hopf point there\n",
                    req.parameter.name.c_str(), io::format_number(z.parameter).c_str(),
                    io::format_digits(z.error, 2).c_str(), z.refined ? "refined" : "located on a path not within --path-tol",
                    io::format_number(app::kHopfZeroTolerance).c_str(), z.iterations);
      else
        std::printf("  c_phi* = 0    between %s = %s and %s (secant estimate %s; %s); the branch at c_phi = 0 has its "
                    "Hopf point there\n",
                    req.parameter.name.c_str(), io::format_number(z.low).c_str(), io::format_number(z.high).c_str(),
                    io::format_number(z.parameter).c_str(), z.message.c_str());
    }
    for (const auto& f : r.curve_files->written) std::printf("  wrote         %s\n", f.string().c_str());
    if (!r.curve_files->message.empty()) std::printf("  picture       not drawn: %s\n", r.curve_files->message.c_str());
  }
}

int run_continuation_command(const ContinuationArgs& a) {
  // Every input is checked before anything is computed or written.
  app::ContinuationOutputOptions outputs;
  const app::ContinuationRequest req = app::continuation_request(resolve_scenario(a.scenario), a.text, outputs);
  outputs.plot = !a.no_plot;
  outputs.quiet = a.quiet;
  const app::ContinuationReport r = app::continuation_into(req, outputs, output_directory(a.out, req.scenario));
  const app::ContinuationResult& result = r.result;
  using app::ContinuationStatus;
  if (result.status == ContinuationStatus::setting_not_in_balance) {
    std::fprintf(stderr, "softpinch: error: --param %s: %s; nothing written\n", io::shown(a.text.param).c_str(),
                 result.message.c_str());
    return io::kExitBadInput;
  }
  if (result.status == ContinuationStatus::start_not_physical) {
    std::fprintf(stderr, "softpinch: error: %s; nothing written\n", result.message.c_str());
    return io::kExitBadInput;
  }
  if (result.status != ContinuationStatus::done) {
    std::fprintf(stderr, "softpinch: not converged: %s; nothing written\n", result.message.c_str());
    return io::kExitNotConverged;
  }
  const bool done = r.files.json_non_finite.empty() && r.files.csv_non_finite == 0 && !r.ended_early();
  if (!a.quiet || !done) print_report(req, r);  // --quiet: nothing on success
  if (!r.files.json_non_finite.empty() || r.files.csv_non_finite > 0) {
    std::fprintf(stderr, "softpinch: not converged: non-finite numbers in the outputs, written as nan/inf\n");
    return io::kExitNotConverged;
  }
  if (r.ended_early()) {
    std::fprintf(stderr, "softpinch: not converged: the branch ended early (%s); what it reached is written\n",
                 result.message.c_str());
    return io::kExitNotConverged;
  }
  return io::kExitDone;
}

}  // namespace

Command add_continuation_command(CLI::App& app) {
  const auto [sub, args] = add_subcommand<ContinuationArgs>(app,
      "continuation", "follow X_d along one setting: the branch, its stability, folds and Hopf points");
  add_scenario_args(sub, args->scenario);
  sub->add_option("--param", args->text.param,
                  "the setting and its range, NAME=START:STOP (START above STOP runs downwards); NAME is a parameter "
                  "or k (k1 = k2), e.g. k=3e5:2e4")
      ->type_name("SPEC");
  sub->add_option("--ds", args->text.ds, "first step, in scaled arclength (setting / |START|, angles in rad, lengths / 1 cm)")
      ->type_name("S");
  sub->add_option("--ds-max", args->text.ds_max, "largest step, same units")->type_name("S");
  sub->add_option("--max-steps", args->text.max_steps, "most accepted steps (default 2000)")->type_name("N");
  sub->add_option("--path-tol", args->text.path_tol,
                  "largest error of the branch's own path, estimated by step doubling: the distance from the "
                  "converged path in scaled units, kept over a range of scaled length 1 (default " +
                      io::format_number(analysis::ContinuationOptions{}.path_tolerance) +
                      "); each special point is written with its error in the setting")
      ->type_name("TOL");
  sub->add_option("--phase", args->text.phase,
                  "which member of the equilibrium family the branch follows: rolling (steps the rolling constraints "
                  "allow: where the closed loop settles as the setting changes slowly) or family-normal (steps "
                  "orthogonal to the family's tangent)")
      ->check(CLI::IsMember({"family-normal", "rolling"}))
      ->capture_default_str();
  sub->add_option("--phase-at", args->text.phase_at,
                  "where a step's phase conditions are taken: midpoint (of the predicted step; second order in the "
                  "step) or previous (the point before it; first order)")
      ->check(CLI::IsMember({"midpoint", "previous"}))
      ->capture_default_str();
  sub->add_option("--at", args->text.at,
                  "start the branch at this stored equilibrium (equilibrium.json, a summary.json's final state, a "
                  "branch.json's start or its special point K as branch.json#K), polished at START; refused unless "
                  "it is an equilibrium of the scenario there (balance residual <= 1e-6)")
      ->type_name("FILE");
  add_solver_option(sub, args->text.solver, "solver of the starting equilibrium (without --at)");
  sub->add_option("--observable", args->text.observable, "what the bifurcation picture shows of X_d (a column of branch.csv)")
      ->capture_default_str();
  sub->add_option("--hopf-curve", args->text.hopf_curve,
                  "also locate the Hopf point in c_phi at every branch point: the two-parameter curve c_phi*(setting) "
                  "(hopf_curve.csv, hopf_curve.png)")
      ->type_name("c_phi");
  sub->add_option("--over", args->text.over,
                  "draw the Hopf curve over this stiffness_damping_map study result (its folder); needs --hopf-curve")
      ->type_name("STUDY_DIR");
  add_output_options(sub, args->out, args->no_plot, "the bifurcation picture", args->quiet);
  return {sub, [args] { return run_continuation_command(*args); }};
}

}  // namespace softpinch::cli
