#include "softpinch/app/continuation_files.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>

#include <nlohmann/json.hpp>

#include "softpinch/io/input_text.hpp"
#include "softpinch/io/number_format.hpp"
#include "softpinch/io/json_output.hpp"

namespace softpinch::app {

namespace {

using Point = analysis::BranchPoint<Configuration<double>>;

// The columns shared by branch.csv and special_points.csv after the leading ones.
const char* kStateColumns =
    "q11,q20,q21,x,y,z,quat_w,quat_x,quat_y,quat_z,dx1,dx2,dY,dZ,M_hat_error,balance_residual,verdict,"
    "spectral_abscissa,spin_re,spin_im,spin_frequency_hz,spin_damping_ratio,spin_share";

using Numbers = io::NumberWriter;  // %.17g: every digit of a double

// An error estimate: every digit, or an empty field where there is none (not a non-finite
// output: the estimate is unknown, the value it belongs to is not).
std::string estimate(Numbers& num, double v) { return std::isfinite(v) ? num(v) : std::string(); }
nlohmann::json estimate_json(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

std::string state_columns(const BranchPointReport& r, Numbers& num) {
  std::ostringstream o;
  for (int i = 0; i < 3; ++i) o << num(r.q[i]) << ",";
  for (int i = 0; i < 3; ++i) o << num(r.x[i]) << ",";
  for (int i = 0; i < 4; ++i) o << num(r.quat[i]) << ",";
  o << num(r.dx1) << "," << num(r.dx2) << "," << num(r.dY) << "," << num(r.dZ) << "," << num(r.M_hat_error) << ","
    << num(r.balance_residual) << "," << analysis::verdict_name(r.stability.verdict) << ","
    << num(r.stability.spectral_abscissa) << "," << num(r.stability.spin.eigenvalue.real()) << ","
    << num(r.stability.spin.eigenvalue.imag()) << "," << num(r.stability.spin.frequency_hz) << ","
    << num(r.stability.spin.damping_ratio) << "," << num(r.stability.spin.spin_share);
  return o.str();
}

// A table in the shape branch.csv and special_points.csv share: per point of ITEMS, LEAD's
// cell, the parameter's value, the arclength, the state's columns of its report in REPORTS and
// TAIL's cells; the header FIRST, the parameter's name, arclength, the state's and REST. The
// count of non-finite numbers written into NON_FINITE.
template <class Items, class Lead, class Tail>
std::string points_csv(const std::string& first, const std::string& parameter, const std::string& rest,
                       const Items& items, const std::vector<BranchPointReport>& reports, Lead&& lead, Tail&& tail,
                       long* non_finite) {
  Numbers num(17);
  std::ostringstream csv;
  csv << first << "," << parameter << ",arclength," << kStateColumns << "," << rest << "\n";
  for (size_t i = 0; i < items.size(); ++i) {
    const auto& item = items[i];
    csv << lead(i, item) << "," << num(item.p) << "," << num(item.arclength) << "," << state_columns(reports[i], num)
        << "," << tail(item, num) << "\n";
  }
  if (non_finite) *non_finite = num.non_finite();
  return csv.str();
}

nlohmann::json complex_json(std::complex<double> z) { return {z.real(), z.imag()}; }

nlohmann::json configuration_json(const Configuration<double>& X) {
  return {{"q", {X.q[0], X.q[1], X.q[2]}},
          {"x", {X.x[0], X.x[1], X.x[2]}},
          {"quaternion", {X.quat[0], X.quat[1], X.quat[2], X.quat[3]}}};
}

nlohmann::json spin_json(const analysis::SpinMode& s) {
  return {{"eigenvalue", complex_json(s.eigenvalue)},
          {"frequency_hz", s.frequency_hz},
          {"damping_ratio", s.damping_ratio},
          {"spin_share", s.spin_share}};
}

// 1-based column of NAME in branch.csv.
int branch_column(const std::string& name) {
  const std::vector<std::string>& obs = branch_observables();
  const auto it = std::find(obs.begin(), obs.end(), name);
  return 4 + static_cast<int>(it - obs.begin());  // after index, p, arclength
}

// branch.json's special points: each with its error, state and spin mode.
nlohmann::json special_points_json(const ContinuationRequest& request, const ContinuationResult& result) {
  const std::string& pname = request.parameter.name;
  const auto& br = result.branch;
  nlohmann::json special = nlohmann::json::array();
  for (size_t i = 0; i < br.special.size(); ++i) {
    const auto& s = br.special[i];
    const BranchPointReport& r = result.special_reports[i];
    const std::string type(analysis::special_point_type_name(s.type));
    const double f = std::abs(s.eigenvalue.imag()) / (2 * std::numbers::pi);
    special.push_back({{"type", type},
                       {pname, s.p},
                       {pname + "_error", estimate_json(s.error)},
                       {"path_error", estimate_json(s.path_error)},
                       {"located", s.located},
                       {"arclength", s.arclength},
                       {"eigenvalue", complex_json(s.eigenvalue)},
                       {"frequency_hz", f},
                       {"precision", s.precision},
                       {"refined", s.refined},
                       {"iterations", s.iterations},
                       {"after_point", s.after_point},
                       {"balance_residual", r.balance_residual},
                       {"state", configuration_json(s.X)},
                       {"spectral_abscissa", r.stability.spectral_abscissa},
                       {"spin_mode", spin_json(r.stability.spin)}});
  }
  return special;
}

}  // namespace

const std::vector<std::string>& branch_observables() {
  static const std::vector<std::string> names = {"q11", "q20", "q21", "x", "y", "z", "quat_w", "quat_x", "quat_y",
                                                 "quat_z", "dx1", "dx2", "dY", "dZ", "M_hat_error"};
  return names;
}

std::string branch_csv(const ContinuationRequest& request, const ContinuationResult& result, long* non_finite) {
  return points_csv(
      "index", request.parameter.name, "stable,zeros_ok,zero_ratio,tangent_p,newton_iterations,step,path_error",
      result.branch.points, result.reports, [](size_t i, const Point&) { return std::to_string(i); },
      [](const Point& pt, Numbers& num) {
        return std::string(pt.stable ? "1" : "0") + "," + (pt.zeros_ok ? "1" : "0") + "," + num(pt.zero_ratio) + "," +
               num(pt.tangent.size() > 0 ? pt.tangent[pt.tangent.size() - 1] : std::nan("")) + "," +
               std::to_string(pt.newton_iterations) + "," + num(pt.step) + "," + estimate(num, pt.path_error);
      },
      non_finite);
}

std::string special_points_csv(const ContinuationRequest& request, const ContinuationResult& result,
                               long* non_finite) {
  return points_csv(
      "type", request.parameter.name,
      "eigenvalue_re,eigenvalue_im,frequency_hz,precision,refined,iterations,after_point," + request.parameter.name +
          "_error,path_error,located",
      result.branch.special, result.special_reports,
      [](size_t, const auto& s) { return analysis::special_point_type_name(s.type); },
      [](const auto& s, Numbers& num) {
        const double f = std::abs(s.eigenvalue.imag()) / (2 * std::numbers::pi);
        return num(s.eigenvalue.real()) + "," + num(s.eigenvalue.imag()) + "," + num(f) + "," + num(s.precision) +
               "," + (s.refined ? "1" : "0") + "," + std::to_string(s.iterations) + "," +
               std::to_string(s.after_point) + "," + estimate(num, s.error) + "," + estimate(num, s.path_error) + "," +
               (s.located ? "1" : "0");
      },
      non_finite);
}

ContinuationFiles write_continuation_files(io::OutputSet& set, const std::filesystem::path& dir,
                                           const ContinuationRequest& request, const ContinuationResult& result) {
  ContinuationFiles files;
  Numbers num(17);
  const std::string& pname = request.parameter.name;
  const auto& br = result.branch;

  long branch_non_finite = 0, special_non_finite = 0;
  io::AtomicFile& csv = set.add(dir / "branch.csv");
  csv << branch_csv(request, result, &branch_non_finite);
  files.branch_csv = &csv;

  io::AtomicFile& eig = set.add(dir / "branch_eigenvalues.csv");
  eig << "index," << pname << ",eigenvalue,re,im\n";
  for (size_t i = 0; i < br.points.size(); ++i) {
    const Point& pt = br.points[i];
    for (int k = 0; k < pt.eigenvalues.size(); ++k)
      eig << std::to_string(i) << "," << num(pt.p) << "," << std::to_string(k) << "," << num(pt.eigenvalues[k].real())
          << "," << num(pt.eigenvalues[k].imag()) << "\n";
  }
  files.eigenvalues_csv = &eig;

  io::AtomicFile& sp = set.add(dir / "special_points.csv");
  sp << special_points_csv(request, result, &special_non_finite);
  files.special_csv = &sp;
  files.csv_non_finite = branch_non_finite + num.non_finite() + special_non_finite;

  const analysis::ContinuationOptions& o = request.options;
  int zeros_failed = 0, unstable = 0;
  double worst_residual = 0, worst_zero = 0;
  for (size_t i = 0; i < br.points.size(); ++i) {
    zeros_failed += br.points[i].zeros_ok ? 0 : 1;
    unstable += br.points[i].stable ? 0 : 1;
    worst_residual = std::max(worst_residual, result.reports[i].balance_residual);
    worst_zero = std::max(worst_zero, br.points[i].zero_ratio);
  }
  nlohmann::json j;
  j["scenario"] = request.scenario.name;
  j["parameter"] = {{"name", pname}, {"sets", request.parameter.fields}, {"unit", request.parameter.unit}};
  j["range"] = {{"start", request.start}, {"stop", request.stop}};
  j["options"] = {{"ds", o.ds},
                  {"ds_min", o.ds_min},
                  {"ds_max", o.ds_max},
                  {"max_steps", o.max_steps},
                  {"newton_tolerance", o.newton_tolerance},
                  {"residual_tolerance", o.residual_tolerance},
                  {"refine_tolerance", o.refine_tolerance},
                  {"zero_tolerance", o.zero_tolerance},
                  {"path_tolerance", o.path_tolerance},
                  {"parameter_scale", br.parameter_scale},
                  {"phase", std::string(analysis::branch_phase_name(request.phase))},
                  {"phase_taken_at", std::string(analysis::phase_condition_name(o.phase))}};
  j["start"] = {{"starting_point", request.at ? "the stored equilibrium " + request.at_file + " at " + pname + " = " +
                                                     io::format_number(request.start) + " (polished)"
                                               : "the initial pose at " + pname + " = " + io::format_number(request.start) +
                                                     " (minimising movement, " + result.start.solver + ")"},
                {"balance_residual", result.start.balance_residual},
                {"wall_seconds", result.start.wall_seconds},
                {"state", configuration_json(result.start.X)}};
  j["end"] = {{"reason", std::string(analysis::branch_end_name(br.end))}, {"detail", br.end_detail}};
  j["points"] = br.points.size();
  j["steps"] = {{"accepted", br.steps}, {"rejected", br.rejected_steps}, {"corrector_solves", br.corrector_solves}};
  j["checks"] = {{"max_balance_residual", worst_residual},
                 {"max_zero_ratio", worst_zero},
                 {"points_with_zero_check_failed", zeros_failed},
                 {"unstable_points", unstable}};
  j["special_points"] = special_points_json(request, result);
  // The tolerance the branch kept on its own path error, and what it reached.
  j["path_error"] = {{"tolerance", br.path_tolerance},
                     {"estimated", br.path_error_estimated},
                     {"max_estimate", estimate_json(br.max_path_error)},
                     {"kept", br.path_error_estimated && br.max_path_error <= br.path_tolerance},
                     {"estimator", "step doubling, local order " +
                                       std::to_string(analysis::local_error_order(o.phase)) + ", accumulated with sign"}};
  j["timing"] = {{"wall_seconds", result.wall_seconds},
                 {"branch_seconds", result.branch_seconds},
                 {"start_seconds", result.start.wall_seconds}};
  io::Scenario at_start = request.scenario;
  for (const std::string& f : request.parameter.fields) io::find_setting(f)->set(at_start, request.start);
  j["parameters_at_start"] = io::parameters_json(at_start);
  files.json_non_finite = io::write_json(set.add(dir / "branch.json"), j);
  return files;
}

io::PlotResult plot_bifurcation(io::OutputSet& set, ContinuationFiles& files, const std::filesystem::path& dir,
                            const ContinuationRequest& request, const ContinuationResult& result,
                            const std::string& observable) {
  const std::string& pname = request.parameter.name;
  const int col = branch_column(observable);
  // branch.csv: index, p, arclength, the observables, balance_residual, verdict,
  // spectral_abscissa, spin_re, ..., stable (1-based gnuplot columns).
  const int abscissa_col = 4 + static_cast<int>(branch_observables().size()) + 2;
  const int spin_re_col = abscissa_col + 1;
  const int stable_col = abscissa_col + 6;
  const double lo = std::min(request.start, request.stop), hi = std::max(request.start, request.stop);
  const bool logx = lo > 0 && hi / lo >= 10;
  const std::string xlabel = pname + (request.parameter.unit.empty() ? "" : " [" + request.parameter.unit + "]");
  std::ostringstream g;
  g << "set terminal pngcairo size 1200,1300 font 'Sans,10'\nset output image\nset datafile separator ','\n"
    << "set multiplot layout 3,1 title "
    << io::gnuplot_quoted("softpinch continuation " + request.scenario.name + ": X_d along " + pname + " (" +
                      std::string(analysis::branch_end_name(result.branch.end)) + ")")
    << " noenhanced\nset grid\n"
    << (logx ? "set logscale x\nset format x '%g'\n" : "") << "set xrange [" << io::format_number(lo) << ":"
    << io::format_number(hi) << "]\nset lmargin 12\nset rmargin 30\nset xlabel " << io::gnuplot_quoted(xlabel)
    << " noenhanced\nset key outside right\n"
    // Solid where stable, dashed where not; each segment runs to its neighbour's first point.
    << "set ylabel " << io::gnuplot_quoted(observable) << " noenhanced\n"
    << "ps = -1; pu = -1\n"
    << "plot branch using 2:(s = column(" << stable_col << "), v = (s == 1 || ps == 1) ? column(" << col
    << ") : 1/0, ps = s, v) every ::1 with lines lw 2 lc rgb '#1f4e9c' title 'stable', "
    << "'' using 2:(s = column(" << stable_col << "), v = (s == 0 || pu == 0) ? column(" << col
    << ") : 1/0, pu = s, v) every ::1 with lines lw 2 dt 2 lc rgb '#c0392b' title 'unstable', "
    << "special using (strcol(1) eq 'fold' ? column(2) : 1/0):" << col
    << " every ::1 with points pt 9 ps 2 lc rgb 'black' title 'fold', "
    << "'' using (strcol(1) eq 'hopf' ? column(2) : 1/0):" << col
    << " every ::1 with points pt 6 ps 2 lw 2 lc rgb 'black' title 'Hopf'\n"
    << "set ylabel 'Re lambda [1/s]'\n"
    << "plot branch using 2:" << abscissa_col
    << " every ::1 with lines lw 2 lc rgb '#1f4e9c' title 'spectral abscissa', '' using 2:"
    << spin_re_col
    << " every ::1 with lines lw 1 dt 3 lc rgb '#2c7a3f' title 'spin mode', 0 with lines lc rgb 'black' notitle, "
    << "special using (strcol(1) eq 'hopf' ? column(2) : 1/0):(0) every ::1 with points pt 6 ps 2 lw 2 lc rgb "
       "'black' title 'Hopf'\n"
    << "set ylabel 'sgn(Re lambda) log10(1 + |Re lambda|)'\n"
    << "plot eigenvalues using 2:(sgn($4) * log10(1 + abs($4))) every ::1 with points pt 7 ps 0.5 lc rgb '#555555' "
       "title 'non-zero eigenvalues', 0 with lines lc rgb 'black' notitle\n"
    << "unset multiplot\n";
  return io::draw_picture(set, dir / "bifurcation.gp",
                      "# X_d along " + pname + ", its stability, and the real parts of the spectrum.\n",
                      {{"branch", *files.branch_csv}, {"eigenvalues", *files.eigenvalues_csv},
                       {"special", *files.special_csv}},
                      dir / "bifurcation.png", g.str());
}

}  // namespace softpinch::app
