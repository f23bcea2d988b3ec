// softpinch stability: the linearised closed loop at an equilibrium (MODEL.md §13), and
// sweeps of a dynamics-only parameter (V does not contain it, so the equilibrium stays put).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "softpinch/analysis/equilibrium.hpp"
#include "softpinch/analysis/stability.hpp"
#include "softpinch/observables.hpp"
#include "softpinch/studies/json_output.hpp"
#include "softpinch/studies/plot.hpp"

namespace softpinch::cli {

namespace {

struct StabilityArgs {
  ScenarioArgs scenario;
  std::string at, out, sweep, solver = "ipopt";
  bool no_plot = false;
};

// Parameters that enter the dynamics but not V: sweeping them leaves X_d where it is.
constexpr std::string_view kSweepable[] = {"c_phi", "c1", "c2", "c20", "c_delta1", "c_delta2",
                                           "I_XX", "I_YY", "I_ZZ", "I_XX21", "I_YY11", "I_YY21"};

struct Sweep {
  std::string name;
  double start, stop;
  int count;
  bool log;
  double value(int k) const {
    if (count == 1) return start;
    const double s = static_cast<double>(k) / (count - 1);
    return log ? start * std::pow(stop / start, s) : start + (stop - start) * s;
  }
};

Sweep parse_sweep(const std::string& spec) {
  auto bad = [&](const std::string& why) {
    return studies::ScenarioError("--sweep " + spec + ": " + why +
                                  "; allowed is NAME=START:STOP:N[:log] with N >= 1 (log needs 0 < START, STOP)");
  };
  const auto eq = spec.find('=');
  if (eq == std::string::npos) throw bad("no '='");
  Sweep s{spec.substr(0, eq), 0, 0, 0, false};
  bool known = false;
  for (auto n : kSweepable) known |= (n == s.name);
  if (!known) {
    std::string list;
    for (auto n : kSweepable) list += (list.empty() ? "" : ", ") + std::string(n);
    throw studies::ScenarioError("--sweep " + spec + ": '" + s.name +
                                 "' cannot be swept at a fixed equilibrium; allowed are " + list);
  }
  std::vector<std::string> parts;
  std::stringstream ss(spec.substr(eq + 1));
  for (std::string part; std::getline(ss, part, ':');) parts.push_back(part);
  if (parts.size() < 3 || parts.size() > 4) throw bad("expected 3 or 4 fields after '='");
  try {
    size_t used = 0;
    s.start = std::stod(parts[0], &used);
    if (used != parts[0].size()) throw bad("START '" + parts[0] + "' is not a number");
    s.stop = std::stod(parts[1], &used);
    if (used != parts[1].size()) throw bad("STOP '" + parts[1] + "' is not a number");
    s.count = std::stoi(parts[2], &used);
    if (used != parts[2].size()) throw bad("N '" + parts[2] + "' is not an integer");
  } catch (const std::logic_error&) {
    throw bad("a field is not a number");
  }
  if (parts.size() == 4) {
    if (parts[3] != "log") throw bad("the fourth field '" + parts[3] + "' is not 'log'");
    s.log = true;
  }
  if (s.count < 1 || s.count > 100000) throw bad("N = " + parts[2]);
  if (s.start < 0 || s.stop < 0) throw bad("values must be >= 0");
  if (s.log && !(s.start > 0 && s.stop > 0)) throw bad("log spacing needs START, STOP > 0");
  return s;
}

// A stored equilibrium: q, x, quaternion at the top (equilibrium.json) or under "final"
// (a simulation's summary.json).
Configuration<double> read_configuration(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw studies::ScenarioError("--at " + path.string() + ": cannot read the file");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw studies::ScenarioError("--at " + path.string() + ": not JSON (" + e.what() + ")");
  }
  const nlohmann::json& b = j.contains("q") ? j : (j.contains("final") ? j["final"] : j);
  Configuration<double> X;
  try {
    for (int i = 0; i < 3; ++i) X.q[i] = b.at("q").at(i).get<double>();
    for (int i = 0; i < 3; ++i) X.x[i] = b.at("x").at(i).get<double>();
    for (int i = 0; i < 4; ++i) X.quat[i] = b.at("quaternion").at(i).get<double>();
  } catch (const nlohmann::json::exception&) {
    throw studies::ScenarioError("--at " + path.string() +
                                 ": needs q [3], x [3] and quaternion [4] at the top or under \"final\"");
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

int run_stability(const StabilityArgs& a) {
  const studies::Scenario s = resolve_scenario(a.scenario);
  const Sweep sweep = a.sweep.empty() ? Sweep{} : parse_sweep(a.sweep);
  analysis::EquilibriumOptions eq_opt;
  eq_opt.solver = analysis::parse_solver(a.solver);
  const Pose pose = build_initial_pose(s.params, studies::resolved_pose(s));
  const Model model(s.params, pose.X.q);
  const analysis::Equilibrium eq = a.at.empty() ? analysis::find_equilibrium(model, pose.X, eq_opt)
                                                : analysis::polish_equilibrium(model, read_configuration(a.at), eq_opt);
  if (!eq.converged)
    throw std::runtime_error("the equilibrium did not converge (" + eq.message + "); nothing written");
  const analysis::StabilityReport base = analysis::analyse_stability(model, eq.X);

  const std::filesystem::path dir = output_directory(a.out, s);
  std::filesystem::create_directories(dir);
  Workspace<double> ws;
  const Observables o = observe(model, make_state(eq.X, Vec5<double>(Vec5<double>::Zero())), ws);
  nlohmann::json j = report_json(base);
  j["scenario"] = s.name;
  j["equilibrium"] = studies::state_json(o);
  j["equilibrium"]["balance_residual"] = eq.balance_residual;
  j["equilibrium"]["source"] = a.at.empty() ? "minimising movement (" + eq.solver + ")" : a.at;
  j["parameters"] = studies::parameters_json(s);
  studies::write_json_file(dir / "stability.json", j);

  std::printf("softpinch stability  %s  (%s)\n", s.name.c_str(), s.source.string().c_str());
  std::printf("  equilibrium   %s, balance residual %.3g\n", std::string(j["equilibrium"]["source"]).c_str(),
              eq.balance_residual);
  print_report(base);
  std::printf("  wrote         %s\n", (dir / "stability.json").string().c_str());
  if (a.sweep.empty()) return 0;

  // The sweep: rows are written as they are computed.
  const std::filesystem::path csv = dir / "stability_sweep.csv", eig = dir / "stability_sweep_eigenvalues.csv";
  {
    std::ofstream out(std::filesystem::path(csv).concat(".partial")), out_eig(std::filesystem::path(eig).concat(".partial"));
    out << sweep.name
        << ",verdict,zero_count,spectral_abscissa,spin_re,spin_im,spin_frequency_hz,spin_natural_frequency_hz,"
           "spin_damping_ratio,spin_share,jacobian_fd_error\n";
    out_eig << sweep.name << ",index,re,im\n";
    out.precision(12);
    out_eig.precision(12);
    for (int k = 0; k < sweep.count; ++k) {
      const double v = sweep.value(k);
      const analysis::StabilityReport r = analysis::analyse_stability(with_value(model, sweep.name, v), eq.X);
      out << v << ',' << analysis::verdict_name(r.verdict) << ',' << r.zero_count << ',' << r.spectral_abscissa << ','
          << r.spin.eigenvalue.real() << ',' << r.spin.eigenvalue.imag() << ',' << r.spin.frequency_hz << ','
          << r.spin.natural_frequency_hz << ',' << r.spin.damping_ratio << ',' << r.spin.spin_share << ','
          << r.jacobian_fd_error << '\n';
      for (int i = 0; i < analysis::kNz; ++i)
        out_eig << v << ',' << i << ',' << r.eigenvalues[i].real() << ',' << r.eigenvalues[i].imag() << '\n';
      out.flush();
      out_eig.flush();
    }
  }
  std::filesystem::rename(std::filesystem::path(csv).concat(".partial"), csv);
  std::filesystem::rename(std::filesystem::path(eig).concat(".partial"), eig);
  std::printf("  sweep         %s over [%g, %g], %d values%s: %s, %s\n", sweep.name.c_str(), sweep.start, sweep.stop,
              sweep.count, sweep.log ? " (log)" : "", csv.string().c_str(), eig.string().c_str());
  if (!a.no_plot) {
    const std::filesystem::path gp = dir / "stability_sweep.gp", png = dir / "stability_sweep.png";
    std::ofstream g(gp);
    g << "# Spin mode and spectrum across " << sweep.name << ". Run: gnuplot stability_sweep.gp\n"
      << "set terminal pngcairo size 1400,600 font 'Sans,10'\nset output '" << png.string() << "'\n"
      << "set datafile separator ','\nset multiplot layout 1,2 title 'softpinch stability " << s.name << ": sweep of "
      << sweep.name << "' noenhanced\nset grid\n"
      << (sweep.log ? "set logscale x\n" : "") << "set xlabel '" << sweep.name << "' noenhanced\n"
      << "set xrange [" << sweep.start << ":" << sweep.stop << "]\nset cbrange ["
      << (sweep.log ? std::log10(sweep.start) : sweep.start) << ":" << (sweep.log ? std::log10(sweep.stop) : sweep.stop)
      << "]\n"
      << "set format x '%g'\nset ylabel 'damping ratio zeta of the spin mode (|zeta|, log)'\nset key top left\n"
      << "set logscale y\nset format y '%g'\n"
      << "plot '" << csv.string() << "' using 1:(abs($9)) every ::1 with linespoints pt 7 ps 0.6 lw 2 title '|zeta|', "
      << "'' using 1:($9 < 0 ? abs($9) : 1/0) every ::1 with points pt 6 ps 1.5 lc rgb 'red' title 'zeta < 0 (growing)', "
      << "1 with lines dt 2 lc rgb 'black' title 'critical damping'\n"
      << "unset logscale x\nunset logscale y\nset autoscale x\nset xlabel 'Re lambda [1/s]'\nset ylabel 'Im lambda [1/s]'\n"
      << "set cblabel '" << (sweep.log ? "log10 " : "") << sweep.name << "' noenhanced\n"
      << "plot '" << eig.string() << "' using 3:4:(" << (sweep.log ? "log10($1)" : "$1")
      << ") every ::1 with points pt 7 ps 0.5 palette notitle\n"
      << "unset multiplot\n";
    g.close();
    std::string msg;
    if (studies::run_gnuplot(gp, msg)) std::printf("  picture       %s\n", png.string().c_str());
    else std::printf("  picture       not drawn: %s\n", msg.c_str());
  }
  return 0;
}

}  // namespace

Command add_stability_command(CLI::App& app) {
  auto args = std::make_shared<StabilityArgs>();
  CLI::App* sub = app.add_subcommand(
      "stability", "eigenvalues of the linearised closed loop at an equilibrium, the spin mode, and c_phi sweeps");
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
  sub->add_option("--out", args->out, "output folder (default out/SCENARIO)")->type_name("DIR");
  sub->add_flag("--no-plot", args->no_plot, "do not draw the sweep picture");
  return {sub, [args] { return run_stability(*args); }};
}

}  // namespace softpinch::cli
