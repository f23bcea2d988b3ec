#include "softpinch/analysis/family_track.hpp"

namespace softpinch::analysis {

TrackRow track_row(const Model& m, const WindowStats& w, const MemberOptions& opt) {
  TrackRow row;
  row.window = w;
  row.stride = w.periods;
  row.member = member_of(m, w.X_mean, opt);
  const Configuration<double>& X = row.member.found ? row.member.X : w.X_mean;
  row.coords = member_coordinates(m, X);
  if (row.member.found) row.spin = member_spin(m, X);
  row.energy_above = w.energy_mean - row.coords.potential;
  return row;
}

SimulationResult track_simulation(const Model& m, const StateVector<double>& y0, const SimulationOptions& opt,
                                  double window, const TrackSink& sink, const SampleSink& samples) {
  SpinWindows windows(m, window);
  return simulate(m, y0, opt, [&](double t, const StateVector<double>& y) {
    if (samples) samples(t, y);
    if (windows.add(t, y)) sink(track_row(m, windows.last()));
  });
}

}  // namespace softpinch::analysis
