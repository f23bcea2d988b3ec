// Where on the equilibrium family a motion is, window by window (docs/spin_fate.md): the
// window's averages (spin_windows.hpp), the member it oscillates about (family_member.hpp),
// that member's coordinates and spin mode, and the energy above it.
#pragma once

#include <functional>

#include "softpinch/analysis/family_member.hpp"
#include "softpinch/analysis/spin_windows.hpp"
#include "softpinch/simulator.hpp"

namespace softpinch::analysis {

struct TrackRow {
  WindowStats window;
  FamilyMember member;
  MemberCoordinates coords;   // of the member (of X̄ when no member was found)
  MemberSpin spin;            // at the member (not found when no member was found)
  double energy_above = 0;    // mean E over the window − V(member) [J]
  long stride = 0;            // periods this row stands for (1 per period of a simulation's window)
};

// The row of a window.
TrackRow track_row(const Model& m, const WindowStats& w, const MemberOptions& opt = {});

using TrackSink = std::function<void(const TrackRow&)>;

// A simulation of M from Y0 with OPT (its samples, every opt.dt_out, are what the windows
// see), cut into windows of at least WINDOW seconds; SINK gets each window's row as it
// closes. SAMPLES, when given, also gets every sample. Throws as simulate.
SimulationResult track_simulation(const Model& m, const StateVector<double>& y0, const SimulationOptions& opt,
                                  double window, const TrackSink& sink, const SampleSink& samples = {});

}  // namespace softpinch::analysis
