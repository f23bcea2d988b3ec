// The two-parameter curve c_φ*(k) of the Hopf point in c_φ along a branch of equilibria
// (analysis/hopf.hpp; docs/stability.md, docs/outputs.md) as CSVs and pictures, drawn over a
// stiffness_damping_map study's heat map (study_map_grid.hpp) when one is given.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "softpinch/analysis/hopf.hpp"
#include "softpinch/app/study_map_grid.hpp"
#include "softpinch/io/output_file.hpp"

namespace softpinch::app {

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
