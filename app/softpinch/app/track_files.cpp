#include "softpinch/app/track_files.hpp"

#include <sstream>

#include "softpinch/io/interrupt.hpp"
#include "softpinch/io/json_output.hpp"
#include "softpinch/io/number_format.hpp"

namespace softpinch::app {

namespace fs = std::filesystem;

const std::vector<std::string>& track_columns() {
  static const std::vector<std::string> columns = {
      "t", "t_end", "periods", "stride", "period", "spin_rms", "spin_peak", "angle_amplitude", "energy_mean",
      "energy_above", "member_found", "balance_residual", "dY", "dZ", "Yc", "Zc", "spin_angle", "q11", "q20", "q21",
      "potential", "spin_re", "spin_im", "spin_re_undamped", "spin_im_undamped", "spin_frequency_hz"};
  return columns;
}

std::vector<double> track_values(const analysis::TrackRow& r) {
  const analysis::WindowStats& w = r.window;
  const analysis::MemberCoordinates& c = r.coords;
  return {w.t_begin, w.t_end, static_cast<double>(w.periods), static_cast<double>(r.stride), w.period(),
          w.spin_rms, w.spin_peak, w.angle_amplitude, w.energy_mean, r.energy_above,
          r.member.found ? 1.0 : 0.0, r.member.balance_residual, c.dY, c.dZ, c.Yc, c.Zc, c.spin_angle,
          c.q[0], c.q[1], c.q[2], c.potential, r.spin.eigenvalue.real(), r.spin.eigenvalue.imag(),
          r.spin.eigenvalue_undamped.real(), r.spin.eigenvalue_undamped.imag(), r.spin.frequency_hz};
}

namespace {

nlohmann::json law_json(const PowerLaw& law) {
  if (!law.fitted) return nullptr;
  return {{"exponent", law.exponent}, {"exponent_error", law.exponent_error}, {"t_from", law.t_from},
          {"t_to", law.t_to}, {"points", law.points}};
}

io::PlotResult plot_track(io::OutputSet& set, io::AtomicFile& csv, const fs::path& dir, const std::string& title) {
  std::ostringstream gp;
  gp << "set terminal pngcairo size 1400,900 font 'Sans,10'\n"
     << "set output image\nset datafile separator ','\nset key autotitle columnhead noenhanced\n"
     << "f = track\nset multiplot layout 2,2 title " << io::gnuplot_quoted(title) << " noenhanced\n"
     << "set grid\nset xlabel 't [s]'\nset logscale x\nset format x '10^{%L}'\n"
     << "set logscale y\nset format y '10^{%L}'\nset key top right\n"
     << "set title 'spin amplitude and the energy above the member'\nset ylabel 'rms spin rate [rad/s], E above [mJ]'\n"
     << "plot f using 't':'spin_rms' with lines lw 2 title 'spin rate rms', "
        "f using 't':(1e3*column('energy_above')) with lines lw 2 title 'E - V(member) [mJ]'\n"
     << "set title 'growth rate of the member''s spin mode at c_phi = 0'\nset ylabel '|Re lambda_spin| [1/s]'\n"
     << "plot f using 't':(column('spin_re_undamped') > 0 ? column('spin_re_undamped') : 1/0) with points pt 7 ps 0.4 "
        "title 'Re > 0 (grows)', f using 't':(column('spin_re_undamped') < 0 ? -column('spin_re_undamped') : 1/0) "
        "with points pt 7 ps 0.4 title 'Re < 0 (decays)'\n"
     << "unset logscale y\nset format y '%g'\n"
     << "set title 'the member: contact differences and midpoint'\nset ylabel '[mm]'\n"
     << "plot f using 't':(1e3*column('dY')) with lines lw 2 title 'Y1 - Y2', f using 't':(1e3*column('dZ')) with "
        "lines lw 2 title 'Z1 - Z2', f using 't':(1e3*column('Zc')) with lines lw 2 title '(Z1 + Z2)/2'\n"
     << "set title 'the member: spin angle and the swing'\nset ylabel '[rad]'\n"
     << "plot f using 't':'spin_angle' with lines lw 2 title 'spin angle phi', f using 't':'angle_amplitude' with "
        "lines lw 2 title 'swing amplitude'\n"
     << "unset multiplot\n";
  return io::draw_picture(set, dir / "family_track.gp", "# Where on the equilibrium family the motion is.\n",
                          {{"track", csv}}, dir / "family_track.png", gp.str());
}

}  // namespace

nlohmann::json track_json(const TrackInputs& in, const TrackReport& rep) {
  nlohmann::json j;
  j["scenario"] = in.scenario.name;
  j["scenario_file"] = in.scenario.source.string();
  j["overrides"] = in.scenario.overrides;
  j["method"] = rep.method;
  j["status"] = rep.status;
  j["message"] = rep.message;
  j["t_end_requested"] = in.scenario.sim.t_end;
  j["t_end"] = rep.t_end;
  j["rows"] = rep.rows.size();
  j["periods_integrated"] = rep.periods_integrated;
  j["periods_covered"] = rep.periods_covered;
  j["wall_seconds"] = rep.wall_seconds;
  if (in.envelope) {
    j["envelope_tolerance"] = in.tolerance;
  } else {
    j["window"] = in.window;
    j["dt_out"] = in.dt_out;
  }
  j["integrator"] = {{"method", std::string(method_name(in.scenario.sim.method))},
                     {"rtol", in.scenario.sim.control.rtol}, {"atol", in.scenario.sim.control.atol}};
  j["laws"] = {{"spin_rms", law_json(rep.spin_law)}, {"energy_above", law_json(rep.energy_law)},
               {"spin_re_undamped", law_json(rep.growth_law)}};
  if (!rep.rows.empty()) {
    const std::vector<double> v = track_values(rep.rows.back());
    nlohmann::json last;
    for (size_t i = 0; i < v.size(); ++i) last[track_columns()[i]] = v[i];
    j["last"] = last;
  }
  j["parameters"] = io::parameters_json(in.scenario);
  return j;
}

void write_track_files(TrackReport& rep, const fs::path& dir, bool plot) {
  io::OutputSet outputs;
  io::AtomicFile& csv = outputs.add(dir / "family_track.csv");
  std::string line;
  for (const auto& c : track_columns()) {
    if (!line.empty()) line += ',';
    line += c;
  }
  csv << line << "\n";
  io::NumberWriter num;
  for (const auto& row : rep.rows) {
    line.clear();
    for (const double v : track_values(row)) {
      if (!line.empty()) line += ',';
      line += num(v);
    }
    csv << line << "\n";
  }
  io::write_json(outputs.add(dir / "track.json"), rep.summary);
  if (plot)
    rep.plot = plot_track(outputs, csv, dir, "softpinch track " + rep.summary.value("scenario", std::string()) + " (" +
                                                 rep.method + "): " + rep.status);
  else
    io::retire_picture(outputs, dir / "family_track.gp", dir / "family_track.png");
  io::throw_if_interrupted();
  outputs.commit();
}

}  // namespace softpinch::app
