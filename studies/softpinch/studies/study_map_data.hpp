// The data of a finished study's maps: per grid point, the samples' count, the mean of the
// map's metric, how many were held, held at a stable equilibrium, failed and unstable; and
// map.csv, the table the pictures (app/study_maps.hpp) are drawn from (docs/studies.md).
#pragma once

#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "softpinch/io/output_file.hpp"
#include "softpinch/studies/study_design.hpp"

namespace softpinch::studies {

struct MapCell {
  long samples = 0, with_metric = 0, held = 0, stable = 0, failed = 0, unstable = 0;
  double metric_sum = 0;
  // The metric's mean over the cell's samples that have it; NaN when none does.
  double metric_mean() const;
};

// One cell per grid point, in grid order, from a complete SAMPLES (samples.csv), and, when
// STATUSES is given, the statuses that occur in it (held, contact_lost, …, failed). Throws
// StudyError when the file is missing, of another design, or not complete, or when the
// metric is not one of its columns.
std::vector<MapCell> read_map_cells(const StudyDesign& d, const std::filesystem::path& samples,
                                    std::set<std::string>* statuses = nullptr);

// When every sample of a finished SAMPLES (samples.csv) failed (status failed: no run, so no
// metric to map), the one line that says so: how many, by failure, the first sample's error,
// and that the rows are kept; none otherwise. Throws as read_map_cells.
std::optional<std::string> every_sample_failed(const StudyDesign& d, const std::filesystem::path& samples);

// map.csv of CELLS: grid_point, the axes' indices and values, samples, METRIC_mean, the
// held and stable fractions with their 95 % Wilson intervals, failed, unstable.
void write_map_csv(io::AtomicFile& csv, const StudyDesign& d, const std::vector<MapCell>& cells);

}  // namespace softpinch::studies
