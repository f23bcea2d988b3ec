#include "softpinch/studies/study_map_data.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <string>

#include "softpinch/io/csv.hpp"
#include "softpinch/io/input_text.hpp"
#include "softpinch/io/number_format.hpp"
#include "softpinch/studies/statistics.hpp"
#include "softpinch/studies/study_checks.hpp"
#include "softpinch/studies/study_run.hpp"
#include "softpinch/studies/study_sample.hpp"
#include "softpinch/studies/study_folder.hpp"

namespace softpinch::studies {

double MapCell::metric_mean() const {
  return with_metric ? metric_sum / static_cast<double>(with_metric) : std::nan("");
}

std::vector<MapCell> read_map_cells(const StudyDesign& d, const std::filesystem::path& samples,
                                    std::set<std::string>* statuses) {
  check_study_folder(d, samples.parent_path(), true);
  std::ifstream in(samples);
  const std::vector<std::string> header = read_samples_header(in, d);
  if (header.empty())
    throw StudyError(samples.string() + ": missing, or not the samples of this design; run the study first");
  const int c_metric = column_index(header, d.maps.metric), c_status = column_index(header, "status");
  const int c_verdict = d.evaluate.stability ? column_index(header, "verdict") : -1;
  std::string line;
  if (c_metric >= static_cast<int>(header.size()))
    throw StudyError("[maps] metric = \"" + d.maps.metric + "\": not a column of this study's samples.csv" +
                     (d.evaluate.stability ? "" : " (stability columns need [evaluate] stability = true)"));
  std::vector<MapCell> cells(static_cast<size_t>(d.grid_points()));
  long rows = 0;
  for (long lineno = 2; std::getline(in, line); ++lineno) {
    const std::int64_t i = check_sample_row(d, line, samples, lineno, "run the study again (--fresh starts over)");
    const std::vector<std::string> f = io::split_csv_line(line);
    MapCell& c = cells[static_cast<size_t>(i / d.replicates)];
    ++rows;
    ++c.samples;
    const bool held = f[c_status] == "held";
    if (statuses) statuses->insert(f[c_status]);
    c.held += held;
    c.failed += !held;
    if (c_verdict >= 0) {
      c.stable += held && f[c_verdict] == "stable_on_family";
      c.unstable += f[c_verdict] == "unstable";
    }
    if (!f[c_metric].empty()) {
      c.metric_sum += io::parse_number(f[c_metric]).value_or(0);  // checked: a finite number
      ++c.with_metric;
    }
  }
  if (rows != d.sample_count())
    throw StudyError(samples.string() + " holds " + std::to_string(rows) + " of " + std::to_string(d.sample_count()) +
                     " samples; finish the study (run it again) before drawing its maps");
  return cells;
}

std::optional<std::string> every_sample_failed(const StudyDesign& d, const std::filesystem::path& samples) {
  std::ifstream in(samples);
  const std::vector<std::string> header = read_samples_header(in, d);
  if (header.empty()) return std::nullopt;
  const int c_status = column_index(header, "status"), c_failure = column_index(header, "failure");
  const int c_error = column_index(header, "error");
  std::map<std::string, long> by_failure;
  std::string first_error;
  long rows = 0;
  std::string line;
  while (std::getline(in, line)) {
    const std::vector<std::string> f = io::split_csv_line(line);
    if (f.size() != header.size()) continue;
    if (f[c_status] != "failed") return std::nullopt;
    if (rows++ == 0) first_error = f[c_error];
    ++by_failure[f[c_failure].empty() ? "failed" : f[c_failure]];
  }
  if (rows == 0) return std::nullopt;
  std::string counts;
  for (const auto& [k, v] : by_failure) counts += (counts.empty() ? "" : ", ") + k + " " + std::to_string(v);
  return "every one of the " + std::to_string(rows) + " samples failed (" + counts +
         "), so there is nothing to map: the first's error: " + io::shown(first_error, 300) + "; the rows are kept in " +
         samples.string();
}

void write_map_csv(io::AtomicFile& csv, const StudyDesign& d, const std::vector<MapCell>& cells) {
  std::string h = "grid_point";
  for (size_t a = 0; a < d.axes.size(); ++a) h += ",i" + std::to_string(a);
  for (const auto& ax : d.axes) h += "," + ax.name;
  h += ",samples," + d.maps.metric + "_mean,held_fraction,held_wilson95_low,held_wilson95_high,stable_fraction,"
       "stable_wilson95_low,stable_wilson95_high,failed,unstable";
  csv << h << "\n";
  for (std::int64_t g = 0; g < d.grid_points(); ++g) {
    const MapCell& c = cells[static_cast<size_t>(g)];
    std::string row = std::to_string(g);
    auto field = [&row](const std::string& v) {
      row += ',';
      row += v;
    };
    // The grid point's index along each axis, the last axis fastest.
    std::int64_t rest = g;
    std::vector<std::int64_t> idx(d.axes.size());
    for (size_t a = d.axes.size(); a-- > 0;) {
      idx[a] = rest % static_cast<std::int64_t>(d.axes[a].values.size());
      rest /= static_cast<std::int64_t>(d.axes[a].values.size());
    }
    for (auto k : idx) field(std::to_string(k));
    for (double v : grid_values(d, g)) field(io::format_or_empty(v));
    const Proportion held = proportion(c.held, c.samples), stable = proportion(c.stable, c.samples);
    field(std::to_string(c.samples));
    field(c.with_metric ? io::format_or_empty(c.metric_mean()) : std::string());
    for (double v : {held.fraction, held.wilson_low, held.wilson_high}) field(io::format_or_empty(v));
    for (double v : {stable.fraction, stable.wilson_low, stable.wilson_high})
      field(d.evaluate.stability ? io::format_or_empty(v) : std::string());
    field(std::to_string(c.failed));
    field(std::to_string(c.unstable));
    csv << row << "\n";
  }
}

}  // namespace softpinch::studies
