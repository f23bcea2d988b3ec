// Pictures of a finished study, each with the CSV it is drawn from (docs/studies.md):
// - map.csv: per grid point, the mean of the chosen metric over its samples, the fraction
//   held and held at a stable equilibrium (95 % Wilson intervals), and the counts that failed
//   or were unstable;
// - map.png: with two axes a heat map of the metric (grid points as cells, ticks at the
//   axis values, so c_φ = 0 sits beside a log range), failures marked ×, unstable ○; with
//   one axis the metric against the axis and, with random inputs, the basin fraction with
//   its interval;
// - basin.png: with random inputs and two axes, the fraction held (and stable) per cell;
// - scatter.png: with random inputs, the samples over two inputs, coloured by outcome;
// - a [sensitivity] study's sensitivity.json, sensitivity.csv (recomputed from the rows) and
//   sensitivity.png (sensitivity_pictures.hpp).
// Drawn with gnuplot; without it the scripts stay for the user to run, and an earlier
// picture of the same name is removed so a folder never shows a stale map.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "softpinch/studies/study_design.hpp"

namespace softpinch::app {

struct StudyMaps {
  std::vector<std::filesystem::path> written;  // CSVs and scripts
  std::vector<std::filesystem::path> images;   // PNGs drawn
  std::string message;                         // why pictures were not drawn, if not
};

// Reads DIR/samples.csv (complete) and writes the maps into DIR, tables, scripts and pictures
// committed together (output_file.hpp, plot.hpp); draw = false writes only the tables.
// Throws StudyError, OutputError and Interrupted.
StudyMaps write_study_maps(const studies::StudyDesign& d, const std::filesystem::path& dir, bool draw = true);

}  // namespace softpinch::app
