// softpinch stability: the linearised closed loop at an equilibrium (MODEL.md §13), sweeps
// of a dynamics-only parameter (V does not contain it, so the equilibrium stays put), and the
// Hopf point c_phi* of the spin mode (analysis/hopf.hpp).
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "softpinch/analysis/equilibrium.hpp"
#include "softpinch/analysis/hopf.hpp"
#include "softpinch/analysis/stability.hpp"
#include "softpinch/observables.hpp"
#include "softpinch/studies/exit_codes.hpp"
#include "softpinch/studies/hopf_outputs.hpp"
#include "softpinch/studies/initial_state.hpp"
#include "softpinch/studies/input_text.hpp"
#include "softpinch/studies/interrupt.hpp"
#include "softpinch/studies/json_output.hpp"
#include "softpinch/studies/output_file.hpp"
#include "softpinch/studies/plot.hpp"
#include "softpinch/studies/progress.hpp"

namespace softpinch::cli {

namespace {

struct StabilityArgs {
  ScenarioArgs scenario;
  std::string at, out, sweep, hopf, solver = "ipopt";
  bool no_plot = false, quiet = false;
};

// Parameters that enter the dynamics but not V: sweeping them leaves X_d where it is.
constexpr std::string_view kSweepable[] = {"c_phi", "c1", "c2", "c20", "c_delta1", "c_delta2",
                                           "I_XX", "I_YY", "I_ZZ", "I_XX21", "I_YY11", "I_YY21"};

constexpr int kMaxSweepValues = 100000;

// Damping parameters whose Hopf point --hopf locates: the closed loop is affine in each, and
// the spin mode's crossing is what is asked for.
constexpr std::string_view kHopfParameters[] = {"c_phi"};

// --hopf NAME checked against kHopfParameters.
void check_hopf_parameter(const std::string& name) {
  for (auto n : kHopfParameters)
    if (n == name) return;
  std::string list;
  for (auto n : kHopfParameters) list += (list.empty() ? "" : ", ") + std::string(n);
  throw studies::ScenarioError("--hopf " + studies::shown(name) + ": no Hopf point is located in '" +
                               studies::shown(name) + "'; allowed is " + list);
}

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

struct Sweep {
  std::string name;
  double start = 0, stop = 0;
  int count = 0;
  bool log = false;
  double value(int k) const {
    if (count == 1) return start;
    const double s = static_cast<double>(k) / (count - 1);
    return log ? start * std::pow(stop / start, s) : start + (stop - start) * s;
  }
};

// Parses NAME=START:STOP:N[:log] and checks every value it will use against NAME's bounds
// (on the scenario S), so a bad range is refused before anything is written.
Sweep parse_sweep(const std::string& spec, const studies::Scenario& s) {
  const std::string shown_spec = "--sweep " + studies::shown(spec);
  auto bad = [&](const std::string& why) {
    return studies::ScenarioError(shown_spec + ": " + why + "; allowed is NAME=START:STOP:N[:log] with 1 <= N <= " +
                                  std::to_string(kMaxSweepValues) + " (log needs 0 < START, STOP)");
  };
  const auto eq = spec.find('=');
  if (eq == std::string::npos) throw bad("no '='");
  Sweep sw;
  sw.name = spec.substr(0, eq);
  bool known = false;
  for (auto n : kSweepable) known |= (n == sw.name);
  if (!known) {
    std::string list;
    for (auto n : kSweepable) list += (list.empty() ? "" : ", ") + std::string(n);
    throw studies::ScenarioError(shown_spec + ": '" + studies::shown(sw.name) +
                                 "' cannot be swept at a fixed equilibrium; allowed are " + list);
  }
  std::vector<std::string> parts;
  std::stringstream ss(spec.substr(eq + 1));
  for (std::string part; std::getline(ss, part, ':');) parts.push_back(part);
  if (parts.size() < 3 || parts.size() > 4) throw bad("expected 3 or 4 fields after '='");
  // The number grammar of every option (input_text.hpp).
  const std::optional<double> start = studies::parse_number(parts[0]), stop = studies::parse_number(parts[1]);
  if (!start || !std::isfinite(*start)) throw bad("START '" + studies::shown(parts[0]) + "' is not a finite number");
  if (!stop || !std::isfinite(*stop)) throw bad("STOP '" + studies::shown(parts[1]) + "' is not a finite number");
  const std::optional<long long> count = studies::parse_count(parts[2]);
  if (!count) throw bad("N '" + studies::shown(parts[2]) + "' is not a whole number");
  if (parts.size() == 4) {
    if (parts[3] != "log") throw bad("the fourth field '" + studies::shown(parts[3]) + "' is not 'log'");
    sw.log = true;
  }
  if (*count < 1 || *count > kMaxSweepValues) throw bad("N = " + studies::shown(parts[2]));
  sw.start = *start;
  sw.stop = *stop;
  sw.count = static_cast<int>(*count);
  if (sw.log && !(sw.start > 0 && sw.stop > 0)) throw bad("log spacing needs START, STOP > 0");
  // Every value against the setting's bounds and the scenario's rules.
  const studies::Setting* setting = studies::find_setting(sw.name);
  for (int k = 0; k < sw.count; ++k) {
    studies::Scenario t = s;
    const double v = sw.value(k);
    setting->set(t, v);
    try {
      if (!std::isfinite(v)) throw studies::ScenarioError(sw.name + " = " + studies::format_number(v));
      studies::validate_scenario(t);
    } catch (const studies::ScenarioError& e) {
      throw studies::ScenarioError(shown_spec + ": value " + std::to_string(k + 1) + " of " +
                                   std::to_string(sw.count) + ", " + e.what());
    }
  }
  return sw;
}

// A stored equilibrium: q, x, quaternion at the top (equilibrium.json) or under "final"
// (a simulation's summary.json).
Configuration<double> read_configuration(const std::filesystem::path& path) {
  const std::string at = "--at " + studies::shown(path.string());
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw studies::ScenarioError(at + ": is a folder; allowed is a file, an equilibrium.json (or a summary.json, "
                                 "its final state)");
  if (!std::filesystem::exists(path, ec)) throw studies::ScenarioError(at + ": no such file");
  std::ifstream in(path);
  if (!in) throw studies::ScenarioError(at + ": cannot read the file: " + std::strerror(errno));
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw studies::ScenarioError(at + ": not JSON (" + studies::shown(e.what(), 120) + ")");
  }
  const nlohmann::json& b = j.contains("q") ? j : (j.contains("final") ? j["final"] : j);
  Configuration<double> X;
  try {
    for (int i = 0; i < 3; ++i) X.q[i] = b.at("q").at(i).get<double>();
    for (int i = 0; i < 3; ++i) X.x[i] = b.at("x").at(i).get<double>();
    for (int i = 0; i < 4; ++i) X.quat[i] = b.at("quaternion").at(i).get<double>();
  } catch (const nlohmann::json::exception&) {
    throw studies::ScenarioError(at + ": needs q [3], x [3] and quaternion [4] at the top or under \"final\"");
  }
  return X;
}

nlohmann::json complex_json(std::complex<double> z) { return {z.real(), z.imag()}; }

nlohmann::json report_json(const analysis::StabilityReport& r) {
  nlohmann::json ev = nlohmann::json::array(), vec = nlohmann::json::array();
  for (int i = 0; i < analysis::kNz; ++i) {
    ev.push_back(complex_json(r.eigenvalues[i]));
    nlohmann::json col = nlohmann::json::array();
    for (int k = 0; k < analysis::kNz; ++k) col.push_back(complex_json(r.eigenvectors(k, i)));
    vec.push_back(col);
  }
  return {{"eigenvalues", ev},
          {"eigenvectors", vec},
          {"state_order", "dq11 dq20 dq21 dx dy dz dthX dthY dthZ | nu: dq11 dq20 dq21 u_X omega_X"},
          {"zero_count", r.zero_count},
          {"zero_tolerance", r.zero_tolerance},
          {"verdict", std::string(analysis::verdict_name(r.verdict))},
          {"spectral_abscissa", r.spectral_abscissa},
          {"spin_mode",
           {{"eigenvalue", complex_json(r.spin.eigenvalue)},
            {"partner", complex_json(r.spin.partner)},
            {"frequency_hz", r.spin.frequency_hz},
            {"natural_frequency_hz", r.spin.natural_frequency_hz},
            {"damping_ratio", r.spin.damping_ratio},
            {"spin_share", r.spin.spin_share},
            {"overdamped", r.spin.eigenvalue.imag() == 0 && r.spin.damping_ratio > 1}}},
          {"jacobian_fd_error", r.jacobian_fd_error},
          {"rest_residual", r.rest_residual}};
}

Model with_value(const Model& m, const std::string& name, double v) {
  studies::Scenario tmp;
  tmp.params = m.p;
  studies::find_setting(name)->set(tmp, v);
  return Model(tmp.params, m.q0);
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

// A number of a sweep CSV; non-finite ones are written as nan/inf and counted.
struct CsvNumbers {
  long non_finite = 0;
  std::string operator()(double v) {
    if (!std::isfinite(v)) {
      ++non_finite;
      return std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");
    }
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.12g", v);
    return buf;
  }
};

std::string sweep_script(const studies::Scenario& s, const Sweep& sweep) {
  std::ostringstream g;
  g << "set terminal pngcairo size 1400,600 font 'Sans,10'\nset output image\n"
    << "set datafile separator ','\nset multiplot layout 1,2 title "
    << studies::gnuplot_quoted("softpinch stability " + s.name + ": sweep of " + sweep.name) << " noenhanced\nset grid\n"
    << (sweep.log ? "set logscale x\n" : "") << "set xlabel " << studies::gnuplot_quoted(sweep.name) << " noenhanced\n"
    << "set xrange [" << sweep.start << ":" << sweep.stop << "]\nset cbrange ["
    << (sweep.log ? std::log10(sweep.start) : sweep.start) << ":" << (sweep.log ? std::log10(sweep.stop) : sweep.stop)
    << "]\n"
    << "set format x '%g'\nset ylabel 'damping ratio zeta of the spin mode (|zeta|, log)'\nset key top left\n"
    << "set logscale y\nset format y '%g'\n"
    << "plot sweep using 1:(abs($9)) every ::1 with linespoints pt 7 ps 0.6 lw 2 title '|zeta|', "
    << "'' using 1:($9 < 0 ? abs($9) : 1/0) every ::1 with points pt 6 ps 1.5 lc rgb 'red' title 'zeta < 0 (growing)', "
    << "1 with lines dt 2 lc rgb 'black' title 'critical damping'\n"
    << "unset logscale x\nunset logscale y\nset autoscale x\nset xlabel 'Re lambda [1/s]'\nset ylabel 'Im lambda [1/s]'\n"
    << "set cblabel " << studies::gnuplot_quoted((sweep.log ? "log10 " : "") + sweep.name) << " noenhanced\n"
    << "plot eigenvalues using 3:4:(" << (sweep.log ? "log10($1)" : "$1")
    << ") every ::1 with points pt 7 ps 0.5 palette notitle\n"
    << "unset multiplot\n";
  return g.str();
}

// The equilibrium to linearise at: the scenario's X_d, or --at a stored one, polished.
analysis::Equilibrium equilibrium_for(const StabilityArgs& a, const Model& model, const Pose& pose,
                                      const analysis::EquilibriumOptions& opt) {
  // Nothing is staged yet: an interrupt may end the process at once.
  const studies::EndAtOnceOnInterrupt end_at_once;
  const bool from_pose = a.at.empty();
  const analysis::Equilibrium eq = from_pose ? analysis::find_equilibrium(model, pose.X, opt)
                                             : analysis::polish_equilibrium(model, read_configuration(a.at), opt);
  // A starting point outside the physical region is bad input.
  if (eq.failure == analysis::EquilibriumFailure::starting_point_not_physical)
    throw studies::ScenarioError((from_pose ? "equilibrium" : "--at " + studies::shown(a.at)) + ": " + eq.message);
  return eq;
}

int run_stability(const StabilityArgs& a) {
  // SIGINT and SIGTERM end the command with 130, keeping the earlier outputs.
  studies::install_interrupt_handlers();
  // Every input is checked before anything is written: the scenario, the sweep (each of
  // its values), the output folder, the equilibrium.
  const studies::Scenario s = resolve_scenario(a.scenario);
  const Sweep sweep = a.sweep.empty() ? Sweep{} : parse_sweep(a.sweep, s);
  if (!a.hopf.empty()) check_hopf_parameter(a.hopf);
  analysis::EquilibriumOptions eq_opt;
  eq_opt.solver = analysis::parse_solver(a.solver);
  const Pose pose = build_initial_pose(s.params, studies::resolved_pose(s));
  const Model model(s.params, pose.X.q);
  if (!a.at.empty()) read_configuration(a.at);
  const std::filesystem::path dir = output_directory(a.out, s);
  studies::ensure_writable_directory(dir);

  const analysis::Equilibrium eq = equilibrium_for(a, model, pose, eq_opt);
  if (!eq.converged) {
    std::fprintf(stderr, "softpinch: not converged: the equilibrium (%s); nothing written\n", eq.message.c_str());
    return studies::kExitNotConverged;
  }
  const analysis::StabilityReport base = [&] {
    const studies::EndAtOnceOnInterrupt end_at_once;
    return analysis::analyse_stability(model, eq.X);
  }();

  studies::OutputSet outputs;
  Workspace<double> ws;
  const Observables o = observe(model, make_state(eq.X, Vec5<double>(Vec5<double>::Zero())), ws);
  nlohmann::json j = report_json(base);
  j["scenario"] = s.name;
  j["equilibrium"] = studies::state_json(o);
  j["equilibrium"]["balance_residual"] = eq.balance_residual;
  j["equilibrium"]["source"] = a.at.empty() ? "minimising movement (" + eq.solver + ")" : a.at;
  j["parameters"] = studies::parameters_json(s);
  // The Hopf point at the same equilibrium (V has no c_phi: X stays an equilibrium for all).
  std::optional<analysis::DampingHopf> hopf;
  if (!a.hopf.empty()) {
    hopf = analysis::locate_damping_hopf(model, eq.X);
    j["hopf"] = studies::hopf_json(*hopf);
  }
  const std::vector<std::string> json_non_finite = studies::write_json(outputs.add(dir / "stability.json"), j);

  // The sweep: rows are staged as they are computed.
  const std::filesystem::path csv = dir / "stability_sweep.csv", eig = dir / "stability_sweep_eigenvalues.csv";
  std::optional<studies::PlotResult> plot;
  CsvNumbers num;
  if (!a.sweep.empty()) {
    studies::AtomicFile& out = outputs.add(csv);
    studies::AtomicFile& out_eig = outputs.add(eig);
    out << sweep.name
        << ",verdict,zero_count,spectral_abscissa,spin_re,spin_im,spin_frequency_hz,spin_natural_frequency_hz,"
           "spin_damping_ratio,spin_share,jacobian_fd_error\n";
    out_eig << sweep.name << ",index,re,im\n";
    studies::Progress progress("stability sweep of " + sweep.name, sweep.count, "values",
                               studies::Progress::style_for(a.quiet));
    for (int k = 0; k < sweep.count; ++k) {
      studies::throw_if_interrupted();
      const double v = sweep.value(k);
      const analysis::StabilityReport r = analysis::analyse_stability(with_value(model, sweep.name, v), eq.X);
      const std::string value = num(v);
      out << value << "," << analysis::verdict_name(r.verdict) << "," << std::to_string(r.zero_count) << ","
          << num(r.spectral_abscissa) << "," << num(r.spin.eigenvalue.real()) << "," << num(r.spin.eigenvalue.imag())
          << "," << num(r.spin.frequency_hz) << "," << num(r.spin.natural_frequency_hz) << ","
          << num(r.spin.damping_ratio) << "," << num(r.spin.spin_share) << "," << num(r.jacobian_fd_error) << "\n";
      for (int i = 0; i < analysis::kNz; ++i)
        out_eig << value << "," << std::to_string(i) << "," << num(r.eigenvalues[i].real()) << ","
                << num(r.eigenvalues[i].imag()) << "\n";
      progress.update(k + 1);
    }
    progress.finish();
    if (a.no_plot) {
      studies::retire_picture(outputs, dir / "stability_sweep.gp", dir / "stability_sweep.png");
    } else {
      plot = studies::draw_picture(outputs, dir / "stability_sweep.gp",
                                   "# Spin mode and spectrum across " + sweep.name + ".\n",
                                   {{"sweep", out}, {"eigenvalues", out_eig}}, dir / "stability_sweep.png",
                                   sweep_script(s, sweep));
    }
  }
  studies::throw_if_interrupted();
  outputs.commit();

  std::printf("softpinch stability  %s  (%s)\n", s.name.c_str(), s.source.string().c_str());
  std::printf("  equilibrium   %s, balance residual %.3g\n", std::string(j["equilibrium"]["source"]).c_str(),
              eq.balance_residual);
  print_report(base);
  if (hopf) print_hopf(*hopf);
  std::printf("  wrote         %s\n", (dir / "stability.json").string().c_str());
  if (!a.sweep.empty()) {
    std::printf("  sweep         %s over [%g, %g], %d values%s: %s, %s\n", sweep.name.c_str(), sweep.start, sweep.stop,
                sweep.count, sweep.log ? " (log)" : "", csv.string().c_str(), eig.string().c_str());
    if (plot && plot->drawn) std::printf("  picture       %s\n", plot->image.string().c_str());
    else if (plot) std::printf("  picture       not drawn: %s\n", plot->message.c_str());
  }
  if (!json_non_finite.empty() || num.non_finite > 0) {
    std::string where;
    if (!json_non_finite.empty())
      where = "stability.json (" + json_non_finite.front() + (json_non_finite.size() > 1 ? ", ..." : "") +
              ", listed under non_finite)";
    if (num.non_finite > 0) where += (where.empty() ? "" : " and ") + std::string("the sweep's CSV files");
    std::fprintf(stderr, "softpinch: not converged: non-finite numbers in %s, written as nan/inf\n", where.c_str());
    return studies::kExitNotConverged;
  }
  if (hopf && hopf->status == analysis::HopfStatus::failed) {
    std::fprintf(stderr, "softpinch: not converged: the Hopf point in c_phi (%s); stability.json says so\n",
                 hopf->message.c_str());
    return studies::kExitNotConverged;
  }
  return studies::kExitDone;
}

}  // namespace

Command add_stability_command(CLI::App& app) {
  auto args = std::make_shared<StabilityArgs>();
  CLI::App* sub = app.add_subcommand(
      "stability",
      "eigenvalues of the linearised closed loop at an equilibrium, the spin mode, c_phi sweeps, and the Hopf point "
      "c_phi* of the spin mode");
  add_scenario_args(sub, args->scenario);
  sub->add_option("--at", args->at,
                  "a stored equilibrium (equilibrium.json, or a summary.json's final state), polished before use")
      ->type_name("FILE");
  sub->add_option("--solver", args->solver, "solver of the equilibrium when --at is not given")
      ->check(CLI::IsMember({"ipopt", "nlopt"}))
      ->capture_default_str();
  sub->add_option("--sweep", args->sweep,
                  "sweep a dynamics-only parameter at the fixed equilibrium: NAME=START:STOP:N[:log], e.g. "
                  "c_phi=1e-5:1e-2:31:log")
      ->type_name("SPEC");
  sub->add_option("--hopf", args->hopf,
                  "locate the Hopf point in NAME at the equilibrium: the value where the spin mode crosses the "
                  "imaginary axis (allowed: c_phi), written to stability.json under \"hopf\"")
      ->type_name("NAME");
  add_out_option(sub, args->out);
  sub->add_flag("--no-plot", args->no_plot, "do not draw the sweep picture");
  sub->add_flag("--quiet", args->quiet, "no progress on stderr");
  return {sub, [args] { return run_stability(*args); }};
}

}  // namespace softpinch::cli
