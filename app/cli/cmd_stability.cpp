// softpinch stability: eigenvalues at an equilibrium, the spin mode, sweeps and the Hopf point
// c_phi* (app/stability.hpp).
#include <cstdio>
#include <memory>

#include "commands.hpp"
#include "softpinch/app/stability.hpp"
#include "softpinch/io/exit_codes.hpp"

namespace softpinch::cli {

namespace {

struct StabilityArgs {
  ScenarioArgs scenario;
  std::string at, out, sweep, hopf, solver = "ipopt";
  bool no_plot = false, quiet = false;
};

void print_hopf(const analysis::DampingHopf& h) {
  using analysis::HopfStatus;
  switch (h.status) {
    case HopfStatus::located:
      std::printf("  hopf c_phi    c_phi* = %.10g N m s: the spin mode at %.6g %+.6gi 1/s (f = %.6g Hz), "
                  "dRe/dc = %.6g 1/(s N m s); |dc|/c = %.2g (rounding floor %.2g), %d eigenvalue problems\n",
                  h.c_star, h.eigenvalue.real(), h.eigenvalue.imag(), h.frequency_hz, h.re_derivative,
                  h.relative_precision, h.rounding_floor, h.iterations);
      std::printf("                the spin grows below c_phi* (Re lambda = %.6g 1/s at c_phi = 0) and decays above\n",
                  h.re_at_zero);
      break;
    case HopfStatus::spin_stable_without_damping:
      std::printf("  hopf c_phi    none: the spin mode is stable without damping (Re lambda = %.6g 1/s at c_phi = 0)\n",
                  h.re_at_zero);
      break;
    case HopfStatus::no_crossing_found:
    case HopfStatus::failed:
      std::printf("  hopf c_phi    %s: %s\n", std::string(analysis::hopf_status_name(h.status)).c_str(), h.message.c_str());
      break;
  }
}

void print_report(const analysis::StabilityReport& r) {
  std::printf("  verdict       %s (spectral abscissa %.6g 1/s; %d zero eigenvalues, |lambda| <= %.3g)\n",
              std::string(analysis::verdict_name(r.verdict)).c_str(), r.spectral_abscissa, r.zero_count,
              r.zero_tolerance);
  if (r.spin.eigenvalue.imag() == 0 && r.spin.damping_ratio > 1) {
    std::printf("  spin mode     overdamped: real pair lambda = %.6g and %.6g 1/s; as a pair f_n = sqrt(l1 l2)/2pi = "
                "%.6g Hz, zeta = -(l1 + l2)/(2 sqrt(l1 l2)) = %.6g (share %.3f)\n",
                r.spin.eigenvalue.real(), r.spin.partner.real(), r.spin.natural_frequency_hz, r.spin.damping_ratio,
                r.spin.spin_share);
  } else {
    std::printf("  spin mode     lambda = %.6g %+.6gi 1/s, f = %.6g Hz, f_n = %.6g Hz, zeta = %.6g (share %.3f)\n",
                r.spin.eigenvalue.real(), r.spin.eigenvalue.imag(), r.spin.frequency_hz, r.spin.natural_frequency_hz,
                r.spin.damping_ratio, r.spin.spin_share);
  }
  std::printf("  checks        |J - J_fd|/|J| = %.3g, |f(X*)| = %.3g\n", r.jacobian_fd_error, r.rest_residual);
  std::printf("  eigenvalues  ");
  for (int i = 0; i < analysis::kNz; ++i)
    std::printf(" %.4g%+.4gi%s", r.eigenvalues[i].real(), r.eigenvalues[i].imag(), i == 6 ? "\n               " : "");
  std::printf("\n");
}

void print_result(const io::Scenario& s, const app::StabilityRequest& req, const app::StabilityResult& r) {
  std::printf("softpinch stability  %s  (%s)\n", s.name.c_str(), s.source.string().c_str());
  std::printf("  equilibrium   %s, balance residual %.3g\n", r.equilibrium_source.c_str(),
              r.equilibrium.balance_residual);
  print_report(*r.report);
  if (r.hopf) print_hopf(*r.hopf);
  std::printf("  wrote         %s\n", (r.dir / "stability.json").string().c_str());
  if (req.sweep) {
    const app::Sweep& sw = *req.sweep;
    std::printf("  sweep         %s over [%g, %g], %d values%s: %s, %s\n", sw.name.c_str(), sw.start, sw.stop, sw.count,
                sw.log ? " (log)" : "", r.sweep_files[0].string().c_str(), r.sweep_files[1].string().c_str());
    if (r.plot && r.plot->drawn) std::printf("  picture       %s\n", r.plot->image.string().c_str());
    else if (r.plot) std::printf("  picture       not drawn: %s\n", r.plot->message.c_str());
  }
}

int run_stability(const StabilityArgs& a) {
  // Every input is checked before anything is written: the scenario, the sweep (each of
  // its values), the Hopf setting, then (in app) the pose, the --at file and the folder.
  app::StabilityRequest req;
  req.scenario = resolve_scenario(a.scenario);
  if (!a.sweep.empty()) req.sweep = app::parse_sweep(a.sweep, req.scenario);
  if (!a.hopf.empty()) app::check_hopf_parameter(a.hopf);
  req.hopf = !a.hopf.empty();
  req.options.solver = analysis::parse_solver(a.solver);
  req.at = a.at;
  req.plot = !a.no_plot;
  req.quiet = a.quiet;
  const app::StabilityResult r = app::stability_into(req, output_directory(a.out, req.scenario));
  if (!r.report) {
    std::fprintf(stderr, "softpinch: not converged: the equilibrium (%s); nothing written\n",
                 r.equilibrium.message.c_str());
    return io::kExitNotConverged;
  }
  const bool done = r.json_non_finite.empty() && r.sweep_non_finite == 0 &&
                    !(r.hopf && r.hopf->status == analysis::HopfStatus::failed);
  if (!a.quiet || !done) print_result(req.scenario, req, r);  // --quiet: nothing on success
  if (!r.json_non_finite.empty() || r.sweep_non_finite > 0) {
    std::string where;
    if (!r.json_non_finite.empty())
      where = "stability.json (" + r.json_non_finite.front() + (r.json_non_finite.size() > 1 ? ", ..." : "") +
              ", listed under non_finite)";
    if (r.sweep_non_finite > 0) where += (where.empty() ? "" : " and ") + std::string("the sweep's CSV files");
    std::fprintf(stderr, "softpinch: not converged: non-finite numbers in %s, written as nan/inf\n", where.c_str());
    return io::kExitNotConverged;
  }
  if (r.hopf && r.hopf->status == analysis::HopfStatus::failed) {
    std::fprintf(stderr, "softpinch: not converged: the Hopf point in c_phi (%s); stability.json says so\n",
                 r.hopf->message.c_str());
    return io::kExitNotConverged;
  }
  return io::kExitDone;
}

}  // namespace

Command add_stability_command(CLI::App& app) {
  const auto [sub, args] = add_subcommand<StabilityArgs>(app,
      "stability",
      "eigenvalues of the linearised closed loop at an equilibrium, the spin mode, c_phi sweeps, and the Hopf point "
      "c_phi* of the spin mode");
  add_scenario_args(sub, args->scenario);
  sub->add_option("--at", args->at,
                  "a stored equilibrium (equilibrium.json, or a summary.json's final state), polished before use")
      ->type_name("FILE");
  add_solver_option(sub, args->solver, "solver of the equilibrium when --at is not given");
  sub->add_option("--sweep", args->sweep,
                  "sweep a dynamics-only parameter at the fixed equilibrium: NAME=START:STOP:N[:log], e.g. "
                  "c_phi=1e-5:1e-2:31:log")
      ->type_name("SPEC");
  sub->add_option("--hopf", args->hopf,
                  "locate the Hopf point in NAME at the equilibrium: the value where the spin mode crosses the "
                  "imaginary axis (allowed: c_phi), written to stability.json under \"hopf\"")
      ->type_name("NAME");
  add_output_options(sub, args->out, args->no_plot, "the sweep picture", args->quiet);
  return {sub, [args] { return run_stability(*args); }};
}

}  // namespace softpinch::cli
