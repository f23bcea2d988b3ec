#include "softpinch/app/track.hpp"

#include <chrono>
#include <cmath>

#include "softpinch/analysis/spin_envelope.hpp"
#include "softpinch/app/track_files.hpp"
#include "softpinch/io/initial_state.hpp"
#include "softpinch/io/input_text.hpp"
#include "softpinch/io/interrupt.hpp"
#include "softpinch/io/output_folder.hpp"
#include "softpinch/io/progress.hpp"

namespace softpinch::app {

namespace fs = std::filesystem;

namespace {

double positive_option(const char* option, const std::string& text, double fallback, const char* allowed) {
  if (text.empty()) return fallback;
  const std::optional<double> v = io::parse_number(text);
  if (!v || !std::isfinite(*v) || !(*v > 0))
    throw io::ScenarioError(std::string(option) + " " + io::shown(text) + ": allowed is " + allowed);
  return *v;
}

}  // namespace

TrackInputs track_inputs(const TrackRequest& r) {
  TrackInputs in;
  io::Scenario s = io::load_scenario(r.scenario);
  for (const auto& set : r.sets) io::apply_setting(s, set);
  if (!r.t_end.empty()) {
    try {
      io::apply_setting(s, "t_end=" + r.t_end);
    } catch (const io::ScenarioError&) {
      throw io::ScenarioError("--t-end " + io::shown(r.t_end) + ": allowed is a finite number > 0");
    }
  }
  io::validate_scenario(s);
  in.window = positive_option("--window", r.window, 10.0, "a finite number > 0 [s]");
  in.dt_out = positive_option("--dt-out", r.dt_out, 0.005, "a finite number > 0 [s]");
  in.tolerance = positive_option("--tolerance", r.tolerance, 0.02, "a number in (0, 0.5]");
  if (in.tolerance > 0.5) throw io::ScenarioError("--tolerance " + io::shown(r.tolerance) + ": allowed is a number in (0, 0.5]");
  if (in.dt_out > 0.05)
    throw io::ScenarioError("--dt-out " + io::shown(r.dt_out) +
                            ": allowed is at most 0.05 s (ten samples per spin period of 2 Hz at least)");
  if (!r.envelope && in.window < in.dt_out)
    throw io::ScenarioError("--window " + io::shown(r.window.empty() ? "10" : r.window) +
                            ": allowed is at least the sample spacing --dt-out = " + io::format_number(in.dt_out) + " s");
  in.envelope = r.envelope;
  // A simulation's integration steps are bounded as simulate's (its samples are not written).
  if (!in.envelope) {
    SimulationOptions sim = s.sim;
    sim.dt_out = in.dt_out;
    io::RunInputs shown_as = io::run_inputs_as_settings(sim);
    if (!r.t_end.empty()) shown_as.t_end = "--t-end " + io::shown(r.t_end);
    io::check_run_cost(s, sim, shown_as, false, r.limits);
  }
  in.scenario = std::move(s);
  return in;
}

PowerLaw fit_power_law(const std::vector<analysis::TrackRow>& rows, double (*value)(const analysis::TrackRow&)) {
  PowerLaw law;
  if (rows.empty()) return law;
  const double t_last = rows.back().window.t_begin;
  std::vector<double> x, y;
  double sign = 0;
  for (const auto& r : rows) {
    const double t = r.window.t_begin, v = value(r);
    if (!(t >= 0.1 * t_last) || !(t > 0) || !std::isfinite(v) || v == 0) continue;
    if (sign == 0) sign = v > 0 ? 1 : -1;
    if (v * sign <= 0) return law;  // changes sign: no power law
    x.push_back(std::log(t));
    y.push_back(std::log(v * sign));
  }
  const size_t n = x.size();
  if (n < 3 || !(x.back() - x.front() > std::log(2.0))) return law;
  double mx = 0, my = 0;
  for (size_t i = 0; i < n; ++i) { mx += x[i]; my += y[i]; }
  mx /= static_cast<double>(n);
  my /= static_cast<double>(n);
  double sxx = 0, sxy = 0;
  for (size_t i = 0; i < n; ++i) { sxx += (x[i] - mx) * (x[i] - mx); sxy += (x[i] - mx) * (y[i] - my); }
  const double slope = sxy / sxx, icpt = my - slope * mx;
  double ss = 0;
  for (size_t i = 0; i < n; ++i) ss += std::pow(y[i] - icpt - slope * x[i], 2);
  law.fitted = true;
  law.exponent = -slope;
  law.exponent_error = std::sqrt(ss / static_cast<double>(n - 2) / sxx);
  law.t_from = std::exp(x.front());
  law.t_to = std::exp(x.back());
  law.points = static_cast<int>(n);
  return law;
}

namespace {

TrackReport run_track(const TrackInputs& in, bool quiet) {
  const io::InitialState init = io::initial_state(in.scenario);
  const Model& m = init.model;
  TrackReport rep;
  rep.method = in.envelope ? "envelope" : "simulation";
  const auto wall0 = std::chrono::steady_clock::now();
  io::Progress progress("track " + in.scenario.name + " t =", in.scenario.sim.t_end, "s",
                        io::Progress::style_for(quiet));
  const analysis::TrackSink sink = [&](const analysis::TrackRow& row) {
    rep.rows.push_back(row);
    progress.update(row.window.t_end);
  };
  if (in.envelope) {
    analysis::EnvelopeOptions eo;
    eo.t_end = in.scenario.sim.t_end;
    eo.tolerance = in.tolerance;
    const analysis::EnvelopeResult e = analysis::follow_envelope(m, init.y0, eo, sink);
    rep.status = std::string(analysis::envelope_status_name(e.status));
    rep.message = e.message;
    rep.t_end = e.t_end;
    rep.periods_integrated = e.periods_integrated;
    rep.periods_covered = e.periods_covered;
  } else {
    SimulationOptions sim = in.scenario.sim;
    sim.dt_out = in.dt_out;
    const SimulationResult r = analysis::track_simulation(m, init.y0, sim, in.window, sink);
    rep.status = std::string(status_name(r.status));
    if (r.status != Status::held) rep.message = r.failure_message.empty() ? rep.status : r.failure_message;
    rep.t_end = r.t_end;
    for (const auto& row : rep.rows) rep.periods_integrated += row.window.periods;
    rep.periods_covered = rep.periods_integrated;
  }
  progress.finish();
  io::throw_if_interrupted();
  rep.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  rep.spin_law = fit_power_law(rep.rows, [](const analysis::TrackRow& r) { return r.window.spin_rms; });
  rep.energy_law = fit_power_law(rep.rows, [](const analysis::TrackRow& r) { return r.energy_above; });
  rep.growth_law =
      fit_power_law(rep.rows, [](const analysis::TrackRow& r) { return r.spin.eigenvalue_undamped.real(); });
  rep.summary = track_json(in, rep);
  return rep;
}

}  // namespace

TrackReport track_run(const TrackRequest& request) { return run_track(track_inputs(request), request.quiet); }

TrackReport track_into(const TrackRequest& request, const fs::path& dir) {
  return track_into(track_inputs(request), request, dir);  // every input checked before the folder is claimed
}

TrackReport track_into(const TrackInputs& in, const TrackRequest& request, const fs::path& dir) {
  const io::OutputFolder folder(dir);
  TrackReport rep = run_track(in, request.quiet);
  rep.dir = dir;
  write_track_files(rep, dir, request.plot);
  return rep;
}

}  // namespace softpinch::app
