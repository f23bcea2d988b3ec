#include "softpinch/app/orbit_files.hpp"

#include <sstream>

#include "softpinch/io/interrupt.hpp"
#include "softpinch/io/json_output.hpp"
#include "softpinch/io/number_format.hpp"

namespace softpinch::app {

namespace fs = std::filesystem;

namespace {

constexpr const char* kPinNames[analysis::kOrbitPins] = {"dY", "dZ", "Zc", "spin_angle", "energy"};

nlohmann::json per_pin(const Eigen::VectorXd& v, double factor = 1) {
  nlohmann::json j = nlohmann::json::object();
  for (int i = 0; i < analysis::kOrbitPins && i < v.size(); ++i) j[kPinNames[i]] = v[i] * factor;
  return j;
}

std::string verdict_of(const analysis::OrbitSolve<StateVector<double>>& o) {
  if (o.status == analysis::OrbitStatus::failed) return "failed";
  if (o.status == analysis::OrbitStatus::drifts) return "no_orbit";
  for (const auto& m : o.multipliers)
    if (m.kind == analysis::MultiplierKind::nontrivial && std::abs(m.value) > 1) return "unstable";
  return "stable";
}

void write_period(io::AtomicFile& csv, const OrbitReport& rep) {
  std::string header;
  for (const auto& c : orbit_period_columns()) header += (header.empty() ? "" : ",") + c;
  csv << header << "\n";
  io::NumberWriter num;
  for (const auto& [t, y] : rep.period) {
    const std::vector<double> v = orbit_period_values(*rep.model, y, t);
    for (size_t i = 0; i < v.size(); ++i) csv << (i ? "," : "") << num(v[i]);
    csv << "\n";
  }
}

io::PlotResult plot_orbit(io::OutputSet& set, io::AtomicFile& period, io::AtomicFile& multipliers, const fs::path& dir,
                          const std::string& title) {
  std::ostringstream gp;
  gp << "set terminal pngcairo size 1400,600 font 'Sans,10'\n"
     << "set output image\nset datafile separator ','\nset key autotitle columnhead noenhanced\n"
     << "set multiplot layout 1,2 title " << io::gnuplot_quoted(title) << " noenhanced\n"
     << "set grid\nset title 'one period from the point'\nset xlabel 't [s]'\nset ylabel 'spin angle [rad]'\n"
     << "plot period using 't':'spin_angle' with lines lw 2 title 'spin angle phi'\n"
     << "set title 'Floquet multipliers'\nset xlabel 'Re'\nset ylabel 'Im'\nset size ratio -1\n"
     << "set parametric\nset trange [0:2*pi]\n"
     << "plot cos(t), sin(t) with lines lc 'gray' title 'unit circle', "
        "multipliers using 're':(strcol('kind') eq 'nontrivial' ? column('im') : 1/0) with points pt 7 ps 1.2 "
        "title 'nontrivial', multipliers using 're':(strcol('kind') ne 'nontrivial' ? column('im') : 1/0) with "
        "points pt 6 ps 1.6 title 'time and family (trivial)'\n"
     << "unset multiplot\n";
  return io::draw_picture(set, dir / "orbit.gp", "# A periodic orbit of the spin, or its drift per period.\n",
                          {{"period", period}, {"multipliers", multipliers}}, dir / "orbit.png", gp.str());
}

}  // namespace

const std::vector<std::string>& orbit_period_columns() {
  static const std::vector<std::string> columns = {"t",   "q11", "q20", "q21", "x",   "y",   "z",
                                                   "qw",  "qx",  "qy",  "qz",  "nu1", "nu2", "nu3",
                                                   "nu4", "nu5", "dissipated", "spin_angle", "energy"};
  return columns;
}

std::vector<double> orbit_period_values(const Model& m, const StateVector<double>& y, double t) {
  std::vector<double> v = {t};
  for (int i = 0; i < kNy; ++i) v.push_back(y[i]);
  v.push_back(analysis::spin_angle_of(configuration_of(y)));
  v.push_back(analysis::state_energy(m, y));
  return v;
}

nlohmann::json orbit_json(const OrbitInputs& in, const OrbitReport& rep) {
  const auto& o = rep.solve;
  nlohmann::json j;
  j["scenario"] = in.scenario.name;
  j["scenario_file"] = in.scenario.source.string();
  j["overrides"] = in.scenario.overrides;
  j["start"] = rep.start;
  j["status"] = std::string(analysis::orbit_status_name(o.status));
  j["verdict"] = verdict_of(o);
  j["message"] = o.message;
  j["period"] = o.period;
  j["period_error"] = rep.period_error;
  j["energy"] = rep.energy;
  j["energy_above_member"] = rep.energy_above;
  j["swing"] = rep.swing;
  const double per_second = o.period > 0 ? 1.0 / o.period : 0.0;
  j["drift_per_period"] = per_pin(o.pin_change);
  j["drift_per_period_error"] = per_pin(rep.pin_change_error);
  j["drift_rate"] = per_pin(o.pin_change, per_second);
  j["closing_residual"] = o.closing_residual;
  j["tolerance"] = in.tolerance;
  j["iterations"] = o.iterations;
  j["search_iterations"] = o.search_iterations;
  j["multiplier_error"] = rep.multiplier_error;
  nlohmann::json ms = nlohmann::json::array();
  for (const auto& m : o.multipliers)
    ms.push_back({{"re", m.value.real()}, {"im", m.value.imag()}, {"abs", std::abs(m.value)},
                  {"kind", std::string(analysis::multiplier_kind_name(m.kind))}, {"alignment", m.alignment}});
  j["multipliers"] = ms;
  const analysis::MemberCoordinates c =
      rep.member.found ? analysis::member_coordinates(*rep.model, rep.member.X) : analysis::MemberCoordinates{};
  j["member"] = {{"found", rep.member.found}, {"dY", c.dY}, {"dZ", c.dZ}, {"Zc", c.Zc}, {"spin_angle", c.spin_angle},
                 {"spin_re", rep.member_spin.eigenvalue.real()}, {"spin_im", rep.member_spin.eigenvalue.imag()},
                 {"spin_re_undamped", rep.member_spin.eigenvalue_undamped.real()}};
  j["integrator"] = {{"method", "dop853 with the variational equations"}, {"rtol", 1e-10}, {"atol", 1e-12},
                     {"check_rtol", 1e-12}, {"check_atol", 1e-14}};
  j["wall_seconds"] = rep.wall_seconds;
  j["parameters"] = io::parameters_json(in.scenario);
  return j;
}

void write_orbit_files(OrbitReport& rep, const fs::path& dir, bool plot) {
  io::OutputSet outputs;
  io::AtomicFile& period = outputs.add(dir / "orbit.csv");
  write_period(period, rep);
  io::AtomicFile& multipliers = outputs.add(dir / "orbit_multipliers.csv");
  multipliers << "re,im,abs,kind,alignment\n";
  io::NumberWriter num;
  for (const auto& m : rep.solve.multipliers)
    multipliers << num(m.value.real()) << "," << num(m.value.imag()) << "," << num(std::abs(m.value)) << ","
                << analysis::multiplier_kind_name(m.kind) << "," << num(m.alignment) << "\n";
  io::write_json(outputs.add(dir / "orbit.json"), rep.summary);
  if (plot)
    rep.plot = plot_orbit(outputs, period, multipliers, dir,
                          "softpinch orbit " + rep.summary.value("scenario", std::string()) + ": " +
                              rep.summary.value("verdict", std::string()));
  else
    io::retire_picture(outputs, dir / "orbit.gp", dir / "orbit.png");
  io::throw_if_interrupted();
  outputs.commit();
}

}  // namespace softpinch::app
