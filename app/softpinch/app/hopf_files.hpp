// Outputs of the Hopf point in c_φ (analysis/hopf.hpp; docs/stability.md, docs/outputs.md):
// its JSON block, and the two-parameter curve c_φ*(k) along a branch of equilibria as a CSV
// and pictures, drawn over a stiffness_damping_map study's heat map when one is given.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "softpinch/analysis/hopf.hpp"
#include "softpinch/io/output_file.hpp"

namespace softpinch::app {

// The "hopf" block of stability.json: every field of H, null where it does not apply (c_φ*
// of a spin that is stable without damping).
nlohmann::json hopf_json(const analysis::DampingHopf& h);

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

struct HopfCurveFiles {
  std::vector<std::filesystem::path> written;  // CSVs and scripts
  std::vector<std::filesystem::path> images;   // PNGs drawn
  std::string message;                         // why a picture was not drawn, if one was not
};

// Writes into DIR, all committed together (output_file.hpp, plot.hpp):
// - hopf_curve.csv: one row per branch point (PARAMETER, status, c_phi_star, frequency_hz,
//   dre_dc, re_at_zero, im_at_zero, spin_share, relative_precision, rounding_floor,
//   iterations, affinity_error); empty fields where a value does not apply;
// - hopf_curve_zeros.csv: where c_φ*(k) reaches 0 (PARAMETER, low, high, refined, ...);
// - hopf_curve.gp/.png: c_φ*(PARAMETER) on log axes above Re λ_spin(PARAMETER, c_φ = 0);
// - with STUDY (a stiffness_damping_map result folder): hopf_over_study.csv (the study's
//   cells, placed on the picture's axes: the c_phi = 0 row as a band below the log range)
//   and hopf_over_study.gp/.png, the curve over the study's heat map.
// The study is read and checked before anything is written. draw = false writes the CSVs
// only. Throws StudyError, OutputError and Interrupted.
HopfCurveFiles write_hopf_curve(const std::filesystem::path& dir, const std::string& parameter,
                                const std::vector<analysis::HopfCurvePoint>& curve,
                                const std::vector<analysis::HopfCurveZero>& zeros,
                                const std::optional<std::filesystem::path>& study = std::nullopt, bool draw = true,
                                const std::string& title = "softpinch Hopf curve");
// The same files staged in OUT (a command's OutputSet), committed by the caller.
HopfCurveFiles stage_hopf_curve(io::OutputSet& out, const std::filesystem::path& dir, const std::string& parameter,
                                const std::vector<analysis::HopfCurvePoint>& curve,
                                const std::vector<analysis::HopfCurveZero>& zeros,
                                const std::optional<std::filesystem::path>& study = std::nullopt, bool draw = true,
                                const std::string& title = "softpinch Hopf curve");

}  // namespace softpinch::app
