// softpinch equilibrium: X_d, the paper's claims there, and its distance from the end of a
// simulation (app/equilibrium.hpp).
#include <cstdio>
#include <memory>

#include "commands.hpp"
#include "softpinch/app/equilibrium.hpp"
#include "softpinch/io/exit_codes.hpp"

namespace softpinch::cli {

namespace {

struct EquilibriumArgs {
  ScenarioArgs scenario;
  std::string solver = "ipopt";
  std::string from_simulation, compare_simulation, out;
  LimitArgs limits;
  bool quiet = false;
};

const char* verdict(const analysis::Claim& c) { return c.holds() ? "holds" : "fails"; }

void print_report(const io::Scenario& s, const app::EquilibriumReport& r) {
  const analysis::Equilibrium& eq = r.equilibrium;
  const Observables& o = r.at_rest;
  const analysis::RestPointClaims& c = r.claims;
  // The analysis's message ends with "; not converged"; here it comes first.
  std::string message = eq.message;
  if (const std::string tail = "; not converged"; message.ends_with(tail)) message.resize(message.size() - tail.size());
  const std::string failure = eq.status == analysis::EquilibriumStatus::failed
                                  ? "failed: " + std::string(analysis::equilibrium_failure_name(eq.failure))
                                  : "";
  if (!eq.converged) {
    std::fprintf(stderr, "softpinch: not converged: the equilibrium (%s%s); equilibrium.json says converged = false\n",
                 failure.empty() ? "" : (failure + "; ").c_str(), message.c_str());
    std::fflush(stderr);
  }
  std::printf("softpinch equilibrium  %s  (%s)\n", s.name.c_str(), s.source.string().c_str());
  for (const auto& ov : s.overrides) std::printf("  --set %s\n", ov.c_str());
  std::printf("  started from  %s; solver %s, %.3g s\n", r.starting_point.c_str(), eq.solver.c_str(), eq.wall_seconds);
  std::string status = eq.converged ? "converged" : "not converged";
  if (!failure.empty()) status += " (" + failure + ")";
  std::printf("  status        %s: %s\n", status.c_str(), message.c_str());
  std::printf("  X_d           q = (%.9f, %.9f, %.9f) rad\n", o.q[0], o.q[1], o.q[2]);
  std::printf("                x = (%.9g, %.9g, %.9g) m, quaternion = (%.9f, %.9f, %.9f, %.9f)\n", o.x[0], o.x[1],
              o.x[2], o.quat[0], o.quat[1], o.quat[2], o.quat[3]);
  std::printf("  balance       residual %.3g, lambda = (%.6g, %.6g, %.6g, %.6g) N\n", eq.balance_residual, eq.lambda[0],
              eq.lambda[1], eq.lambda[2], eq.lambda[3]);
  std::printf("  paper claims  dx - dx_d = (%.4g, %.4g) m [%s, %s]; Y1 - Y2 = %.4g m [%s]; Z1 - Z2 = %.4g m [%s]\n",
              c.dx1_to_dxd1.value, c.dx2_to_dxd2.value, verdict(c.dx1_to_dxd1), verdict(c.dx2_to_dxd2),
              c.Y1_minus_Y2_to_0.value, verdict(c.Y1_minus_Y2_to_0), c.Z1_minus_Z2_to_0.value,
              verdict(c.Z1_minus_Z2_to_0));
  std::printf("                M_hat - M = %.4g kg [%s]", c.M_hat_to_M.value, verdict(c.M_hat_to_M));
  if (r.comparison) {
    const analysis::DecreaseAlongRun& d = r.comparison->decrease;
    std::printf("; dP + W decreases along the run [%s: largest rise %.3g J at t = %.4g s; E: %s]",
                d.paper_decreases() ? "holds" : "fails", d.paper_max_rise(), d.paper_max_rise_at(),
                d.energy_decreases() ? "holds" : "fails");
  }
  std::printf("\n  energy        V = %.9g J, paper dP + W = %.9g J; rim angles %.3f, %.3f deg\n", o.potential,
              o.paper_potential, o.rim_angle1_deg, o.rim_angle2_deg);
  if (r.comparison)
    std::printf("  vs simulation end of %.6g s (polished, residual %.3g): joint angles %.3g rad, position %.3g m, "
                "rotation %.3g rad\n",
                r.comparison->t_end, r.comparison->polished.balance_residual, r.comparison->joint_angle,
                r.comparison->position, r.comparison->rotation);
  std::printf("  wrote         %s\n", (r.dir / "equilibrium.json").string().c_str());
}

int run_equilibrium(const EquilibriumArgs& a) {
  app::EquilibriumRequest req;
  req.scenario = resolve_scenario(a.scenario);
  req.options.solver = analysis::parse_solver(a.solver);
  req.limits = resolve_limits(a.limits);
  req.from_simulation = a.from_simulation;
  req.compare_simulation = a.compare_simulation;
  req.quiet = a.quiet;
  app::EquilibriumReport r;
  try {
    r = app::equilibrium_into(req, output_directory(a.out, req.scenario));
  } catch (const app::RunNotHeld& e) {
    // exit 3 when the simulation's own checks failed, else 1 (no rest point reached that way)
    std::fprintf(stderr, "softpinch: %s: %s\n", e.integration_failed ? "integration failed" : "not converged",
                 e.what());
    return e.integration_failed ? io::kExitIntegrationFailed : io::kExitNotConverged;
  }
  const bool done = r.non_finite.empty() && r.equilibrium.converged;
  if (!a.quiet || !done) print_report(req.scenario, r);  // --quiet: nothing on success
  if (!r.non_finite.empty()) {
    std::fprintf(stderr, "softpinch: not converged: non-finite numbers in equilibrium.json (%s%s), written as "
                 "nan/inf and listed under non_finite\n", r.non_finite.front().c_str(), r.non_finite.size() > 1 ? ", ..." : "");
    return io::kExitNotConverged;
  }
  return done ? io::kExitDone : io::kExitNotConverged;
}

}  // namespace

Command add_equilibrium_command(CLI::App& app) {
  const auto [sub, args] = add_subcommand<EquilibriumArgs>(app,
      "equilibrium",
      "the rest point the closed loop reaches from the initial pose (MODEL.md section 12), the paper's claims "
      "there, and its distance from the end of a simulation; writes DIR/equilibrium.json");
  add_scenario_args(sub, args->scenario);
  add_solver_option(sub, args->solver, "solver of the minimising-movement steps");
  sub->add_option("--from-simulation", args->from_simulation,
                  "instead of the minimising movement, polish the end state of a T-second simulation")
      ->type_name("T");
  sub->add_option("--compare-simulation", args->compare_simulation,
                  "compare with the polished end of a T-second simulation, and check the paper's dP + W along it")
      ->type_name("T");
  add_output_options(sub, args->out, args->quiet);
  add_limit_options(sub, args->limits, false);
  return {sub, [args] { return run_equilibrium(*args); }};
}

}  // namespace softpinch::cli
