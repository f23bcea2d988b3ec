#include "softpinch/app/stability.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <optional>
#include <sstream>

#include "softpinch/observables.hpp"
#include "softpinch/app/hopf_criticality.hpp"
#include "softpinch/pose.hpp"
#include "softpinch/analysis/balance.hpp"
#include "softpinch/analysis/equilibrium_branch.hpp"
#include "softpinch/io/initial_state.hpp"
#include "softpinch/io/input_text.hpp"
#include "softpinch/io/interrupt.hpp"
#include "softpinch/io/json_output.hpp"
#include "softpinch/io/number_format.hpp"
#include "softpinch/io/output_file.hpp"
#include "softpinch/io/output_folder.hpp"
#include "softpinch/io/progress.hpp"

namespace softpinch::app {

namespace {

nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

// Settings whose Hopf point --hopf locates: the closed loop is affine in each, and the spin
// mode's crossing is what is asked for.
constexpr std::string_view kHopfParameters[] = {"c_phi"};

std::string joined(const auto& names) {
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "" : ", ") + std::string(n);
  return list;
}

nlohmann::json complex_json(std::complex<double> z) { return {z.real(), z.imag()}; }

Model with_value(const Model& m, const std::string& name, double v) {
  io::Scenario tmp;
  tmp.params = m.p;
  io::find_setting(name)->set(tmp, v);
  return Model(tmp.params, m.q0);
}

std::string sweep_script(const io::Scenario& s, const Sweep& sweep) {
  std::ostringstream g;
  g << "set terminal pngcairo size 1400,600 font 'Sans,10'\nset output image\n"
    << "set datafile separator ','\nset multiplot layout 1,2 title "
    << io::gnuplot_quoted("softpinch stability " + s.name + ": sweep of " + sweep.name) << " noenhanced\nset grid\n"
    << (sweep.log ? "set logscale x\n" : "") << "set xlabel " << io::gnuplot_quoted(sweep.name) << " noenhanced\n"
    << "set xrange [" << sweep.start << ":" << sweep.stop << "]\nset cbrange ["
    << (sweep.log ? std::log10(sweep.start) : sweep.start) << ":" << (sweep.log ? std::log10(sweep.stop) : sweep.stop)
    << "]\n"
    << "set format x '%g'\nset ylabel 'damping ratio zeta of the spin mode (|zeta|, log)'\nset key top left\n"
    << "set logscale y\nset format y '%g'\n"
    << "plot sweep using 1:(abs($9)) every ::1 with linespoints pt 7 ps 0.6 lw 2 title '|zeta|', "
    << "'' using 1:($9 < 0 ? abs($9) : 1/0) every ::1 with points pt 6 ps 1.5 lc rgb 'red' title 'zeta < 0 (growing)', "
    << "1 with lines dt 2 lc rgb 'black' title 'critical damping'\n"
    << "unset logscale x\nunset logscale y\nset autoscale x\nset xlabel 'Re lambda [1/s]'\nset ylabel 'Im lambda [1/s]'\n"
    << "set cblabel " << io::gnuplot_quoted((sweep.log ? "log10 " : "") + sweep.name) << " noenhanced\n"
    << "plot eigenvalues using 3:4:(" << (sweep.log ? "log10($1)" : "$1")
    << ") every ::1 with points pt 7 ps 0.5 palette notitle\n"
    << "unset multiplot\n";
  return g.str();
}

// Where the stored equilibrium came from: the --at file, or a point given in memory.
std::string source_of(const StabilityRequest& req) { return req.at.empty() ? "the given equilibrium" : req.at; }

// The stored equilibrium of the request (--at, or one given in memory), checked to be one of
// MODEL; none for the scenario's X_d.
std::optional<Configuration<double>> stored_point(const StabilityRequest& req, const Model& model) {
  if (req.at.empty() && !req.at_point) return std::nullopt;
  const Configuration<double> X = req.at_point ? *req.at_point : read_configuration(req.at);
  check_stored_equilibrium(source_of(req), req.scenario, model, X, "the scenario");
  return X;
}

// The equilibrium to linearise at: the scenario's X_d, or STORED, polished.
analysis::Equilibrium equilibrium_for(const StabilityRequest& req, const Model& model, const Pose& pose,
                                      const std::optional<Configuration<double>>& stored) {
  const bool from_pose = !stored;
  const analysis::Equilibrium eq = from_pose ? analysis::find_equilibrium(model, pose.X, req.options)
                                             : analysis::polish_equilibrium(model, *stored, req.options);
  io::throw_if_interrupted();  // the search ended early (failure interrupted)
  // A starting point outside the physical region is bad input.
  if (eq.failure == analysis::EquilibriumFailure::starting_point_not_physical)
    throw io::ScenarioError((from_pose ? "equilibrium" : "--at " + io::shown(source_of(req))) + ": " + eq.message);
  return eq;
}

// The sweep's two CSV files and picture, staged in OUTPUTS; rows are written as they are
// computed.
void stage_sweep(const StabilityRequest& req, const Model& model, const Configuration<double>& X,
                 const std::filesystem::path& dir, io::OutputSet& outputs, StabilityResult& result) {
  const Sweep& sweep = *req.sweep;
  const std::filesystem::path csv = dir / "stability_sweep.csv", eig = dir / "stability_sweep_eigenvalues.csv";
  result.sweep_files = {csv, eig};
  io::AtomicFile& out = outputs.add(csv);
  io::AtomicFile& out_eig = outputs.add(eig);
  io::NumberWriter num(12);
  out << sweep.name
      << ",verdict,zero_count,spectral_abscissa,spin_re,spin_im,spin_frequency_hz,spin_natural_frequency_hz,"
         "spin_damping_ratio,spin_share,jacobian_fd_error\n";
  out_eig << sweep.name << ",index,re,im\n";
  io::Progress progress("stability sweep of " + sweep.name, sweep.count, "values", io::Progress::style_for(req.quiet));
  for (int k = 0; k < sweep.count; ++k) {
    io::throw_if_interrupted();
    const double v = sweep.value(k);
    const analysis::StabilityReport r = analysis::analyse_stability(with_value(model, sweep.name, v), X);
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
  result.sweep_non_finite = num.non_finite();
  if (!req.plot) {
    io::retire_picture(outputs, dir / "stability_sweep.gp", dir / "stability_sweep.png");
    return;
  }
  result.plot = io::draw_picture(outputs, dir / "stability_sweep.gp",
                                 "# Spin mode and spectrum across " + sweep.name + ".\n",
                                 {{"sweep", out}, {"eigenvalues", out_eig}}, dir / "stability_sweep.png",
                                 sweep_script(req.scenario, sweep));
}

}  // namespace

double Sweep::value(int k) const {
  if (count == 1) return start;
  const double s = static_cast<double>(k) / (count - 1);
  if (!log) return start + (stop - start) * s;
  // STOP/START can overflow (1e-300 to 1e10): then through the logarithms, which cannot.
  const double ratio = stop / start;
  if (std::isfinite(ratio) && ratio > 0) return start * std::pow(ratio, s);
  if (k == 0 || k == count - 1) return k == 0 ? start : stop;
  return std::exp(std::log(start) + s * (std::log(stop) - std::log(start)));
}

const std::vector<std::string>& sweepable_settings() {
  // Which settings V contains does not depend on their values: the defaults' equilibrium
  // answers for every scenario. (At a point that is not at rest the estimator gains would
  // count too: they scale terms that vanish only at rest.)
  static const std::vector<std::string> names = [] {
    const Parameters p;
    const Pose pose = build_initial_pose(p, PoseSpec{});
    const Model model(p, pose.X.q);
    const analysis::Equilibrium eq = analysis::find_equilibrium(model, pose.X);
    return analysis::settings_at_fixed_equilibrium(model, eq.X);
  }();
  return names;
}

Sweep parse_sweep(const std::string& spec, const io::Scenario& s) {
  const std::string shown_spec = "--sweep " + io::shown(spec);
  auto bad = [&](const std::string& why) {
    return io::ScenarioError(shown_spec + ": " + why + "; allowed is NAME=START:STOP:N[:log] with 1 <= N <= " +
                             std::to_string(kMaxSweepValues) + " (log needs 0 < START, STOP)");
  };
  const auto eq = spec.find('=');
  if (eq == std::string::npos) throw bad("no '='");
  Sweep sw;
  sw.name = spec.substr(0, eq);
  const auto& sweepable = sweepable_settings();
  if (std::find(sweepable.begin(), sweepable.end(), sw.name) == sweepable.end())
    throw io::ScenarioError(shown_spec + ": '" + io::shown(sw.name) +
                            "' cannot be swept at a fixed equilibrium; allowed are " + joined(sweepable));
  std::vector<std::string> parts;
  std::stringstream ss(spec.substr(eq + 1));
  for (std::string part; std::getline(ss, part, ':');) parts.push_back(part);
  if (parts.size() < 3 || parts.size() > 4) throw bad("expected 3 or 4 fields after '='");
  // The number grammar of every option (input_text.hpp).
  const std::optional<double> start = io::parse_number(parts[0]), stop = io::parse_number(parts[1]);
  if (!start || !std::isfinite(*start)) throw bad("START '" + io::shown(parts[0]) + "' is not a finite number");
  if (!stop || !std::isfinite(*stop)) throw bad("STOP '" + io::shown(parts[1]) + "' is not a finite number");
  const std::optional<long long> count = io::parse_count(parts[2]);
  if (!count) throw bad("N '" + io::shown(parts[2]) + "' is not a whole number");
  if (parts.size() == 4) {
    if (parts[3] != "log") throw bad("the fourth field '" + io::shown(parts[3]) + "' is not 'log'");
    sw.log = true;
  }
  if (*count < 1 || *count > kMaxSweepValues) throw bad("N = " + io::shown(parts[2]));
  sw.start = *start;
  sw.stop = *stop;
  sw.count = static_cast<int>(*count);
  if (sw.log && !(sw.start > 0 && sw.stop > 0)) throw bad("log spacing needs START, STOP > 0");
  // One value is START alone: a STOP beside it would be accepted and ignored.
  if (sw.count == 1 && sw.start != sw.stop) throw bad("N = 1 is the one value START; write START:START:1 (or N >= 2)");
  // Every value against the setting's bounds and the scenario's rules.
  const io::Setting* setting = io::find_setting(sw.name);
  for (int k = 0; k < sw.count; ++k) {
    io::Scenario t = s;
    const double v = sw.value(k);
    setting->set(t, v);
    try {
      if (!std::isfinite(v)) throw io::ScenarioError(sw.name + " = " + io::format_number(v));
      io::validate_scenario(t);
    } catch (const io::ScenarioError& e) {
      throw io::ScenarioError(shown_spec + ": value " + std::to_string(k + 1) + " of " + std::to_string(sw.count) +
                              ", " + e.what());
    }
  }
  return sw;
}

void check_hopf_parameter(const std::string& name) {
  for (auto n : kHopfParameters)
    if (n == name) return;
  throw io::ScenarioError("--hopf " + io::shown(name) + ": no Hopf point is located in '" + io::shown(name) +
                          "'; allowed is " + joined(kHopfParameters));
}

Configuration<double> read_configuration(const std::filesystem::path& given) {
  const std::string at = "--at " + io::shown(given.string());
  std::error_code ec;
  // FILE#K: the K-th special point of a branch.json.
  std::filesystem::path path = given;
  long special = 0;
  if (const std::string text = given.string(); !std::filesystem::exists(given, ec) && text.find('#') != std::string::npos) {
    const std::optional<long long> k = io::parse_count(text.substr(text.rfind('#') + 1));
    if (!k || *k < 1) throw io::ScenarioError(at + ": allowed after '#' is the number K >= 1 of a special point");
    special = static_cast<long>(*k);
    path = text.substr(0, text.rfind('#'));
  }
  if (std::filesystem::is_directory(path, ec))
    throw io::ScenarioError(at + ": is a folder; allowed is a file, an equilibrium.json (or a summary.json, "
                            "its final state)");
  if (!std::filesystem::exists(path, ec)) throw io::ScenarioError(at + ": no such file");
  // A FIFO (or a device) would block the open or never end: refused before it is opened.
  if (!std::filesystem::is_regular_file(path, ec))
    throw io::ScenarioError(at + ": not a regular file (a FIFO, a device or a socket); allowed is a file, an "
                            "equilibrium.json (or a summary.json, its final state)");
  std::ifstream in(path);
  if (!in) throw io::ScenarioError(at + ": cannot read the file: " + std::strerror(errno));
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw io::ScenarioError(at + ": not JSON (" + io::shown(e.what(), 120) + ")");
  }
  const bool branch = j.is_object() && j.contains("special_points") && j.contains("start");
  if (special > 0 && !(branch && j["special_points"].is_array()))
    throw io::ScenarioError(at + ": '#K' picks a special point of a branch.json, and this file is none");
  if (special > static_cast<long>(branch ? j["special_points"].size() : 0))
    throw io::ScenarioError(at + ": the branch has " + std::to_string(j["special_points"].size()) +
                            " special points; allowed is #1 to #" + std::to_string(j["special_points"].size()));
  // equilibrium.json (at the top), a summary.json (its final state), a branch.json (its start,
  // or special point K).
  const nlohmann::json& b = special > 0           ? j["special_points"][special - 1]["state"]
                            : branch               ? j["start"]["state"]
                            : j.contains("q")      ? j
                            : j.contains("final")  ? j["final"]
                                                   : j;
  Configuration<double> X;
  try {
    for (int i = 0; i < 3; ++i) X.q[i] = b.at("q").at(i).get<double>();
    for (int i = 0; i < 3; ++i) X.x[i] = b.at("x").at(i).get<double>();
    for (int i = 0; i < 4; ++i) X.quat[i] = b.at("quaternion").at(i).get<double>();
  } catch (const nlohmann::json::exception&) {
    throw io::ScenarioError(at + ": needs q [3], x [3] and quaternion [4] at the top, under \"final\" (summary.json) "
                            "or a branch.json's \"start\"");
  }
  return X;
}

namespace {

// What to do about a stored point that is not an equilibrium of scenario S. A branch's point
// is one of the branch's controller, whose q(0) is that of its START: where S builds q(0)
// from "desired" compressions (they follow the continued setting), the advice is to fix them
// at the numbers the branch started with (its parameters_at_start).
std::string stored_point_advice(const std::string& source, const io::Scenario& s) {
  const std::string fallback = " (store it at these settings, or start where it was found)";
  const std::string file = source.substr(0, source.rfind('#'));
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) return fallback;
  nlohmann::json j;
  try {
    std::ifstream in(file);
    j = nlohmann::json::parse(in);
  } catch (const std::exception&) {
    return fallback;
  }
  if (!j.is_object() || !j["parameters_at_start"].is_object() || !j["range"].is_object() ||
      !j["parameter"].is_object())
    return fallback;
  std::string sets;
  for (const char* name : {"dx1_0", "dx2_0"}) {
    const io::Setting* st = io::find_setting(name);
    const nlohmann::json held = j["parameters_at_start"].value(name, nlohmann::json());
    if (st && std::holds_alternative<std::string>(st->get(s)) && held.is_number())
      sets += std::string(" --set ") + name + "=" + io::format_number(held.get<double>());
  }
  if (sets.empty()) return fallback;
  const std::string param = j["parameter"].value("name", std::string("the setting"));
  return " (a branch's points are equilibria of its own controller, whose q(0) is that of its START " + param +
         " = " + io::format_number(j["range"].value("start", 0.0)) + "; here dx1_0 and dx2_0 are \"desired\" and " +
         "follow " + param + ": fix them as the branch started with" + sets + ")";
}

}  // namespace

void check_stored_equilibrium(const std::string& source, const io::Scenario& s, const Model& model,
                              const Configuration<double>& X, const std::string& settings) {
  const double residual = analysis::balance_residual(model, X);
  if (residual <= kStoredEquilibriumResidual) return;
  throw io::ScenarioError("--at " + io::shown(source, 200) + ": its point is not an equilibrium of " + settings +
                          ": balance residual " + io::format_digits(residual, 3) + ", allowed is at most " +
                          io::format_number(kStoredEquilibriumResidual) + stored_point_advice(source, s));
}

nlohmann::json stability_json(const analysis::StabilityReport& r) {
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

namespace {

// The equilibrium, its linearisation, the Hopf point and stability.json's content;
// CLAIM_FOLDER, when given, claims the output folder after the inputs are checked and before
// the work.
StabilityResult compute(const StabilityRequest& req, const Model& model, const Pose& pose,
                        const std::function<void()>& claim_folder) {
  const io::Scenario& s = req.scenario;
  const std::optional<Configuration<double>> stored = stored_point(req, model);
  if (claim_folder) claim_folder();

  StabilityResult result;
  result.equilibrium = equilibrium_for(req, model, pose, stored);
  const analysis::Equilibrium& eq = result.equilibrium;
  result.equilibrium_source =
      req.at.empty() && !req.at_point ? "minimising movement (" + eq.solver + ")" : source_of(req);
  if (!eq.converged) return result;
  result.report = analysis::analyse_stability(model, eq.X);

  Workspace<double> ws;
  const Observables o = observe(model, make_state(eq.X, Vec5<double>(Vec5<double>::Zero())), ws);
  nlohmann::json& j = result.json;
  j = stability_json(*result.report);
  j["scenario"] = s.name;
  j["equilibrium"] = io::state_json(o);
  j["equilibrium"]["balance_residual"] = eq.balance_residual;
  j["equilibrium"]["source"] = result.equilibrium_source;
  j["parameters"] = io::parameters_json(s);
  // The Hopf point at the same equilibrium (V has no c_phi: X stays an equilibrium for all).
  if (req.hopf) {
    result.hopf = analysis::locate_damping_hopf_with_error(model, eq.X);
    io::throw_if_interrupted();  // the location ended early (a failure)
    j["hopf"] = hopf_json(*result.hopf);
    j["hopf"]["criticality"] = hopf_criticality_json(model, eq.X, *result.hopf);
  }
  return result;
}

}  // namespace

StabilityResult analyse_request(const StabilityRequest& req) {
  const Pose pose = io::initial_pose(req.scenario);
  return compute(req, Model(req.scenario.params, pose.X.q), pose, {});
}

StabilityResult stability_into(const StabilityRequest& req, const std::filesystem::path& dir) {
  const io::Scenario& s = req.scenario;
  const Pose pose = io::initial_pose(s);
  const Model model(s.params, pose.X.q);
  std::optional<io::OutputFolder> folder;  // held from before the work to the end
  StabilityResult result = compute(req, model, pose, [&] { folder.emplace(dir); });
  result.dir = dir;
  if (!result.report) return result;
  io::OutputSet outputs;
  result.json_non_finite = io::write_json(outputs.add(dir / "stability.json"), result.json);
  if (req.sweep) stage_sweep(req, model, result.equilibrium.X, dir, outputs, result);
  io::throw_if_interrupted();
  outputs.commit();
  return result;
}

std::vector<analysis::StabilityReport> sweep_reports(const Model& model, const Configuration<double>& X,
                                                     const std::string& name, const std::vector<double>& values) {
  const auto& allowed = sweepable_settings();
  if (std::find(allowed.begin(), allowed.end(), name) == allowed.end())
    throw io::ScenarioError("sweep '" + io::shown(name) + "': it cannot be swept at a fixed equilibrium; allowed are " +
                            joined(allowed));
  std::vector<Model> models;
  for (double v : values) {
    io::Scenario at;
    at.params = model.p;
    io::apply_setting(at, name + "=" + io::format_number(v));  // the setting's own bounds
    models.push_back(with_value(model, name, v));
  }
  std::vector<analysis::StabilityReport> reports;
  reports.reserve(values.size());
  for (const Model& m : models) {
    io::throw_if_interrupted();
    reports.push_back(analysis::analyse_stability(m, X));
  }
  return reports;
}

nlohmann::json hopf_json(const analysis::DampingHopf& h) {
  const bool located = h.status == analysis::HopfStatus::located;
  return {{"parameter", "c_phi"},
          {"status", std::string(analysis::hopf_status_name(h.status))},
          {"c_phi_star", located ? number_or_null(h.c_star) : nlohmann::json(nullptr)},
          {"c_phi_error", located ? number_or_null(h.c_star_error) : nlohmann::json(nullptr)},
          {"eigenvalue", {number_or_null(h.eigenvalue.real()), number_or_null(h.eigenvalue.imag())}},
          {"frequency_hz", number_or_null(h.frequency_hz)},
          {"dre_dc", number_or_null(h.re_derivative)},
          {"re_at_zero", number_or_null(h.re_at_zero)},
          {"im_at_zero", number_or_null(h.im_at_zero)},
          {"spin_share", number_or_null(h.spin_share)},
          {"relative_precision", number_or_null(h.relative_precision)},
          {"rounding_floor", number_or_null(h.rounding_floor)},
          {"bracket", {number_or_null(h.bracket_low), number_or_null(h.bracket_high)}},
          {"affinity_error", number_or_null(h.affinity_error)},
          {"iterations", h.iterations},
          {"message", h.message}};
}

}  // namespace softpinch::app
