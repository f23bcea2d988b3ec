// The grid of a finished stiffness × c_φ study, read back from its folder (design.json and
// map.csv, as study_maps.hpp wrote them): what `continuation --hopf-curve --over` draws the
// Hopf curve over (hopf_curve_files.hpp).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace softpinch::app {

// The grid of a finished two-axis study over a stiffness and c_φ, as its maps left it:
// DIR/design.json for the axes and DIR/map.csv for the cells (study_maps.hpp).
struct StudyMapGrid {
  std::string study;                // the design's name
  std::string metric;               // the map's metric (map.csv's column METRIC_mean)
  std::vector<double> stiffness;    // the stiffness axis's values, as sampled
  std::vector<double> damping;      // the c_phi axis's values
  struct Cell {
    double stiffness = 0, damping = 0;
    double value = 0;               // the metric's mean over the cell; NaN when none
    long failed = 0, unstable = 0;  // samples not held, linearisations unstable
  };
  std::vector<Cell> cells;          // one per grid point, in map.csv's order
};

// PARAMETER names the curve's branch parameter: "k" (k1 = k2 together), "k1" or "k2". The
// study must have exactly two axes: one over c_phi, the other over that stiffness (an axis
// "k1" tied to "k2" is "k"). Throws StudyError (one line: the folder, what it has, what is
// allowed) when design.json or map.csv is missing or unreadable or the axes do not fit.
StudyMapGrid read_stiffness_damping_map(const std::filesystem::path& dir, const std::string& parameter);

}  // namespace softpinch::app
