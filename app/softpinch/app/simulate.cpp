#include "softpinch/app/simulate.hpp"

#include <algorithm>
#include <cstdio>
#include <sstream>

#include "softpinch/io/initial_state.hpp"
#include "softpinch/io/input_text.hpp"
#include "softpinch/io/interrupt.hpp"
#include "softpinch/io/json_output.hpp"
#include "softpinch/io/output_folder.hpp"
#include "softpinch/io/progress.hpp"
#include "softpinch/io/trajectory_csv.hpp"

namespace softpinch::app {

namespace fs = std::filesystem;

io::Scenario resolve_scenario(const std::string& name, const std::vector<std::string>& sets) {
  io::Scenario s = io::load_scenario(name);
  for (const auto& a : sets) io::apply_setting(s, a);
  io::validate_scenario(s);
  return s;
}

io::Scenario simulate_scenario(const std::string& name, const std::vector<std::string>& sets,
                               const std::string& t_end, const std::string& dt_out, const io::RunLimits& limits) {
  io::Scenario s = io::load_scenario(name);
  for (const auto& set : sets) io::apply_setting(s, set);
  auto apply_option = [&](const char* option, const char* setting, const std::string& value) {
    try {
      io::apply_setting(s, std::string(setting) + "=" + value);
    } catch (const io::ScenarioError&) {
      throw io::ScenarioError(std::string(option) + " " + io::shown(value) + ": allowed is a finite number > 0");
    }
  };
  if (!t_end.empty()) apply_option("--t-end", "t_end", t_end);
  if (!dt_out.empty()) apply_option("--dt-out", "dt_out", dt_out);
  if (!(s.sim.dt_out > 0))
    throw io::ScenarioError((dt_out.empty() ? std::string("dt_out = 0") : "--dt-out " + io::shown(dt_out)) +
                            ": allowed is a number > 0 for simulate (the trajectory needs samples)");
  // A --t-end shorter than the sample spacing the user did not set is --t-end's error.
  if (!t_end.empty() && dt_out.empty() && s.sim.dt_out > s.sim.t_end)
    throw io::ScenarioError("--t-end " + io::shown(t_end) + ": allowed is t_end >= dt_out = " +
                            io::format_number(s.sim.dt_out) + " s (the sample spacing; --dt-out sets it)");
  if (!t_end.empty() && s.sim.method == Method::rk4 && s.sim.dt_fixed > s.sim.t_end)
    throw io::ScenarioError("--t-end " + io::shown(t_end) + ": allowed is t_end >= dt = " +
                            io::format_number(s.sim.dt_fixed) + " s (the rk4 step)");
  io::validate_scenario(s);
  io::RunInputs shown_as = io::run_inputs_as_settings(s.sim);
  if (!t_end.empty()) shown_as.t_end = "--t-end " + io::shown(t_end);
  if (!dt_out.empty()) shown_as.dt_out = "--dt-out " + io::shown(dt_out);
  io::check_run_cost(s, s.sim, shown_as, true, limits);
  return s;
}

namespace {

std::string failure_line(const SimulationResult& r, const io::TrajectoryWriter& trajectory,
                         const std::vector<std::string>& summary_non_finite) {
  std::string line;
  if (r.status == Status::integration_failed) {
    char buf[80];
    std::snprintf(buf, sizeof buf, "integration failed at t = %.6g s", r.t_end);
    line = buf;
    if (r.failed_check != Check::none)
      line += ": " + std::string(check_name(r.failed_check)) +
              (r.failure_message.empty() ? "" : " (" + r.failure_message + ")");
  }
  std::string where;
  if (trajectory.non_finite_rows() > 0) {
    std::string columns;
    for (const auto& c : trajectory.non_finite_columns()) columns += (columns.empty() ? "" : ", ") + c;
    char buf[64];
    std::snprintf(buf, sizeof buf, " from t = %.6g s", trajectory.first_non_finite_t());
    where = "trajectory.csv (" + io::shown(columns) + buf + ")";
  }
  if (!summary_non_finite.empty())
    where += (where.empty() ? "" : " and ") + std::string("summary.json (") + summary_non_finite.front() +
             (summary_non_finite.size() > 1 ? ", ..." : "") + ")";
  if (!where.empty())
    line += (line.empty() ? "integration failed: " : "; ") + std::string("non-finite numbers in ") + where +
            ", written as nan/inf and listed in summary.json";
  return line;
}

}  // namespace

nlohmann::json summary_json(const io::Scenario& s, const SimulationResult& r, const Observables& final_obs,
                            const Pose& pose, const DesiredCompression& dxd) {
  nlohmann::json j;
  j["scenario"] = s.name;
  j["scenario_file"] = s.source.string();
  j["overrides"] = s.overrides;
  j["status"] = std::string(status_name(r.status));
  j["failed_check"] = std::string(check_name(r.failed_check));  // "none" unless integration_failed
  j["failure_message"] = r.failure_message;
  j["steps"] = r.steps;
  j["rejected_steps"] = r.rejected_steps;
  j["rhs_evaluations"] = r.rhs_evaluations;
  const std::pair<const char*, double> results[] = {
      {"t_end", r.t_end}, {"wall_seconds", r.wall_seconds}, {"energy_initial", r.energy_initial},
      {"energy_final", r.energy_final}, {"dissipated", r.dissipated}, {"energy_identity_error", r.energy_identity_error},
      {"max_energy_increase", r.max_energy_increase}, {"max_constraint_residual", r.max_constraint_residual},
      {"max_rim_angle_deg", r.max_rim_angle_deg}};
  for (const auto& [key, value] : results) j[key] = value;
  j["desired_compression"] = {dxd.dx1, dxd.dx2};
  j["desired_force"] = dxd.F;
  j["integrator"] = {{"method", std::string(method_name(s.sim.method))},
                     {"rtol", s.sim.control.rtol},
                     {"atol", s.sim.control.atol},
                     {"dt", s.sim.dt_fixed}};
  if (s.sim.method == Method::automatic) j["integrator"].update(io::method_switches_json(r));
  j["initial_pose"] = {{"q", io::json_array(pose.X.q)},
                       {"x", io::json_array(pose.X.x)},
                       {"quaternion", io::json_array(pose.X.quat)},
                       {"newton_iterations", pose.iterations},
                       {"newton_residual", pose.residual}};
  j["parameters"] = io::parameters_json(s);
  j["final"] = io::state_json(final_obs);
  j["final"]["energy"] = final_obs.energy;
  j["final"]["paper_dP_W"] = final_obs.paper_potential;
  return j;
}

io::PlotResult plot_transients(io::OutputSet& set, io::AtomicFile& csv, const fs::path& out_dir, double dxd1,
                               double dxd2, double mass, const std::string& title) {
  std::ostringstream gp;
  gp << "set terminal pngcairo size 1500,900 font 'Sans,10'\n"
     << "set output image\n"
     << "set datafile separator ','\n"
     << "set key autotitle columnhead noenhanced\n"
     << "f = trajectory\n"
     << "set multiplot layout 2,3 title " << io::gnuplot_quoted(title) << " noenhanced\n"
     << "set grid\nset xlabel 't [s]'\nset key top right\n"
     << "set offsets 0, 0, graph 0.05, graph 0.05  # reference lines clear of the border\n"
     << "set ylabel '[mm]'\nset title 'contact differences'\n"
     << "plot f using 't':(1e3*column('dY')) with lines lw 2 title 'Y1 - Y2', "
        "f using 't':(1e3*column('dZ')) with lines lw 2 title 'Z1 - Z2'\n"
     << "set title 'tip compressions'\n"
     << "plot f using 't':(1e3*column('dx1')) with lines lw 2 title 'dx1', "
        "f using 't':(1e3*column('dx2')) with lines lw 2 title 'dx2', "
     << 1e3 * dxd1 << " with lines dt 2 lc rgb 'black' title 'dx_d1', " << 1e3 * dxd2
     << " with lines dt 3 lc rgb 'gray40' title 'dx_d2'\n"
     << "set ylabel '[rad/s]'\nset title 'spin rate e_x^T omega_s'\n"
     << "plot f using 't':'spin_rate' with lines lw 2 title 'spin rate'\n"
     << "set ylabel '[kg]'\nset title 'mass estimate'\n"
     << "plot f using 't':'M_hat' with lines lw 2 title 'M_hat', " << mass
     << " with lines dt 2 lc rgb 'black' title 'M'\n"
     << "set ylabel '[J]'\nset title 'energy E and the paper''s dP + W'\n"
     << "plot f using 't':'E' with lines lw 2 title 'E', f using 't':'paper_dP_W' with lines lw 2 title 'dP + W'\n"
     << "set ylabel '[deg]'\nset title 'contact angles from the link axes'\n"
     << "plot f using 't':'rim1_deg' with lines lw 2 title 'finger 1', "
        "f using 't':'rim2_deg' with lines lw 2 title 'finger 2', 90 with lines dt 2 lc rgb 'red' title 'rim'\n"
     << "unset multiplot\n";
  return io::draw_picture(set, out_dir / "transients.gp", "# Transient responses (like the paper's Fig. 5).\n",
                          {{"trajectory", csv}}, out_dir / "transients.png", gp.str());
}

namespace {

nlohmann::json non_finite_json(const io::NonFiniteRows& n) {
  nlohmann::json j = {{"rows", n.rows}, {"columns", n.columns}};
  if (n.rows > 0) j["first_t"] = n.first_t;
  return j;
}

// The outputs after the run, staged beside trajectory.csv and committed with it: summary.json
// and the picture. REPORT has the run; its final state, Δx_d, picture and failure are set here.
void finish_outputs(const io::Scenario& s, const Model& model, const Pose& pose, io::OutputSet& outputs,
                    io::AtomicFile& trajectory_file, const io::TrajectoryWriter& trajectory,
                    const SimulateOptions& options, SimulateReport& report) {
  const SimulationResult& r = report.run;
  Workspace<double> ws;
  report.final_state = observe(model, r.final_state, ws);
  report.dxd = model.dxd;
  nlohmann::json summary = summary_json(s, r, report.final_state, pose, model.dxd);
  summary["trajectory_non_finite"] = non_finite_json(trajectory.non_finite());
  const std::vector<std::string> non_finite = io::write_json(outputs.add(report.dir / "summary.json"), summary);

  if (options.plot)
    report.plot = plot_transients(outputs, trajectory_file, report.dir, model.dxd.dx1, model.dxd.dx2, s.params.M,
                                  "softpinch simulate " + s.name + ": " + std::string(status_name(r.status)));
  else
    io::retire_picture(outputs, report.dir / "transients.gp", report.dir / "transients.png");
  // An earlier view.html shows the earlier run: gone with it (--view writes the new one).
  outputs.retire(report.dir / "view.html");
  io::throw_if_interrupted();
  outputs.commit();
  report.failure = failure_line(r, trajectory, non_finite);
}

}  // namespace

SimulateReport simulate_into(const io::Scenario& s, const fs::path& dir, const SimulateOptions& options) {
  if (options.view && !viewer_available()) throw ViewError(viewer_missing_reason());
  const io::InitialState init = io::initial_state(s);
  const Model& model = init.model;
  const io::OutputFolder folder(dir);

  // Every output is staged and renamed at the end, together, or not at all.
  io::OutputSet outputs;
  io::AtomicFile& trajectory_file = outputs.add(dir / "trajectory.csv");
  io::TrajectoryWriter trajectory(trajectory_file);
  Workspace<double> ws;
  io::Progress progress("simulate " + s.name + " t =", s.sim.t_end, "s", io::Progress::style_for(options.quiet));
  SimulateReport report;
  report.dir = dir;
  report.run = simulate(model, init.y0, s.sim, [&](double t, const StateVector<double>& y) {
    trajectory.write(t, observe(model, y, ws));
    progress.update(t);
  });
  progress.finish();
  finish_outputs(s, model, init.pose, outputs, trajectory_file, trajectory, options, report);
  return report;
}

RecordedRun record_run(const io::Scenario& s, bool quiet) {
  const io::InitialState init = io::initial_state(s);
  const Model& model = init.model;
  RecordedRun rec;
  rec.pose = init.pose;
  Workspace<double> ws;
  io::NonFiniteRows non_finite;
  io::Progress progress("simulate " + s.name + " t =", s.sim.t_end, "s", io::Progress::style_for(quiet));
  if (s.sim.dt_out > 0) rec.trajectory.reserve(static_cast<size_t>(s.sim.t_end / s.sim.dt_out + 2) * io::kTrajectoryColumns);
  rec.run = simulate(model, init.y0, s.sim, [&](double t, const StateVector<double>& y) {
    const io::TrajectoryRow row = io::trajectory_row(t, observe(model, y, ws));
    rec.trajectory.insert(rec.trajectory.end(), row.begin(), row.end());
    non_finite.add(row);
    progress.update(t);
  });
  progress.finish();
  rec.final_state = observe(model, rec.run.final_state, ws);
  rec.dxd = model.dxd;
  rec.summary = summary_json(s, rec.run, rec.final_state, rec.pose, model.dxd);
  rec.summary["trajectory_non_finite"] = non_finite_json(non_finite);
  return rec;
}

SimulateReport save_recorded_run(const io::Scenario& s, const RecordedRun& rec, const fs::path& dir,
                                 const SimulateOptions& options) {
  if (options.view && !viewer_available()) throw ViewError(viewer_missing_reason());
  const Model model(s.params, rec.pose.X.q);  // the run's model: the controller references q(0)
  const io::OutputFolder folder(dir);
  io::OutputSet outputs;
  io::AtomicFile& trajectory_file = outputs.add(dir / "trajectory.csv");
  io::TrajectoryWriter trajectory(trajectory_file);
  io::TrajectoryRow row;
  for (size_t k = 0; k + io::kTrajectoryColumns <= rec.trajectory.size(); k += io::kTrajectoryColumns) {
    std::copy_n(rec.trajectory.begin() + static_cast<std::ptrdiff_t>(k), io::kTrajectoryColumns, row.begin());
    trajectory.write(row);
  }
  SimulateReport report;
  report.dir = dir;
  report.run = rec.run;
  finish_outputs(s, model, rec.pose, outputs, trajectory_file, trajectory, options, report);
  return report;
}

}  // namespace softpinch::app
